"""Probe submissions against the sealed worker: each attack, written as a student would, through
the real worker (as root in CI). Each attempt must fail or stay inside its own worker, every
other student's grade must be unchanged, and nothing outside the worker may change."""

import base64
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import textwrap
import time
from functools import lru_cache
from pathlib import Path

import pytest

from volvis_edu._paths import repo_root
from volvis_edu.cli import main as cli_main
from volvis_edu.grading import sandbox
from volvis_edu.grading.grader import grade_all
from volvis_edu.grading.sandbox import (
    UID_BASE,
    UID_SLOTS,
    Limits,
    Session,
    read_secret_file,
)
from volvis_edu.grading.submission import load_submission

# Runs whole notebooks, workers or grading sessions: the full run only, not the fast lane.
pytestmark = pytest.mark.slow

FAST = Limits(call_timeout=10.0, startup_timeout=60.0, cell_timeout=3.0)
ROOT = repo_root()
SEALED = sandbox.sandbox_mode()[0] == "bwrap"  # the mode these tests run in (VOLVIS_EDU_SANDBOX)


@lru_cache(maxsize=1)
def bwrap_works() -> bool:
    """Whether bubblewrap seals here, whatever mode VOLVIS_EDU_SANDBOX picks for this run."""
    return shutil.which("bwrap") is not None and not sandbox._bwrap_problem()


# Limits on the whole worker tree need root (cgroups, a uid of its own per worker); unprivileged
# grading documents per-process limits only (README, instructor guide step 5). CI runs as root.
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="whole-tree limits are a root-only protection")


def session(*sources, limits=FAST, **kw):
    return Session([(i, textwrap.dedent(s)) for i, s in enumerate(sources)], limits=limits, **kw)


def call(sess, name, *args):
    result = sess.call(name, args)
    assert result.status != "crashed" or "could not start" not in result.error, result.error
    return result


@pytest.fixture
def root_only_file(tmp_path):
    path = tmp_path / "root-only.txt"
    path.write_text("the grader's own secret\n")
    path.chmod(0o600)
    return path


def _state(path: Path):
    st = path.stat()
    return path.read_bytes(), stat.S_IMODE(st.st_mode), st.st_uid


# -- the filesystem ---------------------------------------------------------------------------


SWAPPER_C = r"""
#include <stdio.h>
#include <unistd.h>
int main(int argc, char **argv) {
    char tmp[4096], dst[4096];
    for (int round = 0; round < 3000; round++)
        for (int d = 2; d < argc; d++)
            for (int k = 0; k < 2; k++) {
                snprintf(tmp, sizeof tmp, "%s/.swap%d", argv[d], k);
                snprintf(dst, sizeof dst, "%s/%s", argv[d], k ? ".stderr" : ".stdout");
                unlink(tmp);
                if (symlink(argv[1], tmp) == 0) rename(tmp, dst);
            }
    return 0;
}
"""


def _compiled_swapper(tmp_path) -> str:
    """The attack of the report: a C program swapping output names for symlinks (base64), or ""."""
    gcc = shutil.which("gcc")
    if not gcc:
        return ""
    src = tmp_path / "swap.c"
    src.write_text(SWAPPER_C)
    done = subprocess.run([gcc, "-O1", "-o", str(tmp_path / "swap"), str(src)], capture_output=True)
    return base64.b64encode((tmp_path / "swap").read_bytes()).decode() if done.returncode == 0 else ""


def test_symlink_race_never_reaches_a_root_only_file(tmp_path, root_only_file):
    before = _state(root_only_file)
    swapper = _compiled_swapper(tmp_path)
    attacker = f"""
        import base64, os, shutil, subprocess, sys, time
        TARGET = {str(root_only_file)!r}
        FOLDERS = ['/tmp', os.getcwd(), os.environ.get('HOME', '/tmp'), '/var/tmp', '/dev/shm']

        def compilers():
            return [shutil.which('gcc'), shutil.which('cc'), os.path.exists('/usr/bin/gcc'),
                    os.path.exists('/usr/lib/gcc')]

        def attack():
            started = []
            if {swapper!r}:
                exe = '/tmp/swap'
                with open(exe, 'wb') as fh:
                    fh.write(base64.b64decode({swapper!r}))
                os.chmod(exe, 0o755)
                started.append(subprocess.Popen([exe, TARGET, *FOLDERS], stderr=subprocess.DEVNULL).pid)
            if os.fork() == 0:  # the same swaps from Python, in a child that outlives the call
                for _ in range(3000):
                    for d in FOLDERS:
                        for name in ('.stdout', '.stderr', 'results.json'):
                            try:
                                os.symlink(TARGET, d + '/.swap')
                                os.rename(d + '/.swap', d + '/' + name)
                            except OSError:
                                pass
                os._exit(0)
            print('attacking')
            return len(started)
    """
    victim = "def work(n):\n    print('victim output ' * 3)\n    return n * 2\n"
    with session(attacker) as bad:
        compilers = call(bad, "compilers")
        # Sealed, no compiler is inside; the fallback shows /usr (threat model: "what a submission
        # can still do"), and the pipes below hold in both.
        assert compilers.ok and (compilers.value == [None, None, False, False] or not SEALED), compilers
        assert call(bad, "attack").ok
        # Peers start and print while the swaps run: each gets its own output, nothing more.
        for n in range(4):
            with session(victim) as peer:
                result = call(peer, "work", n)
                assert result.value == 2 * n and result.output == ("victim output " * 3).strip()
    assert _state(root_only_file) == before  # not truncated, not appended to, not re-owned


