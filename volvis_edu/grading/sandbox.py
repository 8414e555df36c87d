"""The grader's side of the worker process: start it sealed and limited, call, judge, recover.

Nothing from the worker is trusted: its answers are decoded strictly (JSON plus ``.npy`` with
``allow_pickle=False``), every read has a deadline and a size cap, and a worker that hangs,
dies or misbehaves is killed and replaced for the next call. Only this process ever judges.

Modes, best first (``VOLVIS_EDU_SANDBOX`` = ``auto``, ``bwrap``, ``unshare`` or ``none``):

``bwrap``
    Sealed by bubblewrap: the worker's filesystem holds the Python standard library, NumPy and
    the worker script, read-only, a private sized ``/tmp`` and ``/dev/shm``, and nothing else
    (no repository, no solutions, graders, library, submissions, seed, ``/home``, compilers);
    own pid, network, ipc and uts namespaces; as root, a uid of its own from a reserved range.
``unshare``
    The fallback: own pid, network and mount namespaces, private sized ``/tmp``, ``/var/tmp``
    and ``/dev/shm`` (always: wherever the checkout, the venv or the grader's temporary folder
    lie), NumPy read-only under ``/opt/volvis-worker/site`` as in ``bwrap``, the repository, home
    folders and the grader's temporary folder hidden, a uid of its own (as root). A 0700 home
    holding the interpreter is replaced by a read-only tmpfs with only the interpreter's files
    bound back, so the dropped uid imports the whole standard library and nothing else.
``none``
    A separate process with rlimits only.

In every mode: the submission's cells travel through a pipe, its output comes back through
pipes (the grader opens no path the worker could have replaced), and as root the whole worker
tree is held by cgroups (process count, memory, one CPU) where they are writable, by
``RLIMIT_NPROC`` on its own uid, and is killed, every process of it, when the worker ends.
A machine that allows less is named loudly on stderr and in :meth:`Protections.summary`;
``VOLVIS_EDU_REQUIRE_SANDBOX=1`` (``volvis-edu grade --require-sandbox``) makes grading fail
rather than run unsealed.
"""

from __future__ import annotations

import fcntl
import importlib.util
import json
import os
import random
import select
import shutil
import signal
import stat
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from .wire import decode_value, encode_value

WORKER_SCRIPT = Path(__file__).with_name("worker.py")

# Importing these would let a submission hand in the course's own answer or a peer's.
DEFAULT_BLOCKED = (
    "volvis_edu",
    "datasets_gen",
    "skimage",
    "vtk",
    "vtkmodules",
    "pyvista",
    "skfmm",
    "contourpy",
    "scipy.ndimage",
    "scipy.interpolate",
    "trame",
    "numba",
)
# The packages a submission may import besides the standard library (mounted in the sandbox).
ALLOWED_PACKAGES = ("numpy",)
PRELUDE = "import math\nimport numpy as np\n"
SANDBOX_ENV = "VOLVIS_EDU_SANDBOX"  # "auto" (default), "bwrap", "unshare" or "none"
REQUIRE_SANDBOX_ENV = "VOLVIS_EDU_REQUIRE_SANDBOX"  # "1": refuse to grade unsealed
# One uid per concurrent worker, from a range no account uses: systemd leaves 0x70000000 to
# 0x7fffffff unassigned (docs/UIDS-GIDS.md), below the signed-32-bit edge.
UID_BASE = 1_900_000_000
UID_SLOTS = 4096
SEALED_DIR = "/opt/volvis-worker"  # where the worker script and the allowed packages sit inside
SEALED_SITE = f"{SEALED_DIR}/site"
_LOCK_DIR = "/run/volvis-edu-uids"
_CGROUP_ROOT = "/sys/fs/cgroup"


class SandboxUnavailable(RuntimeError):
    """The sealed sandbox was required (``--require-sandbox``) but this machine cannot provide it."""


@dataclass(frozen=True)
class Limits:
    """Per-call wall clock and per-worker resource limits.

    ``cell_timeout`` bounds defining one exercise cell at start-up (a top-level endless loop
    costs that cell only); ``processes`` and ``memory_bytes`` hold for the whole worker tree
    where cgroups are available; ``tmpfs_bytes`` sizes each private ``/tmp`` and ``/dev/shm``.
    """

    call_timeout: float = 10.0
    startup_timeout: float = 60.0
    cell_timeout: float = 10.0
    cpu_seconds: int = 300
    memory_bytes: int = 3 << 30
    file_bytes: int = 8 << 20
    max_result_bytes: int = 256 << 20
    output_chars: int = 1500
    processes: int = 64
    tmpfs_bytes: int = 64 << 20


@dataclass
class CallResult:
    """What one call of a submitted function gave: a value, or why there is none."""

    status: str  # "ok", "error", "not_implemented", "timeout", "crashed", "bad_output", "missing", "skipped"
    value: object = None
    error: str = ""
    traceback: str = ""
    output: str = ""
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status == "ok"


@dataclass
class CellReport:
    index: int
    error: str | None
    traceback: str = ""


@dataclass
class Protections:
    """What held around one worker, as measured when it started (before submitted code ran)."""

    separate_process: bool = True
    rlimits: dict = field(default_factory=dict)
    scrubbed_environment: bool = True
    import_blocker: bool = True
    pid_namespace: bool = False
    network_isolated: bool = False
    user_namespace: bool = False
    uid_dropped: bool = False
    mode: str = "none"  # "bwrap", "unshare" or "none"
    sealed_filesystem: bool = False
    private_tmp: bool = False
    tmpfs_mb: int = 0  # size of each private /tmp and /dev/shm (0: bounded by memory only)
    own_uid: bool = False
    tree_limits: str = ""  # "cgroup v1 (pids, memory, cpu)", ... or "" for per-process only
    output_pipes: bool = True
    inherited_fds: tuple = ()
    note: str = ""  # why a stronger mode was not used

    def summary(self) -> str:
        parts = []
        if self.mode == "bwrap" and self.sealed_filesystem:
            parts.append("sealed filesystem (bubblewrap: standard library, numpy, the worker; read-only)")
        elif self.mode == "unshare":
            parts.append("UNSEALED filesystem: own mount namespace, repository and home folders hidden")
        else:
            parts.append("UNSEALED filesystem: the worker reads whatever its uid may read")
        if self.note:
            parts.append(self.note)
        if self.private_tmp:
            size = f"{self.tmpfs_mb}MB each" if self.tmpfs_mb else "bounded by the memory limit"
            parts.append(f"private /tmp and /dev/shm ({size})")
        else:
            parts.append("SHARED /tmp")
        parts.append("separate process")
        parts.append("rlimits (" + ", ".join(f"{k}={v}" for k, v in self.rlimits.items()) + ")")
        parts.append(
            f"whole-tree limits by {self.tree_limits}" if self.tree_limits else "limits per process only"
        )
        parts.append("scrubbed environment")
        parts.append("import blocker (names, modules, source files)")
        parts.append("own pid namespace" if self.pid_namespace else "NO pid namespace")
        parts.append("no network" if self.network_isolated else "network NOT isolated")
        if self.user_namespace:
            parts.append("own user namespace")
        if self.own_uid:
            parts.append("own unprivileged uid per worker")
        elif self.uid_dropped:
            parts.append("unprivileged uid")
        else:
            parts.append("same uid as the grader")
        parts.append("output through pipes")
        if self.inherited_fds:
            parts.append("no inherited descriptors but the request and reply pipes")
        return "; ".join(parts)


