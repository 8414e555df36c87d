"""The grading worker: runs a submission's functions in a separate, limited process.

This file is executed by path (``python -I worker.py``), never imported from the package:
the worker must not load volvis-edu (its reference implementations are what a submission
may not use) and it needs nothing but the standard library and NumPy.

Protocol: the grader writes one JSON object per line to a request pipe and reads one JSON
object per line from a response pipe (their fd numbers are the two command-line arguments). Arrays cross as base64-encoded ``.npy`` bytes, loaded with
``allow_pickle=False``; nothing is ever unpickled, on either side. The submission's own
stdout/stderr go to files in the worker's working folder, which the grader reads truncated.
"""

import base64
import builtins
import io
import json
import os
import resource
import signal
import sys
import traceback

# Standard-library modules a submission may reasonably use. When the worker drops to an
# unprivileged uid it may lose read access to the interpreter's own files (e.g. a Python
# installed under /root), so these are imported before the drop.
PRELOAD = (
    "math cmath heapq bisect itertools functools collections collections.abc dataclasses typing "
    "operator statistics random time copy numbers fractions decimal array struct re string "
    "textwrap enum abc warnings contextlib queue threading socket glob fnmatch pathlib json io"
).split()


class Blocker:
    """A meta-path finder refusing imports of the reference library and of peer libraries."""

    def __init__(self, blocked):
        self.blocked = tuple(blocked)

    def _is_blocked(self, name):
        return any(name == b or name.startswith(b + ".") for b in self.blocked)

    def find_spec(self, name, path=None, target=None):
        if self._is_blocked(name):
            raise ImportError(
                f"import of {name!r} is blocked while grading: this exercise asks you to write the "
                "algorithm yourself, so the course's reference library and the peer libraries "
                "that implement it (scikit-image, VTK, pyvista, scikit-fmm, ...) are not available here."
            )
        return None


def forbid(names):
    """Replace library functions that would do the exercise (``numpy.gradient``) by one that says so.

    Returns what was replaced, ``(module, attribute, original)``, so an in-process check can undo it.
    """
    replaced = []
    for dotted in names:
        module_name, _, attr = dotted.rpartition(".")
        module = sys.modules.get(module_name)
        if module is None or not hasattr(module, attr):
            continue

        def switched_off(*args, _name=dotted, **kwargs):
            raise RuntimeError(
                f"{_name} is switched off while grading: this exercise asks you to compute it "
                "yourself with array arithmetic"
            )

        replaced.append((module, attr, getattr(module, attr)))
        setattr(module, attr, switched_off)
    return replaced


def encode(value, depth=0):
    import numpy as np

    if depth > 20:
        raise TypeError("return value is nested too deeply")
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biufc":
            raise TypeError(f"arrays of dtype {value.dtype} cannot be graded; return numbers")
        buf = io.BytesIO()
        np.save(buf, np.ascontiguousarray(value), allow_pickle=False)
        return {"__ndarray__": base64.b64encode(buf.getvalue()).decode("ascii")}
    if isinstance(value, np.generic):
        return encode(value.item(), depth + 1)
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, list | tuple):
        return [encode(v, depth + 1) for v in value]
    if isinstance(value, dict):
        return {str(k): encode(v, depth + 1) for k, v in value.items()}
    raise TypeError(
        f"the function returned a {type(value).__name__}; return numbers, lists, dicts or NumPy arrays"
    )


def decode(value):
    import numpy as np

    if isinstance(value, dict):
        if "__ndarray__" in value:
            raw = base64.b64decode(value["__ndarray__"])
            return np.load(io.BytesIO(raw), allow_pickle=False)
        return {k: decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode(v) for v in value]
    return value


class Channel:
    def __init__(self, request_fd, response_fd):
        self.rfile = os.fdopen(request_fd, "rb", buffering=0)
        self.wfd = response_fd
        self.buf = b""

    def read(self):
        while b"\n" not in self.buf:
            chunk = self.rfile.read(1 << 20)
            if not chunk:
                return None
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return json.loads(line)

    def write(self, obj):
        data = (json.dumps(obj) + "\n").encode()
        view = memoryview(data)
        while view:
            n = os.write(self.wfd, view)
            view = view[n:]


def apply_limits(limits):
    def setlim(which, value):
        if value is None:
            return
        _soft, hard = resource.getrlimit(which)
        value = int(value)
        if hard != resource.RLIM_INFINITY:
            value = min(value, hard)
        resource.setrlimit(which, (value, value if hard == resource.RLIM_INFINITY else hard))

    setlim(resource.RLIMIT_CPU, limits.get("cpu_seconds"))
    setlim(resource.RLIMIT_AS, limits.get("memory_bytes"))
    setlim(resource.RLIMIT_FSIZE, limits.get("file_bytes"))
    setlim(resource.RLIMIT_CORE, 0)
    # A full output file must fail the write (the submission's problem), not kill the worker.
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def drop_privileges(uid, gid):
    os.setgroups([])
    os.setgid(gid)
    os.setuid(uid)