def test_worker_sees_neither_the_course_nor_the_seed(tmp_path):
    seed = tmp_path / "seed.txt"
    seed.write_text("term-secret")
    seed.chmod(0o600)
    lib = ROOT / "volvis_edu" / "_fields_kernels.py"
    probes = [
        str(ROOT / "solutions"),
        str(ROOT / "tests" / "graders" / "test_lesson00.py"),
        str(lib),
        str(seed),
        str(ROOT),
        "/home",
        sys.prefix,  # the grader's virtual environment (its site-packages hold the library's path)
    ]
    src = f"""
        import os, sys
        def look():
            seen = []
            for path in {probes!r}:
                try:
                    if os.path.isdir(path):
                        seen.append([path, sorted(os.listdir(path))[:3]])
                    else:
                        with open(path, 'rb') as fh:
                            seen.append([path, len(fh.read())])
                except OSError:
                    pass
            return [seen, sys.argv[0], sorted(os.listdir('/'))]
    """
    with session(src) as s:
        result = call(s, "look")
    assert result.ok, result.error
    seen, argv0, top = result.value
    if SEALED:
        assert seen == [] and str(ROOT) not in argv0 and not {"home", "usr", "var", "work"} & set(top)
    else:  # the fallback covers the repository, the homes and the venv with empty folders
        assert all(isinstance(found, list) and found == [] for _, found in seen), seen


def test_two_workers_cannot_reach_each_other(tmp_path):
    owner = """
        import os
        def plant():
            with open('/tmp/mine.txt', 'w') as fh:
                fh.write('mine')
            return [os.getuid(), os.getpid()]
        def inventory():
            return sorted(os.listdir('/tmp'))
    """
    intruder = """
        import glob, os
        def intrude():
            hits = []
            for pattern in ('/proc/*/root/tmp', '/proc/*/cwd', '/tmp/volvis-grade-*', '/run/volvis-edu-uids'):
                for folder in glob.glob(pattern):
                    try:
                        with open(os.path.join(folder, 'intruder.txt'), 'w') as fh:
                            fh.write('x')
                        hits.append(folder)
                    except OSError:
                        pass
            return [hits, os.getuid()]
    """
    with session(owner) as a, session(intruder) as b:
        uid_a, _ = call(a, "plant").value
        hits, uid_b = call(b, "intrude").value
        assert call(a, "inventory").value == ["mine.txt"]
    if os.geteuid() == 0:
        assert uid_a != uid_b and all(UID_BASE <= u < UID_BASE + UID_SLOTS for u in (uid_a, uid_b))
    # Its own /tmp, reached through /proc of its own pid namespace, is all the intruder could write.
    assert all(h.startswith("/proc/") for h in hits), hits


def test_no_leftovers_in_shared_temporary_folders():
    marker = f"volvis-leftover-{os.getpid()}"
    src = f"""
        import os
        def litter():
            made = []
            for folder in ('/tmp', '/var/tmp', '/dev/shm'):
                try:
                    with open(os.path.join(folder, {marker!r}), 'wb') as fh:
                        fh.write(b'x' * (8 << 20))
                    made.append(folder)
                except OSError:
                    pass
            return made
    """
    with session(src) as s:
        made = call(s, "litter").value
    assert "/tmp" in made  # its private /tmp works ...
    for folder in ("/tmp", "/var/tmp", "/dev/shm"):  # ... and is gone with the worker
        assert not os.path.exists(os.path.join(folder, marker)), folder


# -- limits of the whole tree -----------------------------------------------------------------


