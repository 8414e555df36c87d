"""The grading worker: runs a submission's functions in a separate, limited process.

This file is executed by path (``python -I worker.py``), never imported from the package:
the worker must not load volvis-edu (its reference implementations are what a submission
may not use) and it needs nothing but the standard library and NumPy.

Protocol: the grader writes one JSON object per line to a request pipe and reads one JSON
object per line from a response pipe (their fd numbers are the two command-line arguments).
Arrays cross as base64-encoded ``.npy`` bytes, loaded with ``allow_pickle=False``; nothing is
ever unpickled, on either side. The submission's own stdout/stderr are pipes that the grader
drains with a size cap: the grader never opens a file the worker could have replaced.

Start-up: read ``init``; in the sealed sandbox drop to the worker's own uid at once (everything
it needs is mounted readable); import NumPy; set limits; switch on the blocker; report the
protections; then define the cells one by one, reporting each as it finishes, so the grader can
give every cell its own time limit and skip one that never ends.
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

BLOCKED_MESSAGE = (
    "{what} is blocked while grading: this exercise asks you to write the algorithm yourself, so "
    "the course's reference library and the peer libraries that implement it (scikit-image, VTK, "
    "pyvista, scikit-fmm, ...) are not available here."
)


class Blocker:
    """Refuses the reference library and the peer libraries: by import name, by module object
    and by source file.

    A meta-path finder stops ``import volvis_edu``; an audit hook (which Python code cannot
    remove) stops every other way in: opening or loading a file under one of the blocked
    folders (``importlib.util.spec_from_file_location``, ``SourceFileLoader``, ``runpy``,
    ``exec(open(...).read())``) and importing any module whose name or file is blocked, so a
    fake ``sys.modules['numba']`` opens no door. In the sealed sandbox those folders are not
    even mounted; the hook is what holds where the filesystem is shared.
    """

    def __init__(self, blocked, paths=()):
        self.blocked = tuple(blocked)
        self.paths = tuple(os.path.realpath(p) for p in paths if p)

    def _is_blocked(self, name):
        return isinstance(name, str) and any(name == b or name.startswith(b + ".") for b in self.blocked)

    def _is_blocked_path(self, path):
        if not self.paths or isinstance(path, int) or path is None:
            return False
        try:
            real = os.path.realpath(os.fsdecode(path))
        except (TypeError, ValueError):
            return False
        return any(real == p or real.startswith(p + os.sep) for p in self.paths)

    def find_spec(self, name, path=None, target=None):
        if self._is_blocked(name):
            raise ImportError(BLOCKED_MESSAGE.format(what=f"import of {name!r}"))
        return None

    def audit(self, event, args):
        if event == "open" and args and self._is_blocked_path(args[0]):
            raise PermissionError(BLOCKED_MESSAGE.format(what=f"reading {os.fsdecode(args[0])!r}"))
        if event == "import" and args:
            name, filename = args[0], args[1] if len(args) > 1 else None
            if self._is_blocked(name) or self._is_blocked_path(filename):
                raise ImportError(BLOCKED_MESSAGE.format(what=f"import of {name!r}"))
        if event in ("os.listdir", "os.scandir", "os.exec", "os.posix_spawn", "os.spawn") and args:
            target = args[0]
            if isinstance(target, list | tuple):
                target = target[0] if target else None
            if self._is_blocked_path(target):
                raise PermissionError(BLOCKED_MESSAGE.format(what=f"{os.fsdecode(target)!r}"))

    def install(self):
        sys.meta_path.insert(0, self)
        sys.addaudithook(self.audit)
        self.restore()

    def restore(self):
        """Put the finder back in front and forget blocked modules a submission planted."""
        if not sys.meta_path or sys.meta_path[0] is not self:
            sys.meta_path[:] = [self] + [f for f in sys.meta_path if f is not self]
        for name, module in list(sys.modules.items()):
            if self._is_blocked(name) or self._is_blocked_path(getattr(module, "__file__", None)):
                del sys.modules[name]


def forbid(names):
    """Replace library functions that would do the exercise (``numpy.gradient``) by one that says so.

    The function is switched off under every name NumPy's loaded modules give it
    (``numpy.gradient`` is also ``numpy.lib._function_base_impl.gradient``; ``numpy.interp``'s
    work is done by ``numpy._core.multiarray.interp``, which is also ``compiled_interp``): every
    module attribute that is the same object, or a callable of the same name defined inside the
    package, is replaced. Returns what was replaced, ``(module, attribute, original)``, so an
    in-process check can undo it.
    """
    replaced = []
    for dotted in names:
        module_name, _, attr = dotted.rpartition(".")
        module = sys.modules.get(module_name)
        if module is None or not hasattr(module, attr):
            continue
        original = getattr(module, attr)
        package = module_name.partition(".")[0]

        def switched_off(*args, _name=dotted, **kwargs):
            raise RuntimeError(
                f"{_name} is switched off while grading: this exercise asks you to compute it "
                "yourself with array arithmetic"
            )

        switched_off.__name__ = attr
        for name, mod in list(sys.modules.items()):
            if mod is None or not (name == package or name.startswith(package + ".")):
                continue
            try:
                items = list(vars(mod).items())
            except TypeError:
                continue
            for key, value in items:
                same = value is original
                # The compiled core a wrapper calls carries the wrapper's name (``interp``).
                namesake = (
                    callable(value)
                    and not isinstance(value, type)
                    and getattr(value, "__name__", None) == attr
                    and value is not switched_off
                )
                if same or namesake:
                    replaced.append((mod, key, value))
                    setattr(mod, key, switched_off)
    return replaced


def forget(replaced):
    """Let the switched-off originals die, so ``gc.get_objects()`` cannot hand them back.

    NumPy keeps every dispatcher in a registry (``numpy._core.overrides.ARRAY_FUNCTIONS``);
    once that entry and the list of replacements are gone, nothing holds the original.
    """
    import gc

    if not replaced:
        return
    registry = getattr(sys.modules.get("numpy._core.overrides"), "ARRAY_FUNCTIONS", None)
    originals = [original for _module, _attr, original in replaced]
    replaced.clear()
    if isinstance(registry, set):
        for original in originals:
            registry.discard(original)
    del originals
    gc.collect()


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
        self.write_line(json.dumps(obj))

    def write_line(self, line):
        data = (line + "\n").encode()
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
    # Counted per real uid: with a uid of its own, this is the worker tree's process count.
    setlim(resource.RLIMIT_NPROC, limits.get("processes"))
    setlim(resource.RLIMIT_CORE, 0)
    # A full file must fail the write (the submission's problem), not kill the worker.
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    # A pipe the grader closed must fail the write, not kill the worker silently.
    signal.signal(signal.SIGPIPE, signal.SIG_IGN)


def drop_privileges(uid, gid):
    os.setgroups([])
    os.setgid(gid)
    os.setuid(uid)
    if os.getuid() != uid or os.geteuid() != uid:
        raise OSError("the uid did not change")


def probe_protections():
    import socket

    # Only inspect, never send: a fresh network namespace has nothing but the loopback device.
    try:
        interfaces = sorted(name for _, name in socket.if_nameindex())
    except OSError:
        interfaces = []
    mounts = {}
    try:
        with open("/proc/self/mounts") as fh:
            for line in fh:
                fields = line.split()
                if len(fields) > 2:
                    mounts[fields[1]] = fields[2]
    except OSError:
        pass
    return {
        "pid_namespace": os.getpid() <= 3,
        "network_isolated": interfaces in ([], ["lo"]),
        "uid": os.getuid(),
        "private_tmp": mounts.get("/tmp") == "tmpfs" and mounts.get("/dev/shm") == "tmpfs",
        "fds": open_descriptors(),
    }


def open_descriptors():
    listed = [int(fd) for fd in os.listdir("/proc/self/fd") if fd.isdigit()]
    alive = []
    for fd in listed:  # the descriptor that listed the folder is closed by now
        try:
            os.fstat(fd)
            alive.append(fd)
        except OSError:
            pass
    return sorted(alive)


def seal_mounts(spec):
    """The fallback's own sealing, in its private mount namespace, while still root there.

    In this order: a fresh sized tmpfs on each shared temporary folder, and a fresh one (mode
    0755) on the site root (``/opt``) and on each folder on the way to the interpreter that
    other uids may not enter (a 0700 home: the "veil"); the allowed packages bound read-only
    under the site, and the interpreter's own files that lay under one of those folders bound
    back read-only at their paths, both from descriptors opened before anything was covered;
    the site root and the veils made read-only; then empty read-only tmpfs over the folders
    the grader named (the repository, homes), ``/dev/null`` over such files. Returns whether
    everything held."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    ms_rdonly, ms_nosuid, ms_nodev, ms_remount, ms_bind, ms_relatime = 1, 2, 4, 32, 4096, 1 << 21
    # Flags a bind inherits from its source mount, which a remount inside a user namespace must
    # repeat (the kernel locks them). statvfs reports them with the mount flags' values, except
    # relatime (ST_RELATIME is 4096, MS_RELATIME 1 << 21).
    same_value = os.ST_NOSUID | os.ST_NODEV | os.ST_NOEXEC | os.ST_NOATIME | os.ST_NODIRATIME

    def mount(source, target, fstype, flags, data):
        src = source.encode() if source is not None else None
        if libc.mount(src, target.encode(), fstype, flags, data) != 0:
            raise OSError(ctypes.get_errno(), f"mount {target}")

    def bind_read_only(fd, target, is_dir):
        parent = os.path.dirname(target)
        os.makedirs(parent, mode=0o755, exist_ok=True)
        if is_dir:
            os.makedirs(target, mode=0o755, exist_ok=True)
        elif not os.path.exists(target):
            os.close(os.open(target, os.O_WRONLY | os.O_CREAT | os.O_CLOEXEC, 0o444))
        mount(f"/proc/self/fd/{fd}", target, None, ms_bind, None)
        inherited = os.statvfs(target).f_flag
        flags = (inherited & same_value) | (ms_relatime if inherited & os.ST_RELATIME else 0)
        mount(None, target, None, ms_remount | ms_bind | ms_rdonly | flags, None)

    done = True
    size = int(spec.get("size", 64 << 20))
    site_root = spec.get("site_root")
    # Fresh, then read-only once the binds are in: only what is bound there can be reached.
    covers = ([site_root] if site_root else []) + [v for v in spec.get("veil", []) if isinstance(v, str)]
    wanted = [(dest, src) for dest, src in spec.get("site", {}).items()] if site_root else []
    wanted += [(path, path) for path in spec.get("rebind", [])]
    opened = []
    for dest, src in wanted:  # before anything is covered: the sources may lie under /tmp or /opt
        try:
            opened.append((dest, os.open(src, os.O_PATH | os.O_CLOEXEC), os.path.isdir(src)))
        except OSError:
            done = False
    try:
        for target in spec.get("tmpfs", []):
            try:
                mount("tmpfs", target, b"tmpfs", ms_nosuid | ms_nodev, f"size={size},mode=1777".encode())
            except OSError:
                done = False
        for cover in covers:
            try:
                mount("tmpfs", cover, b"tmpfs", ms_nosuid | ms_nodev, b"size=1048576,mode=0755")
            except OSError:
                done = False
        for dest, fd, is_dir in opened:
            try:
                bind_read_only(fd, dest, is_dir)
            except OSError:
                done = False
        for cover in covers:
            try:
                mount(None, cover, None, ms_remount | ms_rdonly | ms_nosuid | ms_nodev, None)
            except OSError:
                done = False
    finally:
        for _, fd, _ in opened:
            os.close(fd)
    for target in spec.get("hide", []):
        try:
            if os.path.isdir(target) and not os.path.islink(target):
                mount("tmpfs", target, b"tmpfs", ms_rdonly | ms_nosuid | ms_nodev, b"size=4096,mode=0555")
            elif os.path.isfile(target) and not os.path.islink(target):
                mount("/dev/null", target, None, ms_bind, None)
        except OSError:
            done = False
    return done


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
    """Flush what the call printed; a stream whose pipe failed is replaced, so its stuck buffer
    does not spill into (or break) the next call."""
    for name, fd in (("stdout", 1), ("stderr", 2)):
        stream = getattr(sys, name)
        try:
            stream.flush()
        except Exception:
            setattr(sys, name, open(fd, "w", closefd=False, errors="replace"))