@lru_cache(maxsize=1)
def isolation_prefix() -> tuple[tuple[str, ...], bool]:
    """The ``unshare`` command line that works on this machine, and whether it has a user namespace.

    The fallback when bubblewrap is missing. As root: new pid, network and mount namespaces
    (the worker mounts its private ``/tmp``, hides the repository and drops its uid inside). As
    a user: the same inside a new user namespace. Some systems switch user namespaces off: then
    there is no prefix and the report says so.
    """
    if os.environ.get(SANDBOX_ENV, "auto") == "none" or not sys.platform.startswith("linux"):
        return (), False
    unshare = shutil.which("unshare")
    if not unshare:
        return (), False
    base = ("--net", "--pid", "--mount", "--fork", "--mount-proc", "--kill-child=SIGKILL")
    candidates: list[tuple[tuple[str, ...], bool]] = [((unshare, *base), False)] if os.geteuid() == 0 else []
    candidates.append(((unshare, "--user", "--map-root-user", *base), True))
    for prefix, user_ns in candidates:
        try:
            done = subprocess.run([*prefix, "true"], capture_output=True, timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            continue
        if done.returncode == 0:
            return prefix, user_ns
    return (), False


def _warn(message: str) -> None:
    print(f"volvis-edu grading: WARNING: {message}", file=sys.stderr, flush=True)


def require_sandbox() -> bool:
    """Whether the instructor asked for the sealed mode only (``VOLVIS_EDU_REQUIRE_SANDBOX=1``)."""
    return os.environ.get(REQUIRE_SANDBOX_ENV, "").strip().lower() in ("1", "true", "yes", "on")


@lru_cache(maxsize=1)
def sandbox_mode() -> tuple[str, str]:
    """The strongest mode that works here, and why a stronger one did not (empty when sealed).

    Decided once per process; a weaker mode is announced on stderr.
    """
    choice = os.environ.get(SANDBOX_ENV, "auto").strip().lower() or "auto"
    if choice not in ("auto", "bwrap", "unshare", "none"):
        raise ValueError(f"{SANDBOX_ENV} must be auto, bwrap, unshare or none, got {choice!r}")
    if choice == "none":
        return "none", f"{SANDBOX_ENV}=none"
    if not sys.platform.startswith("linux"):
        return "none", f"no sandbox on {sys.platform}"
    note = ""
    if choice in ("auto", "bwrap"):
        problem = _bwrap_problem()
        if not problem:
            return "bwrap", ""
        note = f"bubblewrap unusable: {problem}"
    elif choice == "unshare":
        note = f"{SANDBOX_ENV}=unshare"
    mode = "unshare" if isolation_prefix()[0] else "none"
    _warn(
        f"the grading worker is NOT sealed ({note}); it runs in mode {mode!r}: it may read every file "
        "its uid can read. Install bubblewrap (apt-get install bubblewrap) or pass --require-sandbox "
        "to refuse grading like this."
    )
    return mode, note


def check_sandbox() -> str:
    """The sandbox mode grading will use here, checked against ``--require-sandbox``.

    Returns
    -------
    str
        ``"bwrap"``, ``"unshare"`` or ``"none"`` (see the module docstring).

    Raises
    ------
    SandboxUnavailable
        When the sealed mode is required (``VOLVIS_EDU_REQUIRE_SANDBOX=1``) and this machine
        cannot provide it; the message says why and what to install.
    """
    mode, note = sandbox_mode()
    if require_sandbox() and mode != "bwrap":
        raise SandboxUnavailable(
            f"the sealed sandbox is required ({REQUIRE_SANDBOX_ENV}=1 or --require-sandbox) but this "
            f"machine cannot provide it: {note}. Install bubblewrap (apt-get install bubblewrap) and "
            "allow namespaces, or grade without --require-sandbox (the report then says what held)."
        )
    return mode


# -- the sealed filesystem (bubblewrap) -------------------------------------------------------

_SYSTEM_LIB_DIRS = ("/lib", "/lib64", "/lib32", "/usr/lib", "/usr/lib64", "/usr/lib32")


def _python_exe() -> str:
    return os.path.realpath(getattr(sys, "_base_executable", None) or sys.executable)


def _shared_libraries(exe: str) -> list[tuple[str, bool]]:
    """``(path, is_loader)`` of the interpreter's shared libraries, as the dynamic loader finds them."""
    try:
        done = subprocess.run(["ldd", exe], capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired):
        return []
    libs = []
    for line in done.stdout.splitlines():
        line = line.strip()
        if "=>" in line:
            target = line.split("=>", 1)[1].strip().split(" (")[0].strip()
            if target.startswith("/"):
                libs.append((target, False))
        elif line.startswith("/"):
            libs.append((line.split(" (")[0].strip(), True))
    return libs


@lru_cache(maxsize=1)
def _sealed_layout() -> tuple[tuple[str, ...], tuple[str, ...], str]:
    """bubblewrap's filesystem arguments, the worker command inside, and the interpreter.

    Only what the worker runs on is mounted, read-only, at paths that name nothing of the
    grader's: the interpreter and its shared libraries (the system library folder they sit
    in, never ``/usr/bin`` or ``/usr/lib/gcc``: no compiler), the standard library (its
    ``site-packages`` masked), each allowed package under ``/opt/volvis-worker/site`` and the
    worker script.
    """
    exe = _python_exe()
    stdlib = os.path.dirname(os.path.realpath(os.__file__))
    binds: dict[str, str] = {}  # destination -> source
    binds[exe] = exe
    binds[stdlib] = stdlib
    for base in {sysconfig.get_path("platstdlib"), sysconfig.get_path("stdlib")}:
        dynload = os.path.join(base or "", "lib-dynload")
        real = os.path.realpath(dynload)
        if os.path.isdir(real) and not real.startswith(stdlib + os.sep):
            binds[dynload] = real
    for lib, is_loader in _shared_libraries(exe):
        folder = os.path.dirname(lib)
        multiarch = sysconfig.get_config_var("MULTIARCH") or ""
        if not is_loader and (
            folder in _SYSTEM_LIB_DIRS or (multiarch and os.path.basename(folder) == multiarch)
        ):
            binds[folder] = os.path.realpath(folder)
        else:
            binds[lib] = os.path.realpath(lib)
    if os.path.exists("/etc/ld.so.cache"):
        binds["/etc/ld.so.cache"] = "/etc/ld.so.cache"
    binds.update(_allowed_package_binds())
    binds[f"{SEALED_DIR}/worker.py"] = str(WORKER_SCRIPT.resolve())

    # Drop destinations inside a folder that is mounted anyway.
    folders = [d for d, s in binds.items() if os.path.isdir(s)]
    dests = sorted(d for d in binds if not any(d != f and d.startswith(f.rstrip("/") + "/") for f in folders))
    args: list[str] = []
    # Mounted before these binds (see _bwrap_command), so that an interpreter living under /tmp
    # is bound into the private /tmp rather than covered by it.
    made = {"/", "/tmp", "/dev", "/dev/shm", "/proc"}
    for dest in dests:
        # bubblewrap creates missing parents as root-only (0700): make them traversable first.
        parents = []
        parent = os.path.dirname(dest)
        while parent not in made:
            parents.append(parent)
            parent = os.path.dirname(parent)
        for p in reversed(parents):
            args += ["--perms", "0755", "--dir", p]
            made.add(p)
        args += ["--ro-bind", binds[dest], dest]
        if os.path.isdir(binds[dest]):
            made.add(dest)
    for masked in ("site-packages", "dist-packages"):
        path = os.path.join(stdlib, masked)
        if os.path.isdir(path):
            args += ["--perms", "0555", *_tmpfs_size(4096), "--tmpfs", path]
    command = (exe, "-I", "-S", "-B", f"{SEALED_DIR}/worker.py")
    return tuple(args), command, SEALED_SITE


def _allowed_package_binds() -> dict[str, str]:
    """``{destination: source}`` putting each allowed package (and the libraries its wheel
    bundles) under :data:`SEALED_SITE`, where both sealing modes import it from."""
    binds = {}
    for name in ALLOWED_PACKAGES:
        spec = importlib.util.find_spec(name)
        if spec is None or not spec.submodule_search_locations:
            continue
        package = os.path.realpath(next(iter(spec.submodule_search_locations)))
        binds[f"{SEALED_SITE}/{name}"] = package
        libs = os.path.join(os.path.dirname(package), f"{name}.libs")  # wheels' bundled libraries
        if os.path.isdir(libs):
            binds[f"{SEALED_SITE}/{name}.libs"] = os.path.realpath(libs)
    return binds


def _bwrap_namespace_args() -> list[str]:
    args = [
        "--unshare-ipc",
        "--unshare-pid",
        "--unshare-net",
        "--unshare-uts",
        "--unshare-cgroup-try",
        "--hostname",
        "volvis-worker",
        "--die-with-parent",
        "--new-session",
    ]
    if os.geteuid() == 0:
        # No user namespace as root: the worker's uid must be a real, unprivileged one on the
        # host (for RLIMIT_NPROC and the kill sweep), so the worker keeps only what it needs to
        # drop to it, and does so before anything else.
        args += ["--cap-drop", "ALL", "--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
    else:
        args += ["--unshare-user"]
    return args


@lru_cache(maxsize=1)
def _bwrap_has_size() -> bool:
    # --size came with bubblewrap 0.7; older ones (Ubuntu 22.04: 0.6) still seal, with a /tmp
    # bounded by the memory cgroup only.
    try:
        done = subprocess.run(["bwrap", "--help"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return "--size" in done.stdout + done.stderr


def _tmpfs_size(size: int) -> list[str]:
    return ["--size", str(int(size))] if _bwrap_has_size() else []


def _bwrap_command(limits: Limits) -> tuple[list[str], str]:
    fs, command, site = _sealed_layout()
    size = _tmpfs_size(limits.tmpfs_bytes)
    # The private folders come first: bubblewrap mounts in order, and a later tmpfs would cover
    # whatever the layout binds under it (an interpreter installed under /tmp).
    return [
        shutil.which("bwrap") or "bwrap",
        "--perms", "1777", *size, "--tmpfs", "/tmp",
        "--dev", "/dev",
        "--perms", "1777", *size, "--tmpfs", "/dev/shm",
        "--proc", "/proc",
        *fs,
        *_bwrap_namespace_args(),
        "--chdir", "/tmp",
        "--",
        *command,
    ], site  # fmt: skip


def _bwrap_problem() -> str:
    """Why the sealed sandbox cannot run here ("" when it can), found by starting it once."""
    if not shutil.which("bwrap"):
        return "bwrap is not installed"
    try:
        cmd, site = _bwrap_command(Limits())
    except Exception as exc:  # a layout that cannot be built is a reason, not a crash
        return f"cannot lay out the sandbox ({exc})"
    # The interpreter starts and finds NumPy; importing it here would double every start-up.
    probe = f"import os, sys; sys.exit(not os.path.isfile({site!r} + '/numpy/__init__.py'))"
    cmd = [*cmd[: cmd.index("--") + 1], cmd[cmd.index("--") + 1], "-I", "-S", "-c", probe]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return str(exc)
    if done.returncode != 0:
        return (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1][:300]
    return ""


# -- one uid per worker -------------------------------------------------------------------------


def _lock_dir() -> str:
    """A root-only folder for the uid locks, shared by every grader on the machine."""
    for folder in (_LOCK_DIR, os.path.join(tempfile.gettempdir(), "volvis-edu-uids")):
        try:
            os.makedirs(folder, mode=0o700, exist_ok=True)
            st = os.lstat(folder)
        except OSError:
            continue
        # Somebody else's folder (or a symlink planted in /tmp) would let them take our uids.
        if stat.S_ISDIR(st.st_mode) and st.st_uid == 0 and not st.st_mode & 0o077:
            return folder
    return tempfile.mkdtemp(prefix="volvis-edu-uids-")


def _uid_processes(uid: int) -> list[int]:
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status", "rb") as fh:
                for line in fh:
                    if line.startswith(b"Uid:"):
                        if int(line.split()[1]) == uid:
                            pids.append(int(entry))
                        break
        except (OSError, ValueError, IndexError):
            continue
    return pids


def _kill_until_gone(find) -> None:
    """SIGKILL the processes ``find()`` lists until it lists none (a fork races each round)."""
    for _ in range(100):
        pids = find()
        if not pids:
            return
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        time.sleep(0.01)


def _kill_uid(uid: int) -> None:
    """SIGKILL every process of ``uid`` (a worker uid: all of them are the worker's tree)."""
    _kill_until_gone(lambda: _uid_processes(uid))


class _UidSlot:
    """A uid from the reserved range, held (by a file lock) while one worker lives."""

    def __init__(self):
        folder = _lock_dir()
        start = random.randrange(UID_SLOTS)
        for k in range(UID_SLOTS):
            slot = (start + k) % UID_SLOTS
            fd = os.open(
                os.path.join(folder, f"{slot}.lock"),
                os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC,
                0o600,
            )
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.fd, self.uid = fd, UID_BASE + slot
            _kill_uid(self.uid)  # left by a grader that died: ours to end
            return
        raise RuntimeError(f"all {UID_SLOTS} worker uids are in use")

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


# -- limits for the whole tree (cgroups) -------------------------------------------------------


@lru_cache(maxsize=1)
def cgroup_version() -> str:
    """``"v2"``, ``"v1"`` or ``""``: which cgroup hierarchy this process may create groups in."""
    if not sys.platform.startswith("linux") or os.geteuid() != 0:
        return ""
    if os.path.exists(os.path.join(_CGROUP_ROOT, "cgroup.controllers")):
        return "v2" if os.access(_CGROUP_ROOT, os.W_OK) else ""
    if all(os.access(os.path.join(_CGROUP_ROOT, c), os.W_OK) for c in ("pids", "memory")):
        return "v1"
    return ""


def _write(path: str, value) -> bool:
    try:
        with open(path, "w") as fh:
            fh.write(str(value))
        return True
    except OSError:
        return False


class _TreeCgroup:
    """cgroups holding one worker tree: process count, memory (swap included) and one CPU."""

    def __init__(self, name: str, limits: Limits):
        self.paths: list[str] = []
        self.held: list[str] = []
        version = cgroup_version()
        self.version = version
        if version == "v1":
            wanted = {
                "pids": {"pids.max": limits.processes},
                "memory": {
                    "memory.limit_in_bytes": limits.memory_bytes,
                    "memory.memsw.limit_in_bytes": limits.memory_bytes,
                },
                "cpu": {"cpu.cfs_period_us": 100_000, "cpu.cfs_quota_us": 100_000},
            }
            for controller, settings in wanted.items():
                path = os.path.join(_CGROUP_ROOT, controller, "volvis-edu", name)
                try:
                    os.makedirs(path, exist_ok=True)
                except OSError:
                    continue
                self.paths.append(path)
                first = next(iter(settings))
                if _write(os.path.join(path, first), settings[first]):
                    self.held.append(controller)
                for key, value in list(settings.items())[1:]:
                    _write(os.path.join(path, key), value)
        elif version == "v2":
            parent = os.path.join(_CGROUP_ROOT, "volvis-edu")
            try:
                os.makedirs(parent, exist_ok=True)
                _write(os.path.join(_CGROUP_ROOT, "cgroup.subtree_control"), "+pids +memory +cpu")
                _write(os.path.join(parent, "cgroup.subtree_control"), "+pids +memory +cpu")
                path = os.path.join(parent, name)
                os.makedirs(path, exist_ok=True)
                self.paths.append(path)
            except OSError:
                return
            settings_v2: list[tuple[str, str, int | str]] = [
                ("pids", "pids.max", limits.processes),
                ("memory", "memory.max", limits.memory_bytes),
                ("cpu", "cpu.max", "100000 100000"),
            ]
            for controller, key, setting in settings_v2:
                if _write(os.path.join(path, key), setting):
                    self.held.append(controller)
            _write(os.path.join(path, "memory.swap.max"), 0)

    @property
    def procs_files(self) -> list[str]:
        return [os.path.join(p, "cgroup.procs") for p in self.paths]

    def describe(self) -> str:
        return f"cgroup {self.version} ({', '.join(self.held)})" if self.held else ""

    def pids(self) -> set[int]:
        found: set[int] = set()
        for path in self.procs_files:
            try:
                with open(path) as fh:
                    found.update(int(x) for x in fh.read().split())
            except (OSError, ValueError):
                pass
        return found

    def kill(self) -> None:
        for path in self.paths:
            _write(os.path.join(path, "cgroup.kill"), 1)  # v2 only; v1 below
        _kill_until_gone(self.pids)

    def remove(self) -> None:
        for path in self.paths:
            for _ in range(50):
                try:
                    os.rmdir(path)
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    time.sleep(0.01)
        self.paths = []


# -- the unsealed fallback's hiding list ---------------------------------------------------------


# Covered by a fresh, writable tmpfs of the worker's own (the shared temporary folders), and the
# folder whose fresh read-only tmpfs holds the allowed packages at SEALED_SITE.
_PRIVATE_TMP = ("/tmp", "/var/tmp", "/dev/shm")
_SITE_ROOT = "/opt"


def _under(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip("/") + "/")


def _fallback_hidden(keep: list[str], fresh: tuple[str, ...]) -> list[str]:
    """Folders and files to cover in the fallback's mount namespace: the repository, the homes,
    the usual data folders and the grader's temporary folder, except the paths the worker runs
    on (and the folders leading to them, whose other entries are covered one by one). The
    folders that get a fresh tmpfs anyway (``fresh``) are not listed."""
    from .._paths import repo_root

    keep = [os.path.realpath(k) for k in keep]
    roots = [str(repo_root()), "/home", "/root", "/srv", "/mnt", "/media", "/run", tempfile.gettempdir()]
    hidden: list[str] = []

    def visit(path: str, depth: int) -> None:
        if not os.path.lexists(path) or os.path.islink(path) or depth > 12:
            return
        if any(_under(path, f) for f in fresh) or any(k == path for k in keep):
            return
        if not any(k.startswith(path.rstrip("/") + "/") for k in keep):
            hidden.append(path)
            return
        try:
            children = sorted(os.listdir(path))
        except OSError:
            return
        for child in children:
            visit(os.path.join(path, child), depth + 1)

    for root in dict.fromkeys(os.path.realpath(r) for r in roots):
        if root != "/":  # TMPDIR=/ would cover the system itself
            visit(root, 0)
    return hidden


def _veiled_folders(paths: list[str], fresh: tuple[str, ...]) -> list[str]:
    """The first folder on the way to each of ``paths`` that other uids may not enter.

    A Python installed under a 0700 home (``/root/.pyenv``, ``~/.local/share/uv``) is out of
    reach of the worker once it drops its uid, and so is every module it imports lazily. The
    fallback covers each such folder with a fresh tmpfs (mode 0755) into which only the
    interpreter's own files are bound back, read-only: the worker can reach them and nothing
    else of that folder. Folders under ``fresh`` get a tmpfs of their own anyway.
    """
    veils: list[str] = []
    for path in paths:
        parts = path.strip("/").split("/")[:-1]
        for depth in range(1, len(parts) + 1):
            folder = "/" + "/".join(parts[:depth])
            if any(_under(folder, f) for f in fresh):
                break
            try:
                mode = os.stat(folder).st_mode
            except OSError:
                break
            if not mode & stat.S_IXOTH:
                veils.append(folder)
                break
    veils = list(dict.fromkeys(veils))
    return [v for v in veils if not any(o != v and _under(v, o) for o in veils)]


@lru_cache(maxsize=4)
def _fallback_mounts(tmpfs_bytes: int) -> dict:
    """What the fallback worker mounts in its own mount namespace before dropping its uid.

    The shared temporary folders always get a fresh tmpfs, wherever the checkout, the venv or
    the grader's temporary folder lie; NumPy is bound read-only under :data:`SEALED_SITE` in a
    fresh read-only ``/opt`` and imported from there (as in the sealed mode), so a venv under
    ``/tmp`` leaves nothing of it in the worker's ``/tmp``. A folder on the way to the
    interpreter that other uids may not enter (a 0700 home) gets a fresh read-only tmpfs too
    ("veil", see :func:`_veiled_folders`). Only the interpreter's files under one of those
    folders are bound back read-only at their own paths ("rebind").
    """
    exe = _python_exe()
    stdlib = os.path.dirname(os.path.realpath(os.__file__))
    # The interpreter is running already; its files serve lazy imports of the standard library.
    keep = [exe, stdlib, *(lib for lib, _ in _shared_libraries(exe))]
    # Beside the standard library on some systems; inside it on most (then it adds nothing).
    # (A venv's platstdlib names a folder that does not exist: only real ones are kept.)
    dynload = (os.path.join(b, "lib-dynload") for b in {sysconfig.get_path("platstdlib"), stdlib} if b)
    keep += [d for d in dynload if os.path.isdir(d)]
    site_root = _SITE_ROOT if os.path.isdir(_SITE_ROOT) else None
    packages = _allowed_package_binds()
    if site_root is None:  # nowhere to put the site: the packages stay readable where they are
        keep += packages.values()
        packages = {}
    real = list(dict.fromkeys(os.path.realpath(k) for k in keep if os.path.exists(k)))
    veil = _veiled_folders(real, (*_PRIVATE_TMP, _SITE_ROOT))
    fresh = (*_PRIVATE_TMP, _SITE_ROOT, *veil)
    rebind = [k for k in real if any(_under(k, f) for f in fresh)]
    rebind = [k for k in rebind if not any(o != k and _under(k, o) for o in rebind)]
    hide = _fallback_hidden(keep, fresh)
    if site_root is not None:
        # As in bubblewrap: the interpreter's own site-packages (a peer library installed there,
        # a copy of the course) is none of the worker's; NumPy comes from the site under /opt.
        hide += [p for m in ("site-packages", "dist-packages") if os.path.isdir(p := os.path.join(stdlib, m))]
    return {
        "tmpfs": [t for t in _PRIVATE_TMP if os.path.isdir(t)],
        "size": tmpfs_bytes,
        "site_root": site_root,
        "site": packages,
        "veil": veil,
        "rebind": rebind,
        "hide": hide,
    }


def _worker_env(home: str) -> dict:
    # Nothing of the grader's environment (its secret seed included) reaches the worker.
    return {
        "PATH": "/usr/bin:/bin",
        "HOME": home,
        "TMPDIR": home,
        "LANG": "C.UTF-8",
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "MPLBACKEND": "Agg",
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTHONHASHSEED": "0",
    }


def _blocked_paths(blocked) -> list[str]:
    """Source folders of the blocked packages and of the course (for the worker's audit hook)."""
    from .._paths import repo_root

    root = repo_root()
    paths = [
        str(root / "volvis_edu"),
        str(root / "datasets_gen"),
        str(root / "solutions"),
        str(root / "tests"),
    ]
    for name in blocked:
        top, _, rest = name.partition(".")
        try:
            spec = importlib.util.find_spec(top)
        except (ImportError, ValueError):
            continue
        if spec is None:
            continue
        if spec.submodule_search_locations:
            base = next(iter(spec.submodule_search_locations))
            paths.append(os.path.join(base, *rest.split(".")) if rest else base)
        elif spec.origin and not rest:
            paths.append(spec.origin)
    return sorted({os.path.realpath(p) for p in paths})


def read_secret_file(path) -> str:
    """The text of a secret file (the grading seed), refused when group or others may read it.

    As ssh does for private keys: a secret that other users of the machine can read is no
    secret, and the hidden cases would be hidden from nobody.

    Parameters
    ----------
    path : str or os.PathLike
        The seed file; its mode must give group and others nothing (``chmod 600``).

    Returns
    -------
    str
        The file's text, stripped.

    Raises
    ------
    ValueError
        When the file is not a regular file, or group or others have any access to it; the
        message says how to fix it.
    OSError
        When it cannot be opened.
    """
    fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ValueError(f"seed file {str(path)!r} is not a regular file")
        if st.st_mode & 0o077:
            raise ValueError(
                f"seed file {str(path)!r} has permissions {stat.S_IMODE(st.st_mode):04o}: other users "
                "of this machine may read it, so the hidden cases are not secret. Run "
                f"`chmod 600 {path}` and grade again."
            )
        with os.fdopen(fd, "r", encoding="utf-8", errors="replace", closefd=False) as fh:
            return fh.read().strip()
    finally:
        os.close(fd)


class OutputFlood(Exception):
    pass


class WorkerTimeout(Exception):
    pass


class WorkerDied(Exception):
    pass


class Worker:
    """One worker process holding one submission's functions.

    ``skip_cells`` maps a cell index to why it is not defined (it never finished at start-up);
    the worker adds to it, and a :class:`Session` hands it to the workers that follow.
    """

    def __init__(
        self,
        cells: list[tuple[int, str]],
        *,
        blocked=DEFAULT_BLOCKED,
        limits: Limits = Limits(),
        isolate: bool = True,
        forbidden=(),
        skip_cells: dict | None = None,
    ):
        self.cells = cells
        self.blocked = tuple(blocked)
        self.forbidden = tuple(forbidden)
        self.limits = limits
        self.isolate = isolate
        self.skip: dict[int, str] = {} if skip_cells is None else skip_cells
        self.proc: subprocess.Popen | None = None
        self.workdir: str | None = None
        self.protections = Protections()
        self.cell_reports: list[CellReport] = []
        self.defined: list[str] = []
        self.start_seconds = 0.0
        self._slot: _UidSlot | None = None
        self._cgroup: _TreeCgroup | None = None
        self._wfd: int | None = None
        self._rfd: int | None = None
        self._streams: dict[str, int] = {}
        self._captured: dict[str, bytearray] = {}
        self._counts: dict[str, int] = {}
        self._calling = False
        self._buf = bytearray()

    # -- lifecycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Start the worker and define the cells; a cell that never finishes is skipped.

        Raises :class:`SandboxUnavailable` when the sealed mode is required and missing, and
        :class:`WorkerDied` when the worker itself does not come up.
        """
        begin = time.perf_counter()
        if not self.isolate and require_sandbox():
            raise SandboxUnavailable(
                "the sealed sandbox is required, but this worker was asked to run unisolated"
            )
        mode = check_sandbox() if self.isolate else "none"
        note = sandbox_mode()[1] if self.isolate else "isolation switched off"
        for _ in range(len(self.cells) + 1):
            self._spawn(mode, note)
            stuck = self._load()
            if stuck is None:
                break
            self._teardown()
        self.start_seconds = time.perf_counter() - begin

    def _spawn(self, mode: str, note: str) -> None:
        lim = self.limits
        root = os.geteuid() == 0
        if root and mode != "none":
            self._slot = _UidSlot()
            self._cgroup = _TreeCgroup(f"w{self._slot.uid}", lim)
        uid = self._slot.uid if self._slot else None
        req_r, req_w = os.pipe()
        resp_r, resp_w = os.pipe()
        out_r, out_w = os.pipe()
        err_r, err_w = os.pipe()
        init: dict = {"sys_path": [], "blocked_paths": [], "mounts": None, "sealed": False}
        user_ns = False
        if mode == "bwrap":
            cmd, site = _bwrap_command(lim)
            init.update(sys_path=[site], sealed=True)
            cwd, home = "/", "/tmp"
            user_ns = not root
        else:
            init["blocked_paths"] = _blocked_paths(self.blocked)
            cmd = [sys.executable, "-I", "-B", str(WORKER_SCRIPT)]
            if mode == "unshare":
                prefix, user_ns = isolation_prefix()
                cmd = [*prefix, *cmd]
                init["mounts"] = _fallback_mounts(lim.tmpfs_bytes)
                init["sys_path"] = [SEALED_SITE]
                cwd, home = "/", "/tmp"
            else:
                self.workdir = tempfile.mkdtemp(prefix="volvis-grade-")
                cwd = home = self.workdir
        cmd = [*cmd, str(req_r), str(resp_w)]
        if self._cgroup and self._cgroup.paths:
            # Join the groups before bubblewrap forks, so every process of the tree is held.
            script = 'while [ "$1" != -- ]; do echo $$ > "$1" || exit 97; shift; done; shift; exec "$@"'
            cmd = ["/bin/sh", "-c", script, "volvis-worker", *self._cgroup.procs_files, "--", *cmd]
        self._buf = bytearray()
        try:
            self.proc = subprocess.Popen(
                cmd,
                stdin=subprocess.DEVNULL,
                stdout=out_w,
                stderr=err_w,
                cwd=cwd,
                env=_worker_env(home),
                start_new_session=True,
                pass_fds=(req_r, resp_w),
                close_fds=True,
            )
        finally:
            for fd in (req_r, resp_w, out_w, err_w):
                os.close(fd)
        for fd in (out_r, err_r, resp_r):
            os.set_blocking(fd, False)
        self._wfd, self._rfd = req_w, resp_r
        self._streams = {"stdout": out_r, "stderr": err_r}
        self._reset_output()
        own_uid = uid is not None
        limits = {
            "cpu_seconds": lim.cpu_seconds,
            "memory_bytes": lim.memory_bytes,
            "file_bytes": lim.file_bytes,
            "processes": lim.processes if own_uid else None,
            "max_result_bytes": lim.max_result_bytes,
        }
        self._send(
            {
                "op": "init",
                "cells": [{"index": i, "source": src} for i, src in self.cells if i not in self.skip],
                "blocked": list(self.blocked),
                "forbidden": list(self.forbidden),
                "prelude": PRELUDE,
                "limits": limits,
                "drop_uid": uid,
                "drop_gid": uid,
                **init,
            }
        )
        try:
            ready = self._receive(lim.startup_timeout)
        except WorkerTimeout:
            self.kill()
            raise WorkerDied(
                f"the worker did not start within {lim.startup_timeout:g} s (the machine may be "
                f"overloaded); its output: {self._tail_output()}"
            ) from None
        except WorkerDied as exc:
            raise WorkerDied(f"the worker did not start: {exc}; its output: {self._tail_output()}") from None
        if not isinstance(ready, dict) or not ready.get("ready"):
            self.kill()
            raise WorkerDied(f"the worker did not start: {self._tail_output()}")
        seen = ready.get("protections", {})
        fds = tuple(seen.get("fds", ())) if isinstance(seen.get("fds"), list) else ()
        expected = {0, 1, 2, req_r, resp_w}
        tree = self._cgroup.describe() if self._cgroup else ""
        own = own_uid and seen.get("uid") == uid and bool(seen.get("uid_dropped"))
        if own:
            tree = f"{tree} and RLIMIT_NPROC on its own uid" if tree else "RLIMIT_NPROC on its own uid"
        isolated = mode != "none"
        self.protections = Protections(
            rlimits={
                "cpu": f"{lim.cpu_seconds}s",
                "memory": f"{lim.memory_bytes >> 20}MB",
                "file": f"{lim.file_bytes >> 20}MB",
                **({"processes": lim.processes} if own else {}),
            },
            pid_namespace=bool(seen.get("pid_namespace")) and isolated,
            network_isolated=bool(seen.get("network_isolated")) and isolated,
            user_namespace=user_ns and isolated,
            uid_dropped=bool(seen.get("uid_dropped")),
            mode=mode,
            sealed_filesystem=mode == "bwrap",
            private_tmp=bool(seen.get("private_tmp")) and isolated,
            tmpfs_mb=lim.tmpfs_bytes >> 20 if mode == "unshare" or _tmpfs_size(1) else 0,
            own_uid=own,
            tree_limits=tree,
            inherited_fds=fds if fds and set(fds) <= expected else (),
            note=note,
        )

    def _load(self) -> int | None:
        """Read the worker's report of each cell; the index of a cell that did not finish, if any."""
        lim = self.limits
        deadline = time.monotonic() + lim.startup_timeout
        pending = [i for i, _ in self.cells if i not in self.skip]
        reports: dict[int, CellReport] = {}
        while True:
            current = pending[0] if pending else None
            budget = max(0.0, deadline - time.monotonic())
            if current is not None:
                budget = min(budget, lim.cell_timeout)
            try:
                message = self._receive(budget)
            except WorkerTimeout:
                if current is None:
                    # Every cell was defined and the worker went quiet: it is of no further use.
                    self.kill()
                    break
                self.skip[current] = (
                    f"defining this cell did not finish within {budget:g} s (an endless loop or a long "
                    "computation at the top level of the cell?); the other cells were defined without it"
                )
                return current
            except WorkerDied as exc:
                if current is None:
                    break
                self.skip[current] = f"defining this cell ended the worker: {exc}"
                return current
            if not isinstance(message, dict):
                continue
            if message.get("loaded"):
                names = message.get("defined", [])
                self.defined = (
                    [str(n) for n in names if isinstance(n, str)] if isinstance(names, list) else []
                )
                break
            index = message.get("cell")
            if isinstance(index, int) and index in pending:
                error = message.get("error")
                reports[index] = CellReport(
                    index,
                    None if error is None else str(error)[:2000],
                    str(message.get("traceback", ""))[:4000],
                )
                pending.remove(index)
        self.cell_reports = [
            CellReport(i, self.skip[i]) if i in self.skip else reports.get(i, CellReport(i, None))
            for i, _ in self.cells
        ]
        return None

    @property
    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def kill(self) -> None:
        """End the worker and every process of its tree."""
        if self.proc is not None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        if self._cgroup is not None:
            self._cgroup.kill()
        if self._slot is not None:
            _kill_uid(self._slot.uid)
        if self.proc is not None:
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
        self._drain_all()
        for fd in (self._wfd, self._rfd, *self._streams.values()):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._wfd = self._rfd = None
        self._streams = {}

    def _teardown(self) -> None:
        self.kill()
        if self._cgroup is not None:
            self._cgroup.remove()
            self._cgroup = None
        if self._slot is not None:
            self._slot.release()
            self._slot = None
        if self.workdir:
            shutil.rmtree(self.workdir, ignore_errors=True)
            self.workdir = None

    def close(self) -> None:
        # Killed, not asked to exit: a worker holds nothing worth a clean shutdown, a child the
        # submission left running must end as well, and waiting for the interpreter to
        # finalise would only add to every exercise's cost.
        self._teardown()

    # -- calls -----------------------------------------------------------------------------
    def call(self, function: str, args=(), kwargs=None) -> CallResult:
        self._reset_output()
        start = time.perf_counter()
        self._calling = True
        try:
            self._send(
                {
                    "op": "call",
                    "function": function,
                    "args": encode_value(list(args)),
                    "kwargs": encode_value(kwargs or {}),
                }
            )
            reply = self._receive(self.limits.call_timeout)
        except WorkerTimeout:
            arrived = len(self._buf)
            self.kill()
            error = (
                f"the answer was still arriving after {self.limits.call_timeout:g} s ({arrived >> 20} MB "
                "so far): return far less data"
                if arrived
                else f"no answer within {self.limits.call_timeout:g} s (an endless loop, or far too slow)"
            )
            return CallResult(
                "timeout", error=error, output=self._new_output(), seconds=time.perf_counter() - start
            )
        except OutputFlood:
            self.kill()
            return CallResult(
                "error",
                error=f"the function printed more than {self.limits.file_bytes >> 20} MB (File too large): "
                "print a few lines, not the data",
                output=self._new_output(),
                seconds=time.perf_counter() - start,
            )
        except WorkerDied as exc:
            self.kill()
            return CallResult(
                "crashed", error=str(exc), output=self._new_output(), seconds=time.perf_counter() - start
            )
        finally:
            self._calling = False
        seconds = time.perf_counter() - start
        self._drain_all()
        output = self._new_output()
        if not isinstance(reply, dict):
            return CallResult(
                "bad_output", error="the worker answered nonsense", output=output, seconds=seconds
            )
        if reply.get("ok"):
            try:
                value = decode_value(reply.get("result"))
            except (ValueError, TypeError) as exc:
                return CallResult(
                    "bad_output", error=f"the answer could not be read: {exc}", output=output, seconds=seconds
                )
            return CallResult("ok", value=value, output=output, seconds=seconds)
        kind = str(reply.get("kind", "Error"))
        status = "not_implemented" if kind == "NotImplementedError" else "error"
        status = (
            "missing" if kind == "NameError" and "is not defined" in str(reply.get("error", "")) else status
        )
        return CallResult(
            status,
            error=str(reply.get("error", ""))[:2000],
            traceback=str(reply.get("traceback", ""))[:4000],
            output=output,
            seconds=seconds,
        )

    # -- plumbing --------------------------------------------------------------------------
    def _send(self, obj) -> None:
        if self._wfd is None:
            raise WorkerDied("the worker is not running")
        data = (json.dumps(obj) + "\n").encode()
        view = memoryview(data)
        deadline = time.monotonic() + 30
        try:
            while view:
                # Keep draining the worker's output: a worker blocked on a full stdout pipe
                # would otherwise never read the request we are writing.
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise WorkerTimeout()
                watch = list(self._streams.values())
                readable, writable, _ = select.select(watch, [self._wfd], [], remaining)
                for fd in readable:
                    self._drain(fd)
                if writable:
                    n = os.write(self._wfd, view[: 1 << 16])
                    view = view[n:]
        except BrokenPipeError as exc:
            raise WorkerDied(self._death_reason()) from exc

    def _receive(self, timeout: float):
        deadline = time.monotonic() + timeout
        scanned = 0
        while (end := self._buf.find(b"\n", scanned)) < 0:
            scanned = len(self._buf)
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise WorkerTimeout()
            rfd = self._rfd
            if rfd is None:
                raise WorkerDied("the worker is not running")
            watch = [rfd, *self._streams.values()]
            readable, _, _ = select.select(watch, [], [], remaining)
            for fd in readable:
                if fd != rfd:
                    self._drain(fd)
                    continue
                try:
                    chunk = os.read(fd, 1 << 20)
                except BlockingIOError:
                    continue
                if not chunk:
                    self._drain_all()
                    raise WorkerDied(self._death_reason())
                self._buf += chunk
                if len(self._buf) > self.limits.max_result_bytes:
                    self.kill()
                    raise WorkerDied(
                        f"the answer is larger than {self.limits.max_result_bytes >> 20} MB, the most "
                        "the grader reads: return far less data"
                    )
        line = bytes(self._buf[:end])
        del self._buf[: end + 1]
        try:
            return json.loads(line)
        except ValueError:
            return None

    def _drain(self, fd: int) -> None:
        name = next((k for k, v in self._streams.items() if v == fd), None)
        if name is None:
            return
        cap = self.limits.output_chars * 4 + 64
        while True:
            try:
                chunk = os.read(fd, 1 << 16)
            except BlockingIOError:
                return
            except OSError:
                chunk = b""
            if not chunk:
                del self._streams[name]
                os.close(fd)
                return
            buf = self._captured[name]
            if len(buf) < cap:
                buf += chunk[: cap - len(buf)]
            self._counts[name] += len(chunk)
            if self._calling and self._counts[name] > self.limits.file_bytes:
                raise OutputFlood()

    def _drain_all(self) -> None:
        calling, self._calling = self._calling, False
        try:
            for fd in list(self._streams.values()):
                self._drain(fd)
        finally:
            self._calling = calling

    def _reset_output(self) -> None:
        self._drain_all()
        self._captured = {"stdout": bytearray(), "stderr": bytearray()}
        self._counts = {"stdout": 0, "stderr": 0}

    def _death_reason(self) -> str:
        if self.proc is None:
            return "the worker is not running"
        try:
            code = self.proc.wait(timeout=2)
        except subprocess.TimeoutExpired:
            return "the worker closed its channel"
        if code < 0:
            name = signal.Signals(-code).name if -code in signal.Signals._value2member_map_ else str(-code)
            return f"the process was killed by signal {name} (a crash, or a resource limit)"
        # Under unshare and bubblewrap, a child killed by a signal shows as 128 + signal.
        if code > 128 and code - 128 in signal.Signals._value2member_map_:
            return f"the process was killed by signal {signal.Signals(code - 128).name} (a crash, or a resource limit)"
        return f"the process exited with status {code} (did the code call exit()?)"

    def _stream_text(self, name: str) -> str:
        data = bytes(self._captured.get(name, b""))
        total = self._counts.get(name, 0)
        text = data.decode("utf-8", "replace")
        if len(text) > self.limits.output_chars or total > len(data):
            text = text[: self.limits.output_chars] + f"\n... [{total} bytes of output in all, cut]"
        return text

    def _new_output(self) -> str:
        out, err = self._stream_text("stdout"), self._stream_text("stderr")
        return (out + ("\n[stderr]\n" + err if err.strip() else "")).strip()

    def _tail_output(self) -> str:
        return self._new_output()[-1500:] or "(no output)"


class Session:
    """A submission's worker with recovery: a dead worker is restarted for the next call.

    A function that timed out or crashed the worker is not called again (its other cases are
    marked "skipped"), so one endless loop costs one timeout, not one per case. ``skip_cells``
    (shared between sessions of one submission) remembers cells that never finished at
    start-up, so a later worker does not wait for them again.
    """

    def __init__(
        self,
        cells,
        *,
        blocked=DEFAULT_BLOCKED,
        limits: Limits = Limits(),
        isolate: bool = True,
        forbidden=(),
        skip_cells: dict | None = None,
    ):
        self.cells, self.blocked, self.limits, self.isolate = cells, blocked, limits, isolate
        self.forbidden = tuple(forbidden)
        self.skip_cells: dict[int, str] = {} if skip_cells is None else skip_cells
        self.worker: Worker | None = None
        self.broken: dict[str, str] = {}
        self.first: Worker | None = None
        self.restarts = 0

    def _ensure(self) -> Worker:
        if self.worker is None or not self.worker.alive:
            if self.worker is not None:
                self.worker.close()
                self.restarts += 1
            self.worker = Worker(
                self.cells,
                blocked=self.blocked,
                limits=self.limits,
                isolate=self.isolate,
                forbidden=self.forbidden,
                skip_cells=self.skip_cells,
            )
            try:
                self.worker.start()
            except BaseException:
                self.worker.close()
                raise
            if self.first is None:
                self.first = self.worker
        return self.worker

    def start(self) -> Worker:
        return self._ensure()

    @property
    def protections(self) -> Protections:
        return self._ensure().protections if self.first is None else self.first.protections

    @property
    def cell_reports(self) -> list[CellReport]:
        return self.start().cell_reports if self.first is None else self.first.cell_reports

    def call(self, function: str, args=(), kwargs=None) -> CallResult:
        if function in self.broken:
            return CallResult("skipped", error=f"not run: {self.broken[function]}")
        try:
            worker = self._ensure()
        except (WorkerDied, WorkerTimeout, SandboxUnavailable, OSError, RuntimeError) as exc:
            return CallResult("crashed", error=f"the worker could not start: {exc}")
        result = worker.call(function, args, kwargs)
        if result.status in ("timeout", "crashed"):
            self.broken[function] = f"an earlier case of {function} ended with: {result.error}"
        return result

    def close(self) -> None:
        if self.worker is not None:
            self.worker.close()
        self.worker = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