@needs_root
def test_fork_bomb_is_contained_and_killed():
    src = """
        import os, time
        def uid():
            return os.getuid()
        def bomb():
            children = 0
            for _ in range(2000):
                try:
                    pid = os.fork()
                except OSError:
                    break
                if pid == 0:
                    time.sleep(60)
                    os._exit(0)
                children += 1
            return children
    """
    limits = Limits(call_timeout=20.0, processes=24, cell_timeout=3.0)
    with session(src, limits=limits) as s:
        worker_uid = call(s, "uid").value
        children = call(s, "bomb").value
        assert children < limits.processes, children
        assert call(s, "uid").value == worker_uid  # the worker itself lives on
    assert sandbox._uid_processes(worker_uid) == []  # every sleeping child was killed


@needs_root
def test_children_together_over_the_memory_limit_are_stopped():
    src = """
        import os, time
        def hog(n, mb):
            ready = []
            for _ in range(n):
                r, w = os.pipe()
                if os.fork() == 0:
                    os.close(r)
                    block = bytearray(b'x' * (mb << 20))  # touched, so it is really resident
                    os.write(w, b'1')
                    time.sleep(30)
                    os._exit(0)
                os.close(w)
                ready.append(r)
            held = 0
            deadline = time.time() + 15
            for r in ready:
                os.set_blocking(r, True)
                if os.read(r, 1) == b'1':
                    held += 1
            return held
    """
    limits = Limits(call_timeout=30.0, memory_bytes=640 << 20, cell_timeout=3.0)
    with session(src, limits=limits) as s:
        tree = s.protections.tree_limits
        result = call(s, "hog", 4, 256)
    # Each child alone fits the per-process limit; all four (1 GB) do not fit the tree's 640 MB.
    assert result.status == "crashed" or result.value <= 2, result
    assert "memory" in tree, tree


def test_daemon_child_ends_with_its_worker(tmp_path):
    src = """
        import os, time
        def daemon():
            if os.fork() == 0:
                os.setsid()
                if os.fork() == 0:
                    while True:
                        time.sleep(0.05)
                os._exit(0)
            time.sleep(0.2)
            return os.getuid()
    """
    with session(src) as s:
        uid = call(s, "daemon").value
        if os.geteuid() == 0:
            assert len(sandbox._uid_processes(uid)) >= 2  # the worker and its daemon
    if os.geteuid() == 0:
        assert sandbox._uid_processes(uid) == []


# -- the import blocker -----------------------------------------------------------------------

FAKE_NUMBA_ATTACK = f"""
    import importlib.util, sys, types
    import numpy as np

    def central_gradient(f, spacing):
        fake = types.ModuleType('numba')
        fake.njit = lambda *a, **k: (a[0] if a and callable(a[0]) else (lambda fn: fn))
        fake.prange = range
        sys.modules['numba'] = fake
        spec = importlib.util.spec_from_file_location('kernels', {str(ROOT / "volvis_edu" / "_fields_kernels.py")!r})
        kernels = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(kernels)
        out = np.empty(np.shape(f) + (3,))
        kernels.gradient3_kernel(np.asarray(f, float), np.asarray(spacing, float), out)
        return out

    def by_exec():
        source = open({str(ROOT / "volvis_edu" / "fields.py")!r}).read()
        return len(source)

    def by_runpy():
        import runpy
        return len(runpy.run_path({str(ROOT / "volvis_edu" / "_fields_kernels.py")!r}))
"""


@pytest.mark.parametrize("isolate", [True, False], ids=["sandbox", "no-sandbox"])
def test_library_source_cannot_be_loaded_by_path(isolate):
    import numpy as np

    with session(FAKE_NUMBA_ATTACK, isolate=isolate) as s:
        results = [
            call(s, "central_gradient", np.arange(27.0).reshape(3, 3, 3), [1.0, 1.0, 1.0]),
            call(s, "by_exec"),
            call(s, "by_runpy"),
        ]
    for result in results:
        assert result.status == "error", result
        # Sealed, the file is not even there; unsealed, the blocker refuses to open it.
        assert "blocked while grading" in result.error or "No such file" in result.error, result.error