def answer_size(value, depth=0):
    """Bytes an answer's arrays will take on the wire (an underestimate for everything else)."""
    import numpy as np

    if depth > 20:
        return 0
    if isinstance(value, np.ndarray):
        return value.nbytes * 4 // 3
    if isinstance(value, list | tuple):
        return sum(answer_size(v, depth + 1) for v in value)
    if isinstance(value, dict):
        return sum(answer_size(v, depth + 1) for v in value.values())
    return 0


def failure(exc):
    return {
        "ok": False,
        "kind": type(exc).__name__,
        "error": "".join(traceback.format_exception_only(type(exc), exc)).strip()[:2000],
        "traceback": traceback.format_exc(limit=-4)[-4000:],
    }


def main():
    stay_out_of_init()
    channel = Channel(int(sys.argv[1]), int(sys.argv[2]))
    init = channel.read()
    if init is None or init.get("op") != "init":
        return 2
    limits = init.get("limits", {})
    uid, gid = init.get("drop_uid"), init.get("drop_gid")
    dropped = False
    sealed = bool(init.get("sealed"))
    if sealed and uid is not None and os.getuid() == 0:
        # Sealed: every file the worker needs is mounted readable, so nothing has to happen as root.
        resource.setrlimit(resource.RLIMIT_NPROC, (limits["processes"], limits["processes"]))
        drop_privileges(int(uid), int(gid))
        dropped = True
    hidden = True
    if init.get("mounts"):
        # Before NumPy is imported: the fallback binds it where sys_path below points.
        hidden = seal_mounts(init["mounts"])
    sys.path[:0] = [p for p in init.get("sys_path", []) if isinstance(p, str)]
    # Nothing else is preloaded: in both sealing modes the whole standard library and NumPy stay
    # readable after the uid drop (the fallback's veil binds them back out of a 0700 home).
    import numpy  # noqa: F401

    apply_limits(limits)
    if uid is not None and not dropped and os.getuid() == 0:
        try:
            drop_privileges(int(uid), int(gid))
            dropped = True
        except OSError:
            dropped = False

    forget(forbid(init.get("forbidden", [])))
    blocker = Blocker(init.get("blocked", []), init.get("blocked_paths", []))
    blocker.install()

    # Reported before any submitted code runs, so a submission cannot forge it.
    protections = probe_protections()
    protections["uid_dropped"] = dropped
    protections["hidden"] = hidden
    channel.write({"ok": True, "ready": True, "protections": protections})
    max_result = int(limits.get("max_result_bytes", 256 << 20))

    namespace = {"__name__": "__submission__", "__builtins__": builtins}
    exec(init.get("prelude", ""), namespace)
    for cell in init.get("cells", []):
        entry = {"cell": cell["index"], "error": None}
        try:
            code = compile(cell["source"], f"<cell {cell['index']}>", "exec")
            exec(code, namespace)
        except BaseException as exc:  # a cell may raise anything, SystemExit included
            entry["error"] = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            entry["traceback"] = traceback.format_exc(limit=-3)[-4000:]
        reset_output_streams()
        channel.write(entry)
    defined = sorted(k for k, v in namespace.items() if callable(v) and not k.startswith("__"))
    channel.write({"ok": True, "loaded": True, "defined": defined})

    while True:
        request = channel.read()
        if request is None or request.get("op") == "exit":
            return 0
        # A submission may have removed the blocker or imported around it: put it back first.
        blocker.restore()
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
            size = answer_size(result)
            if size > max_result:
                raise ValueError(
                    f"the answer is too large to grade: about {size >> 20} MB, the limit is "
                    f"{max_result >> 20} MB (did you return far more than was asked?)"
                )
            line = json.dumps({"ok": True, "result": encode(result)})
            if len(line) > max_result:
                raise ValueError(
                    f"the answer is too large to grade: {len(line) >> 20} MB, the limit is "
                    f"{max_result >> 20} MB (did you return far more than was asked?)"
                )
        except BaseException as exc:
            line = json.dumps(failure(exc))
        reset_output_streams()
        channel.write_line(line)


if __name__ == "__main__":
    sys.exit(main())