def probe_protections():
    import socket

    # Only inspect, never send: a fresh network namespace has nothing but the loopback device.
    try:
        interfaces = sorted(name for _, name in socket.if_nameindex())
    except OSError:
        interfaces = []
    return {
        "pid_namespace": os.getpid() <= 3,
        "network_isolated": interfaces in ([], ["lo"]),
        "uid": os.getuid(),
    }


def stay_out_of_init():
    """In a new pid namespace this process is pid 1, which the kernel shields from signals it
    has no handler for (a submission's own SIGSEGV would be ignored). Fork: the parent only
    waits and passes on how the worker ended; the child does the work."""
    if os.getpid() != 1:
        return
    child = os.fork()
    if child == 0:
        return
    os.close(int(sys.argv[1]))
    os.close(int(sys.argv[2]))
    while True:
        pid, status = os.wait()
        if pid == child:
            os._exit(128 + os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status))


def reset_output_streams():
    """Flush what the call printed; a stream whose file hit the size limit is replaced, so its
    stuck buffer does not spill into (or break) the next call."""
    for name, fd in (("stdout", 1), ("stderr", 2)):
        stream = getattr(sys, name)
        try:
            stream.flush()
        except Exception:
            setattr(sys, name, open(fd, "w", closefd=False, errors="replace"))


def main():
    stay_out_of_init()
    channel = Channel(int(sys.argv[1]), int(sys.argv[2]))
    init = channel.read()
    if init is None or init.get("op") != "init":
        return 2
    # Imports that must happen before limits and the uid drop.
    import numpy  # noqa: F401

    for name in PRELOAD:
        try:
            __import__(name)
        except ImportError:
            pass
    for sub in ("numpy.linalg", "numpy.fft", "numpy.random"):
        __import__(sub)

    apply_limits(init.get("limits", {}))
    dropped = False
    if init.get("drop_uid") is not None and os.getuid() == 0:
        try:
            drop_privileges(int(init["drop_uid"]), int(init["drop_gid"]))
            dropped = True
        except OSError:
            dropped = False

    forbid(init.get("forbidden", []))
    blocker = Blocker(init.get("blocked", []))
    sys.meta_path.insert(0, blocker)
    for name in list(sys.modules):
        if blocker._is_blocked(name):
            del sys.modules[name]

    # Reported before any submitted code runs, so a submission cannot forge it.
    protections = probe_protections()
    protections["uid_dropped"] = dropped
    channel.write({"ok": True, "ready": True, "protections": protections})

    namespace = {"__name__": "__submission__", "__builtins__": builtins}
    exec(init.get("prelude", ""), namespace)
    cells = []
    for cell in init.get("cells", []):
        entry = {"index": cell["index"], "error": None}
        try:
            code = compile(cell["source"], f"<cell {cell['index']}>", "exec")
            exec(code, namespace)
        except BaseException as exc:  # a cell may raise anything, SystemExit included
            entry["error"] = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            entry["traceback"] = traceback.format_exc(limit=-3)[-4000:]
        cells.append(entry)
    defined = sorted(k for k, v in namespace.items() if callable(v) and not k.startswith("__"))
    channel.write({"ok": True, "cells": cells, "defined": defined})

    while True:
        request = channel.read()
        if request is None or request.get("op") == "exit":
            return 0
        # A submission may have removed the blocker or imported around it: put it back first.
        if blocker not in sys.meta_path or sys.meta_path[0] is not blocker:
            sys.meta_path[:] = [blocker] + [f for f in sys.meta_path if f is not blocker]
        for name in list(sys.modules):
            if blocker._is_blocked(name):
                del sys.modules[name]
        func = namespace.get(request["function"])
        if not callable(func):
            channel.write(
                {
                    "ok": False,
                    "kind": "NameError",
                    "error": f"function {request['function']!r} is not defined",
                }
            )
            continue
        try:
            args = decode(request.get("args", []))
            kwargs = decode(request.get("kwargs", {}))
            result = func(*args, **kwargs)
            payload = {"ok": True, "result": encode(result)}
        except BaseException as exc:
            payload = {
                "ok": False,
                "kind": type(exc).__name__,
                "error": "".join(traceback.format_exception_only(type(exc), exc)).strip()[:2000],
                "traceback": traceback.format_exc(limit=-4)[-4000:],
            }
        reset_output_streams()
        channel.write(payload)


if __name__ == "__main__":
    sys.exit(main())