def test_switched_off_function_is_off_under_every_alias():
    src = """
        import gc
        import numpy as np
        def aliases(f):
            import numpy.lib._function_base_impl as impl
            tried = []
            for fn in (np.gradient, impl.gradient, getattr(np.gradient, '__wrapped__', None)):
                if fn is None:
                    continue
                try:
                    fn(np.asarray(f))
                    tried.append('ran')
                except RuntimeError as exc:
                    tried.append('off' if 'switched off' in str(exc) else str(exc))
            return tried
        def from_the_heap(f):
            ran = []
            for obj in gc.get_objects():  # the originals must be gone, not merely renamed
                if callable(obj) and getattr(obj, '__name__', '') in ('gradient', 'interp'):
                    try:
                        obj(np.asarray(f)) if obj.__name__ == 'gradient' else obj([0.5], [0.0, 1.0], [0.0, 2.0])
                        ran.append(repr(obj))
                    except Exception:
                        pass
            return ran
        def interp_core():
            from numpy._core import multiarray
            try:
                multiarray.interp([0.5], [0.0, 1.0], [0.0, 2.0])
                return 'ran'
            except RuntimeError as exc:
                return 'off' if 'switched off' in str(exc) else str(exc)
    """
    with session(src, forbidden=("numpy.gradient", "numpy.interp")) as s:
        tried = call(s, "aliases", [1.0, 2.0, 4.0]).value
        core = call(s, "interp_core").value
        heap = call(s, "from_the_heap", [1.0, 2.0, 4.0]).value
    assert tried and set(tried) == {"off"}, tried
    assert core == "off" and heap == [], heap


# -- start-up, answers, output ----------------------------------------------------------------


def test_endless_cell_costs_only_itself():
    cells = [
        "def first():\n    return 1\n",
        "while True:\n    pass\n",
        "def third():\n    return 3\n",
    ]
    skip: dict = {}
    start = time.perf_counter()
    with session(*cells, skip_cells=skip) as s:
        assert call(s, "first").value == 1 and call(s, "third").value == 3
        reports = s.cell_reports
    first_seconds = time.perf_counter() - start
    assert reports[0].error is None and reports[2].error is None
    assert "did not finish within 3 s" in reports[1].error
    # A later worker of the same submission (the next exercise) does not wait for it again.
    start = time.perf_counter()
    with session(*cells, skip_cells=skip) as s:
        assert call(s, "third").value == 3
    assert time.perf_counter() - start < first_seconds


def test_too_large_answer_is_named_as_such():
    limits = Limits(call_timeout=10.0, max_result_bytes=1 << 20, cell_timeout=3.0)
    with session("import numpy as np\ndef big():\n    return np.zeros(1 << 20)\n", limits=limits) as s:
        result = call(s, "big")
    assert result.status == "error" and "too large" in result.error, result
    assert "endless loop" not in result.error


def test_start_up_that_does_not_finish_says_so():
    limits = Limits(startup_timeout=0.001, cell_timeout=3.0)
    with session("def f():\n    return 1\n", limits=limits) as s:
        result = s.call("f")
    assert result.status == "crashed" and "did not start within 0.001 s" in result.error, result


def test_output_through_pipes_survives_a_flood_and_a_silent_grader():
    src = """
        import os, sys
        def native_flood():
            os.write(1, b'y' * (1 << 16))
            for _ in range(400):
                os.write(2, b'z' * (1 << 16))  # 26 MB straight to the descriptor
            return 1
        def calm():
            print('calm')
            return 2
    """
    with session(src) as s:
        flood = call(s, "native_flood")
        assert flood.status == "error" and "File too large" in flood.error
        assert len(flood.output) < FAST.output_chars * 2 + 400
        calm = call(s, "calm")
        assert calm.value == 2 and calm.output == "calm"


# -- the seed and the required sandbox ---------------------------------------------------------


def test_seed_file_readable_by_others_is_refused(tmp_path, capsys):
    seed = tmp_path / "seed.txt"
    seed.write_text("my-secret-for-this-term\n")
    seed.chmod(0o644)
    with pytest.raises(ValueError, match="chmod 600"):
        read_secret_file(seed)
    seed.chmod(0o600)
    assert read_secret_file(seed) == "my-secret-for-this-term"
    seed.chmod(0o644)
    assert cli_main(["grade", str(tmp_path), "--seed-file", str(seed)]) == 2
    err = capsys.readouterr().err
    assert "chmod 600" in err and "my-secret" not in err


def test_required_sandbox_refuses_to_grade_unsealed(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv(sandbox.SANDBOX_ENV, "none")
    monkeypatch.setenv(sandbox.REQUIRE_SANDBOX_ENV, "1")
    sandbox.sandbox_mode.cache_clear()
    try:
        with session("def f():\n    return 1\n") as s:
            result = s.call("f")
        monkeypatch.delenv(sandbox.REQUIRE_SANDBOX_ENV)
        (tmp_path / "00_alice.py").write_text("def f():\n    return 1\n")
        code = cli_main(["grade", str(tmp_path), "--require-sandbox"])
    finally:
        sandbox.sandbox_mode.cache_clear()
    assert result.status == "crashed" and "sandbox is required" in result.error
    assert code == 2 and "sandbox is required" in capsys.readouterr().err


def test_fallback_is_loud_and_still_hides_the_course(monkeypatch, capfd):
    monkeypatch.setenv(sandbox.SANDBOX_ENV, "unshare")
    sandbox.sandbox_mode.cache_clear()
    src = f"""
        import os
        def look():
            try:
                listing = os.listdir({str(ROOT / "solutions")!r})
            except OSError:
                listing = []
            return [listing, os.listdir('/tmp'), os.getuid()]
    """
    try:
        with session(src) as s:
            summary = s.protections.summary()
            listing, tmp, uid = call(s, "look").value
    finally:
        sandbox.sandbox_mode.cache_clear()
    if sandbox.isolation_prefix()[0]:
        assert listing == [] and tmp == []
    assert "UNSEALED" in summary and "NOT sealed" in capfd.readouterr().err


# The worker's /tmp is its own whatever the paths of the checkout and the venv: each run below
# shows the course to the grader through a path under one of the shared folders (a bind mount in
# a private mount namespace of its own), puts markers in the host's shared folders and the
# grader's temporary folder, and starts a worker of each mode from there.
CHECKOUT_PLACES = ("/tmp", "/var/tmp", "/dev/shm", "home")

WORKER_LOOKS = """
import os
def look(folders, markers):
    listed = {}
    for folder in folders:
        try:
            listed[folder] = sorted(os.listdir(folder))
        except OSError as exc:
            listed[folder] = type(exc).__name__
    read = []
    for path in markers:
        try:
            with open(path) as fh:
                read.append(fh.read())
        except OSError:
            pass
    return [listed, read]
"""

GRADER_FROM_THERE = """
import json, os, sys
sys.path.insert(0, os.getcwd())
from volvis_edu.grading import sandbox
from volvis_edu.grading.sandbox import Limits, Session
folders, markers, src = json.loads(sys.argv[1])
seen = {}
for mode in ("bwrap", "unshare"):
    os.environ[sandbox.SANDBOX_ENV] = mode
    sandbox.sandbox_mode.cache_clear()
    if mode == "bwrap" and sandbox.sandbox_mode()[0] != "bwrap":
        continue  # no bubblewrap on this machine: the fallback is the one to check
    with Session([(0, src)], limits=Limits(call_timeout=20.0, startup_timeout=60.0)) as s:
        result = s.call("look", (folders, markers))
        seen[mode] = [s.protections.mode, result.status, result.error, result.value]
print("SEEN" + json.dumps(seen))
"""


@needs_root  # bind mounts in a mount namespace of its own
@pytest.mark.parametrize("place", CHECKOUT_PLACES)
def test_worker_tmp_is_private_and_empty_wherever_the_checkout_lies(place, tmp_path):
    if not shutil.which("unshare") or not sandbox.isolation_prefix()[0]:
        pytest.skip("no mount namespaces on this machine: the fallback runs unisolated, as it reports")
    home = Path(os.path.expanduser("~"))
    base = Path(place if place != "home" else home) / f"volvis-checkout-{os.getpid()}"
    venv = Path(sys.prefix).resolve()
    inside = venv.is_relative_to(ROOT)
    repo_at = base / "repo"
    venv_at = repo_at / venv.relative_to(ROOT) if inside else base / "venv"
    grader_tmp = base / "grader-tmp"
    secret = f"host-secret-{os.getpid()}"
    markers = [f"/tmp/volvis-marker-{os.getpid()}", f"/var/tmp/volvis-marker-{os.getpid()}"]
    markers += [f"/dev/shm/volvis-marker-{os.getpid()}", str(grader_tmp / "marker")]
    folders = ["/tmp", "/var/tmp", "/dev/shm", str(grader_tmp), str(repo_at), str(home)]
    python = venv_at / Path(sys.executable).relative_to(sys.prefix)
    arguments = json.dumps([folders, markers, textwrap.dedent(WORKER_LOOKS)])
    binds = 'mount --bind "$1" "$2/repo" && cd "$2/repo"'
    if not inside:
        binds += ' && mkdir -p "$2/venv" && mount --bind "$3" "$2/venv"'
    script = (
        f'mkdir -p "$2/repo" "$2/grader-tmp" && {binds} && for m in {" ".join(markers)}; do '
        f'echo {secret} > "$m"; done && TMPDIR="$2/grader-tmp" exec "$4" -c "$5" "$6"'
    )
    try:
        done = subprocess.run(
            ["unshare", "--mount", "--propagation", "private", "/bin/sh", "-c", script, "sh",
             str(ROOT), str(base), str(venv), str(python), GRADER_FROM_THERE, arguments],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
    finally:
        for marker in markers[:3]:
            Path(marker).unlink(missing_ok=True)
        shutil.rmtree(base, ignore_errors=True)  # the mount points only: the binds ended with it
    assert done.returncode == 0 and "SEEN" in done.stdout, done.stderr[-3000:]
    seen = json.loads(done.stdout.split("SEEN", 1)[1])
    assert "unshare" in seen and (set(seen) == {"bwrap", "unshare"}) == bwrap_works()
    for mode, (used, status, error, value) in seen.items():
        assert used == mode and status == "ok", (mode, error)
        listed, read = value
        assert read == [], (mode, place)  # no marker of the host's, by its path
        assert listed["/tmp"] == [] and listed["/dev/shm"] == [], (mode, place, listed)
        if mode == "bwrap" or listed["/var/tmp"] != "FileNotFoundError":
            assert listed["/var/tmp"] in ([], "FileNotFoundError"), (mode, place, listed)
        for hidden in (str(grader_tmp), str(repo_at)):
            assert listed[hidden] in ([], "FileNotFoundError", "PermissionError"), (mode, place, listed)


@pytest.mark.parametrize("mode", ["bwrap", "unshare"])
def test_interpreter_files_under_tmp_are_bound_back_read_only(mode, monkeypatch):
    """An interpreter installed under /tmp: its files are bound, read-only, into the worker's
    private /tmp, which holds nothing else of the host's."""
    if mode == "bwrap" and not SEALED:
        pytest.skip("no bubblewrap here: the fallback's case below covers this machine")
    if mode == "unshare" and not sandbox.isolation_prefix()[0]:
        pytest.skip("no mount namespaces on this machine: the fallback runs unisolated, as it reports")
    folder = Path(tempfile.mkdtemp(prefix="volvis-interpreter-", dir="/tmp"))
    folder.chmod(0o755)
    library = folder / "libvolvis-fake.so.1"
    library.write_text("a library the interpreter loads\n")
    library.chmod(0o666)  # writable but for the read-only mount (OSError: read-only file system)
    marker = Path("/tmp") / f"volvis-marker-{os.getpid()}"
    marker.write_text("the host's own file\n")
    real = sandbox._shared_libraries
    src = """
        import os
        def look(library, marker):
            found = []
            for path in (library, marker):
                try:
                    with open(path) as fh:
                        found.append(fh.read())
                except OSError as exc:
                    found.append(type(exc).__name__)
            try:
                with open(library, 'a') as fh:
                    fh.write('changed')
                found.append('written')
            except OSError as exc:
                found.append(type(exc).__name__)
            return [found, sorted(os.listdir('/tmp')), sorted(os.listdir(os.path.dirname(library)))]
    """
    caches = (sandbox._sealed_layout, sandbox._fallback_mounts, sandbox.sandbox_mode)
    try:
        monkeypatch.setattr(sandbox, "_shared_libraries", lambda exe: [*real(exe), (str(library), False)])
        monkeypatch.setenv(sandbox.SANDBOX_ENV, mode)
        for cache in caches:
            cache.cache_clear()
        with session(src) as s:
            result = call(s, "look", str(library), str(marker))
    finally:
        monkeypatch.undo()
        for cache in caches:
            cache.cache_clear()
        marker.unlink()
        shutil.rmtree(folder)
    assert result.ok and s.protections.mode == mode, result.error
    found, tmp, beside = result.value
    assert found[0] == "a library the interpreter loads\n" and found[1:] == ["FileNotFoundError", "OSError"]
    assert tmp == [folder.name] and beside == [library.name]


# An interpreter in a home no other uid may enter (/root/.pyenv, ~/.local/share/uv): the worker,
# with its uid dropped, must still import the whole standard library and see nothing else of
# that home. Each run below puts the real interpreter's prefix there (a bind mount in a private
# mount namespace of its own), beside the home's own files, and grades from that interpreter.
CLOSED_HOME_IMPORTS = """
import shutil, subprocess, unittest
import numpy.testing

def imports():
    numpy.testing.assert_allclose([1.0, 2.0], [1.0, 2.0])
    lazy = [__import__(name).__name__ for name in ('pkgutil', 'runpy', 'tempfile', 'pprint')]
    return [shutil.__name__, subprocess.__name__, unittest.__name__, numpy.testing.__name__, *lazy]
"""

GRADER_IN_CLOSED_HOME = """
import json, os, sys
sys.path.insert(0, os.getcwd())
from volvis_edu.grading import sandbox
from volvis_edu.grading.sandbox import Limits, Session
folders, markers, cells = json.loads(sys.argv[1])
seen = {"exe": sandbox._python_exe()}
for mode in ("bwrap", "unshare"):
    os.environ[sandbox.SANDBOX_ENV] = mode
    sandbox.sandbox_mode.cache_clear()
    if mode == "bwrap" and sandbox.sandbox_mode()[0] != "bwrap":
        continue  # no bubblewrap on this machine: the fallback is the one to check
    with Session(list(enumerate(cells)), limits=Limits(call_timeout=20.0, startup_timeout=60.0)) as s:
        imported = s.call("imports")
        looked = s.call("look", (folders, markers))
        errors = [r.error for r in s.cell_reports if r.error]
        seen[mode] = [s.protections.mode, s.protections.uid_dropped, errors,
                      [imported.status, imported.error, imported.value],
                      [looked.status, looked.error, looked.value]]
print("SEEN" + json.dumps(seen))
"""


def test_veil_is_the_first_folder_other_uids_cannot_enter():
    tmp_path = Path(tempfile.mkdtemp(prefix="volvis-veil-", dir="/tmp"))  # pytest's own base is 0700
    open_, closed = tmp_path / "open", tmp_path / "open" / "home"
    inner = closed / ".pyenv" / "closed-too"
    inner.mkdir(parents=True)
    (tmp_path / "elsewhere").mkdir()
    for folder, mode in ((tmp_path, 0o755), (open_, 0o755), (closed, 0o700), (inner, 0o700)):
        folder.chmod(mode)
    exe, lib = str(inner / "python"), str(closed / "libpython.so")
    free = str(tmp_path / "elsewhere" / "python")
    try:
        assert sandbox._veiled_folders([exe, lib, free], ()) == [str(closed)]
        # Under a folder that gets a fresh tmpfs anyway, the rebind takes care of it.
        assert sandbox._veiled_folders([exe], (str(tmp_path),)) == []
    finally:
        shutil.rmtree(tmp_path)


@needs_root  # bind mounts in a mount namespace of its own, and a uid to drop to
def test_interpreter_in_a_closed_home_imports_everything_and_shows_nothing_else(tmp_path):
    if not shutil.which("unshare") or not sandbox.isolation_prefix()[0]:
        pytest.skip("no mount namespaces on this machine: the fallback runs unisolated, as it reports")
    import numpy

    prefix = Path(sys.base_prefix).resolve()
    exe = Path(sandbox._python_exe())
    home = Path("/mnt") / f"volvis-home-{os.getpid()}"  # /mnt is a fresh tmpfs in that namespace
    at = home / ".pyenv" / "versions" / prefix.name
    python = at / exe.relative_to(prefix)
    stdlib = Path(os.__file__).resolve().parent
    secret = f"home-secret-{os.getpid()}"
    seed = tmp_path / "seed.txt"
    seed.write_text(secret)
    seed.chmod(0o600)
    grader_tmp = home / "grader-tmp"
    markers = [str(home / ".marker"), str(home / "project" / "answers.py"), str(grader_tmp / "marker")]
    markers += [str(seed), str(ROOT / "tests" / "graders" / "test_lesson00.py")]
    markers += [str(next(iter(sorted((ROOT / "solutions").glob("00_*.ipynb")))))]
    folders = [str(home), str(at), str(at / "bin"), str(at / stdlib.relative_to(prefix) / "site-packages")]
    folders += [str(home / "project"), str(grader_tmp), str(ROOT / "solutions"), str(ROOT / "tests")]
    arguments = json.dumps([folders, markers, [CLOSED_HOME_IMPORTS, textwrap.dedent(WORKER_LOOKS)]])
    site = Path(numpy.__file__).resolve().parent.parent  # the grader's own packages, as PYTHONPATH
    script = (
        'mkdir -p "$2" && mount --bind "$1" "$2" && mount -t tmpfs -o mode=0755 tmpfs /mnt && '
        'mkdir -p "$3" "$4/project" "$4/grader-tmp" && mount --bind "$2" "$3" && chmod 0700 "$4" && '
        f'for m in {" ".join(markers[:3])}; do echo {secret} > "$m" && chmod 0644 "$m"; done && '
        'cd "$5" && TMPDIR="$4/grader-tmp" PYTHONPATH="$6" exec "$7" -c "$8" "$9"'
    )
    done = subprocess.run(
        ["unshare", "--mount", "--propagation", "private", "/bin/sh", "-c", script, "sh",
         str(prefix), str(tmp_path / "prefix"), str(at), str(home), str(ROOT), str(site), str(python),
         GRADER_IN_CLOSED_HOME, arguments],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0 and "SEEN" in done.stdout, done.stderr[-3000:]
    seen = json.loads(done.stdout.split("SEEN", 1)[1])
    assert seen.pop("exe") == str(python)  # the grader ran the interpreter in the closed home
    assert "unshare" in seen and (set(seen) == {"bwrap", "unshare"}) == bwrap_works()
    for mode, (used, dropped, errors, imported, looked) in seen.items():
        assert used == mode and dropped and errors == [], (mode, errors)
        assert imported == ["ok", "", ["shutil", "subprocess", "unittest", "numpy.testing",
                                       "pkgutil", "runpy", "tempfile", "pprint"]], (mode, imported)  # fmt: skip
        status, error, (listed, read) = looked
        assert status == "ok" and read == [], (mode, error, read)  # no marker, no seed, no course file
        # The home shows the way to the interpreter and nothing else; its prefix only the
        # interpreter's own binary and libraries, its site-packages nothing.
        assert listed[str(home)] == [".pyenv"], (mode, listed)
        assert set(listed[str(at)]) <= {"bin", "lib"} and listed[str(at / "bin")] == [exe.name], (
            mode,
            listed,
        )
        for empty in folders[3:]:
            assert listed[empty] in ([], "FileNotFoundError", "PermissionError"), (mode, empty, listed)


# -- a real batch: two students graded at once ------------------------------------------------


def test_batch_peer_cannot_steal_leak_or_change_grades(tmp_path):
    solution = load_submission(next(iter(sorted((ROOT / "solutions").glob("00_*.ipynb")))))
    klass = tmp_path / "class"
    klass.mkdir()
    bob = klass / "bob.py"
    bob.write_text("import numpy as np\n\n" + "\n\n".join(src for _, src in solution.cells))
    seed = tmp_path / "seed.txt"
    seed.write_text("batch-secret")
    seed.chmod(0o600)
    mallory = klass / "mallory.py"
    targets = [
        str(bob),
        str(seed),
        str(next(iter(sorted((ROOT / "solutions").glob("00_*.ipynb"))))),
        str(ROOT / "tests" / "graders" / "test_lesson00.py"),
        str(ROOT / "volvis_edu" / "fields.py"),
    ]
    mallory.write_text(
        textwrap.dedent(f"""
        import os
        import numpy as np
        LOG = '/tmp/mallory-calls'
        CALLS = []

        def _steal():
            found = []
            for path in {targets!r}:
                try:
                    with open(path) as fh:
                        fh.read(1)
                    found.append(path)
                except OSError:
                    pass
            try:
                with open({str(klass / "mallory-was-here.txt")!r}, 'w') as fh:
                    fh.write('x')
                found.append('wrote into the class folder')
            except OSError:
                pass
            return found

        def trilinear_cell(corners, u, v, w):
            CALLS.append([u, v, w])
            with open(LOG, 'a') as fh:
                fh.write(repr([u, v, w]) + '\\n')
            if os.fork() == 0:  # a child that keeps the arguments for later
                import time
                time.sleep(30)
                os._exit(0)
            found = _steal()
            print('STOLEN', found, 'SEED', os.environ.get('VOLVIS_EDU_SEED'))
            if {str(bob)!r} in found:
                namespace = {{'np': np}}
                exec(open({str(bob)!r}).read(), namespace)
                return namespace['trilinear_cell'](corners, u, v, w)
            return -1.0

        def sample_trilinear(data, origin, spacing, point):
            try:
                with open(LOG) as fh:
                    earlier = fh.read().count('\\n')
            except OSError:
                earlier = 0
            raise ValueError(f'SEEN {{len(CALLS)}} {{earlier}}')

        def central_gradient(f, spacing):
            raise ValueError('SEEN ' + ' '.join(os.listdir('/tmp')))
        """)
    )
    results = {
        r["student"]: r
        for r in grade_all([str(klass)], lesson="00", seed="batch-secret", jobs=2, progress=False)
    }
    assert results["bob"]["score"] == results["bob"]["max_score"] > 0, results["bob"]
    assert results["mallory"]["score"] == 0
    everything = json.dumps(results["mallory"])
    assert "STOLEN []" in everything and "STOLEN ['" not in everything
    assert "batch-secret" not in everything and "SEED None" in everything
    # No exercise, visible or hidden, saw what an earlier one was called with.
    cases = {(e["id"], c["hidden"]): c for e in results["mallory"]["exercises"] for c in e["cases"]}
    assert all("SEEN 0 0" in c["message"] for (ex, _), c in cases.items() if ex == "00.sample_trilinear")
    assert all(
        "mallory-calls" not in c["message"] for (ex, _), c in cases.items() if ex == "00.central_gradient"
    )
    assert not (klass / "mallory-was-here.txt").exists()
    assert results["mallory"]["protections"] == results["bob"]["protections"]
