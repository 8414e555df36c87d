"""Every lesson in a real browser: JupyterLab + headless Chromium (Playwright), end to end.

nbclient only proves the kernel side. Widgets and the pyvista trame views are drawn by the
browser, so this test opens a copy of each ``lessons/NN_*.ipynb`` (the student's version) in one
JupyterLab server, runs all cells and checks, for every lesson,

- what the nbclient run of the lessons used to check: every cell ran, no error output, the
  stubs say "not implemented yet" and no check says "all public cases pass" (read from the
  notebook as JupyterLab saves it);
- every widget output renders (no "Loading widget..." left), and moving the first slider of
  each widget cell changes that cell's output (a picture or a text). Where the cell's output
  depends on a function the student has not written yet it says "not implemented": then the
  slider's readout must move, and the test says so;
- every trame view (an iframe) draws a ``canvas`` with a picture in it (not a blank rectangle).

Lesson 00 keeps its detailed checks (the Explore cell's sliders redraw its picture; the
isosurface view draws the shaded surface). Widgets and views are found in the page, not by cell
number. The lessons are not run a second time under nbclient: this test is their run.

It saves screenshots under the test's tmp dir and, when ``VOLVIS_EDU_SCREENSHOT_DIR`` is set,
there too. Needs Debian's ``/usr/bin/chromium`` (``apt-get install -y chromium``; no
``playwright install``): without it the test skips, except under ``CI`` where it fails.

Run: ``CI=1 .venv/bin/python -m pytest tests/test_browser.py -q -o addopts= -s -k 00``.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import nbformat
import pytest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
LESSONS = sorted((REPO / "lessons").glob("[0-9][0-9]_*.ipynb"))
CHROMIUM = Path(os.environ.get("VOLVIS_EDU_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SCREENSHOT_ENV = "VOLVIS_EDU_SCREENSHOT_DIR"
VIEWPORT = {"width": 1400, "height": 1500}  # tall enough for the Explore cell in one shot

SERVER_READY_S = 60  # measured ~5 s
PAGE_READY_S = 90  # JupyterLab loads its bundles, the kernel starts
RUN_ALL_S = 900  # one lesson's cells, cold numba compiles included, on 2 loaded cores
WIDGET_S = 60
CANVAS_S = 60


# --------------------------------------------------------------------------------------------
# Helpers


def _require_chromium() -> None:
    if CHROMIUM.exists():
        return
    reason = (
        f"{CHROMIUM} not found: install it with `apt-get install -y chromium` "
        "(Playwright drives Debian's Chromium; `playwright install` is not used)"
    )
    if os.environ.get("CI"):
        pytest.fail(f"CI is set but {reason}", pytrace=False)
    pytest.skip(reason)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _tail(path: Path, n: int = 4000) -> str:
    try:
        return path.read_text(errors="replace")[-n:]
    except OSError as exc:
        return f"<cannot read {path}: {exc}>"


def _wait_for(predicate: Callable[[], object], timeout: float, what: str, interval: float = 0.5):
    """Poll ``predicate`` until it returns something truthy; fail after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    last = None
    while True:
        last = predicate()
        if last:
            return last
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(interval)


@dataclass
class Lab:
    base_url: str
    token: str
    root: Path
    notebook: str
    log: Path

    def api(self, path: str):
        request = urllib.request.Request(
            f"{self.base_url}{path}", headers={"Authorization": f"token {self.token}"}
        )
        with urllib.request.urlopen(request, timeout=5) as response:
            return json.loads(response.read().decode())

    def shut_kernels_down(self) -> None:
        """End every session's kernel: the next lesson starts with the cores to itself."""
        try:
            sessions = self.api("/api/sessions")
        except (OSError, ValueError):
            return
        for session in sessions:
            request = urllib.request.Request(
                f"{self.base_url}/api/sessions/{session['id']}",
                method="DELETE",
                headers={"Authorization": f"token {self.token}"},
            )
            try:
                urllib.request.urlopen(request, timeout=30).close()
            except OSError:
                pass

    def kernel_states(self) -> list[str]:
        """Execution state of the kernel(s) of the notebook's session(s)."""
        try:
            sessions = self.api("/api/sessions")
        except (OSError, ValueError):
            return []
        return [s["kernel"]["execution_state"] for s in sessions if s.get("kernel")]


def _server_env(tmp: Path) -> dict[str, str]:
    env = dict(os.environ)
    # Test-run variables that must not leak into the kernel: conftest sets MPLBACKEND=Agg (then
    # plt.show() would draw nothing) and VOLVIS_EDU_PV_BACKEND=static.
    for name in ("MPLBACKEND", "PYTEST_CURRENT_TEST", "PYTEST_VERSION"):
        env.pop(name, None)
    wasm = tmp / "vtk-wasm"  # an existing empty folder: trame-vtklocal downloads nothing
    wasm.mkdir(exist_ok=True)
    config = tmp / "jupyter-config"
    (config / "labconfig").mkdir(parents=True, exist_ok=True)
    # No "receive Jupyter news?" toast over the notebook.
    (config / "labconfig" / "page_config.json").write_text(
        json.dumps({"disabledExtensions": {"@jupyterlab/apputils-extension:announcements": True}})
    )
    env.update(
        VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow",
        VTK_WASM_DIR_OVERRIDE=str(wasm),
        VOLVIS_EDU_PV_BACKEND="trame",  # read first by volvis_edu.viz.setup_notebook()
        VOLVIS_EDU_CHECK_STRICT="1",  # as the nbclient run of the lessons did
        JUPYTER_CONFIG_DIR=str(config),
        JUPYTER_RUNTIME_DIR=str(tmp / "jupyter-runtime"),
        JUPYTER_PLATFORM_DIRS="1",
        # The kernel runs in the tmp copy's folder: import this checkout's packages first.
        PYTHONPATH=os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p),
    )
    return env


def _start_time(pid: int) -> str | None:
    """Field 22 of /proc/PID/stat (start time): tells a process from a later one with its pid."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def _descendants(pid: int) -> dict[int, str]:
    """Processes below ``pid`` with their start times (Linux /proc; empty elsewhere)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found: dict[int, str] = {}
    todo = [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            start = _start_time(child)
            if start is not None:
                found[child] = start
                todo.append(child)
    return found


def _stop(process: subprocess.Popen) -> None:
    """Stop the server (SIGTERM: it shuts its kernels down), then kill whatever of ours is left."""
    ours = _descendants(process.pid)  # the kernel runs in a session of its own
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)
    for pid, start in ours.items():  # only the very processes seen above, never a reused pid
        if _start_time(pid) == start:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


# --------------------------------------------------------------------------------------------
# Fixtures


@pytest.fixture(scope="module")
def lab_server(tmp_path_factory) -> Iterator[Lab]:
    """One JupyterLab server for all lessons (its start and page bundles are paid once)."""
    _require_chromium()
    tmp_path = tmp_path_factory.mktemp("jupyterlab")
    root = tmp_path / "lab"
    root.mkdir()
    port, token = _free_port(), secrets.token_hex(16)
    command = [
        sys.executable, "-m", "jupyterlab",
        "--no-browser", "--ip", "127.0.0.1", "--port", str(port),
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={root}",
        "--ServerApp.port_retries=0",
        "--LabApp.news_url=",
    ]  # fmt: skip
    if os.geteuid() == 0:
        command.append("--allow-root")
    log = tmp_path / "jupyterlab.log"
    with log.open("wb") as out:
        process = subprocess.Popen(
            command, cwd=root, env=_server_env(tmp_path), stdout=out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
    server = Lab(f"http://127.0.0.1:{port}", token, root, "", log)
    try:

        def ready():
            if process.poll() is not None:
                raise AssertionError(f"jupyter lab exited with {process.returncode}:\n{_tail(log)}")
            try:
                return server.api("/api/status")
            except (OSError, ValueError):
                return None

        try:
            _wait_for(ready, SERVER_READY_S, "JupyterLab's /api/status")
        except AssertionError as exc:
            raise AssertionError(f"{exc}\n--- server log ---\n{_tail(log)}") from None
        yield server
    finally:
        _stop(process)


@pytest.fixture
def lab(lab_server: Lab, request) -> Iterator[Lab]:
    """The server with this test's lesson copied into its folder; its kernel ended afterwards."""
    notebook: Path = request.param
    shutil.copy2(notebook, lab_server.root / notebook.name)
    try:
        yield replace(lab_server, notebook=notebook.name)
    finally:
        lab_server.shut_kernels_down()


@pytest.fixture
def screenshot_dirs(tmp_path: Path) -> list[Path]:
    dirs = [tmp_path / "screenshots"]
    if os.environ.get(SCREENSHOT_ENV):
        dirs.append(Path(os.environ[SCREENSHOT_ENV]))
    for folder in dirs:
        folder.mkdir(parents=True, exist_ok=True)
    return dirs


# --------------------------------------------------------------------------------------------
# Page inspection (JavaScript run in the page)

# Per code cell: its prompt ("[3]:", "[*]:", "[ ]:") and the first line of its source.
JS_CELLS = """() => Array.from(document.querySelectorAll('.jp-Notebook .jp-CodeCell')).map(c => ({
    prompt: (c.querySelector('.jp-InputPrompt') || {}).textContent || '',
    source: ((c.querySelector('.cm-content') || {}).textContent || '').slice(0, 60),
}))"""
# textContent, not innerText: cells scrolled out of view (content-visibility) have no innerText.
JS_OUTPUT_TEXT = """() => Array.from(document.querySelectorAll('.jp-Notebook .jp-OutputArea'))
    .map(o => o.textContent).join('\\n')"""


def _cells(page) -> list[dict]:
    return page.evaluate(JS_CELLS)


def _prompts_summary(cells: list[dict]) -> str:
    return ", ".join(c["prompt"].strip() or "[?]" for c in cells)


def _all_cells_ran(lab: Lab, page) -> bool:
    cells = _cells(page)
    if not cells:
        return False
    prompts = [c["prompt"].strip() for c in cells]
    numbered = all(p.startswith("[") and p[1:2].isdigit() for p in prompts)
    return numbered and lab.kernel_states() == ["idle"]


def _idle_for(lab: Lab, seconds: float) -> bool:
    if lab.kernel_states() != ["idle"]:
        return False
    time.sleep(seconds)
    return lab.kernel_states() == ["idle"]


def _save(page_or_locator, name: str, dirs: list[Path], **kwargs) -> list[Path]:
    paths = [folder / name for folder in dirs]
    page_or_locator.screenshot(path=str(paths[0]), **kwargs)
    for path in paths[1:]:
        shutil.copyfile(paths[0], path)
    for path in paths:
        print(f"screenshot: {path}")
    return paths


def _distinct_colours(png: bytes) -> int:
    from io import BytesIO

    from PIL import Image

    image = Image.open(BytesIO(png)).convert("RGB")
    image.thumbnail((200, 200))
    return len(set(image.tobytes()[i : i + 3] for i in range(0, image.width * image.height * 3, 3)))


# --------------------------------------------------------------------------------------------
# The steps

IMAGES = ".widget-output img, .jp-OutputArea-output img"


def _run_all(page, lab: Lab) -> int:
    """Open the notebook, Run All Cells, wait for every cell to run; return the code cell count."""
    from playwright.sync_api import Error as PlaywrightError

    # reset: no tab of an earlier lesson restored from the server's saved workspace
    page.goto(f"{lab.base_url}/lab/tree/{lab.notebook}?reset&token={lab.token}")
    page.wait_for_selector(".jp-Notebook .jp-CodeCell", timeout=PAGE_READY_S * 1000)
    _wait_for(lambda: lab.kernel_states() == ["idle"], PAGE_READY_S, "an idle kernel for the notebook")
    # JupyterLab renders a long notebook's cells progressively: wait until all are in the page.
    source = json.loads((lab.root / lab.notebook).read_text())
    expected = sum(c["cell_type"] == "code" for c in source["cells"])
    _wait_for(lambda: len(_cells(page)) >= expected, PAGE_READY_S, f"all {expected} code cells in the page")
    n_code = len(_cells(page))
    # More room for the notebook: collapse the left sidebar (the file browser).
    current_tab = page.locator(".jp-SideBar.jp-mod-left .lm-TabBar-tab.lm-mod-current")
    if current_tab.count():
        current_tab.first.click()

    first_cell = page.locator(".jp-Notebook .jp-Cell").first
    for _attempt in range(3):  # if no "[*]" shows up, click again (ENVIRONMENT-NOTES)
        first_cell.click()
        page.click("li.lm-MenuBar-item:has-text('Run')")
        page.click("li[data-command='runmenu:run-all']")
        try:
            page.wait_for_function(
                """() => Array.from(document.querySelectorAll('.jp-Notebook .jp-InputPrompt'))
                      .some(p => /\\[\\*\\]|\\[\\d+\\]/.test(p.textContent))""",
                timeout=10_000,
            )
            break
        except PlaywrightError:
            page.keyboard.press("Escape")
    else:
        raise AssertionError(f"Run All did not start: prompts {_prompts_summary(_cells(page))}")

    try:
        _wait_for(lambda: _all_cells_ran(lab, page), RUN_ALL_S, "all cells to run", interval=1)
    except AssertionError as exc:
        raise AssertionError(
            f"{exc}; prompts: {_prompts_summary(_cells(page))}; kernel: {lab.kernel_states()}"
        ) from None
    text = page.evaluate(JS_OUTPUT_TEXT)
    # A lesson that draws in 3D prints its backend; a 2D-only one (03) prints none.
    assert "pyvista backend:" not in text or "pyvista backend: trame" in text, (
        "the first cell should report the trame backend; outputs start with:\n" + text[:1500]
    )
    return n_code


def _check_sliders(page, lab: Lab, dirs: list[Path]) -> tuple[str, str, str]:
    """Widgets render, and moving the first slider redraws the Explore picture.

    Returns the slider's label and its readout before and after.
    """
    from playwright.sync_api import Error as PlaywrightError

    def loading_left() -> str:
        text = page.evaluate(JS_OUTPUT_TEXT)
        where = text.find("Loading widget")
        return "" if where < 0 else text[max(0, where - 300) : where + 200]

    try:
        _wait_for(lambda: not loading_left(), WIDGET_S, 'no "Loading widget..." text in the outputs')
    except AssertionError as exc:
        raise AssertionError(f"{exc}; around it: {loading_left()!r}") from None

    explore = page.locator(".jp-CodeCell", has=page.locator(".widget-slider")).first
    try:
        explore.wait_for(state="attached", timeout=WIDGET_S * 1000)
    except PlaywrightError:
        found = page.locator(".jupyter-widgets").count()
        raise AssertionError(f"no .widget-slider in any output ({found} .jupyter-widgets elements)") from None
    explore.scroll_into_view_if_needed()
    sliders = explore.locator(".widget-slider")
    labels = [s.strip() for s in explore.locator(".widget-slider .widget-label").all_text_contents()]
    assert sliders.count() >= 2 and all(labels), (
        f"the Explore cell's sliders: {sliders.count()}, labels {labels}"
    )
    image = explore.locator(IMAGES).first
    image.wait_for(state="visible", timeout=WIDGET_S * 1000)
    before_src = image.get_attribute("src") or ""
    readout = explore.locator(".widget-slider .widget-readout").first

    def readout_text() -> str:
        return (readout.text_content() or "").strip()

    before = readout_text()
    assert before, f"the first slider ({labels[0]!r}) shows no readout"
    _save(explore, "lesson00-explore-before.png", dirs)

    # Keyboard on the first slider's noUiSlider handle (the slice index, 12 -> 15 in lesson 00:
    # still inside the blobs; End would show an empty border slice).
    handle = sliders.first.locator(".noUi-handle").first
    handle.focus()
    for _ in range(3):
        handle.press("ArrowRight")

    def redrawn() -> bool:
        images = explore.locator(IMAGES)
        return bool(images.count()) and (images.first.get_attribute("src") or "") not in ("", before_src)

    try:
        _wait_for(lambda: readout_text() != before, WIDGET_S, f"the {labels[0]!r} readout to move")
        _wait_for(redrawn, WIDGET_S, f"the Explore picture to change after moving {labels[0]!r}")
    except AssertionError as exc:
        raise AssertionError(
            f"{exc}; readout {before!r} -> {readout_text()!r}, kernel {lab.kernel_states()}"
        ) from None
    # Three key presses, three redraws: wait for the kernel to stay idle, not just be idle once.
    _wait_for(lambda: _idle_for(lab, 1.0), WIDGET_S, "the kernel to settle after the redraws")
    explore.locator(IMAGES).first.wait_for(state="visible")
    title = explore.locator(".widget-output").first.text_content() or ""
    _save(explore, "lesson00-explore-after.png", dirs)
    assert "Loading widget" not in title, f"the Explore output shows {title[:200]!r}"
    return labels[0], before, readout_text()


def _check_3d_view(page, dirs: list[Path]) -> int:
    """The isosurface cell shows a trame iframe with a drawn canvas; return the canvas count."""
    from playwright.sync_api import Error as PlaywrightError

    view_cell = page.locator(".jp-CodeCell", has=page.locator("iframe")).first
    try:
        view_cell.wait_for(state="attached", timeout=CANVAS_S * 1000)
    except PlaywrightError:
        raise AssertionError(
            "no iframe in any output: the pyvista trame view did not render; outputs end with:\n"
            + page.evaluate(JS_OUTPUT_TEXT)[-2000:]
        ) from None
    view_cell.scroll_into_view_if_needed()
    iframe = view_cell.locator("iframe").first
    canvas = iframe.content_frame.locator("canvas")
    try:
        canvas.first.wait_for(state="attached", timeout=CANVAS_S * 1000)
    except PlaywrightError:
        shown = iframe.content_frame.locator("body").text_content(timeout=5000) or ""
        raise AssertionError(f"no canvas inside the trame iframe; it shows: {shown[:500]!r}") from None

    # Drawn, not a blank rectangle: the shaded surface, the colour bar and the text give many colours.
    try:
        _wait_for(
            lambda: _distinct_colours(iframe.screenshot()) >= 50,
            CANVAS_S,
            "the trame view to draw",
            interval=1,
        )
    except AssertionError as exc:
        raise AssertionError(
            f"{exc}: {canvas.count()} canvas(es), {_distinct_colours(iframe.screenshot())} distinct colours"
        ) from None
    _save(view_cell, "lesson00-3d-view.png", dirs)
    return canvas.count()


def _full_screenshot(page, dirs: list[Path], name: str) -> list[Path]:
    """The whole notebook in one picture.

    The notebook scrolls inside a fixed-height app, so a plain full-page shot shows one screen:
    grow the viewport to the notebook's height and scroll it to the top first.
    """
    height = page.evaluate(
        """() => { const s = document.querySelector('.jp-NotebookPanel .jp-WindowedPanel-outer');
                   return s ? s.scrollHeight : document.body.scrollHeight; }"""
    )
    page.set_viewport_size({"width": VIEWPORT["width"], "height": min(int(height) + 200, 16000)})
    page.evaluate(
        """() => document.querySelectorAll('.jp-NotebookPanel .jp-WindowedPanel-outer')
                         .forEach(s => { s.scrollTop = 0; })"""
    )
    page.wait_for_timeout(2000)  # cells scrolled into view render (content-visibility)
    paths = _save(page, name, dirs, full_page=True)
    page.set_viewport_size(VIEWPORT)
    return paths


# --------------------------------------------------------------------------------------------
# Every lesson: what nbclient checked, then every widget and every 3D view, found in the page

CODE_CELLS = ".jp-Notebook .jp-CodeCell"
VIEW_COLOURS = 20  # a blank view is one or two colours; a shaded surface gives hundreds
# A cell's output without its sliders (whose readouts move by themselves): its pictures and text.
JS_CELL_OUTPUT = """c => {
    const area = c.querySelector('.jp-Cell-outputArea') || c;
    const copy = area.cloneNode(true);
    copy.querySelectorAll('.widget-slider, .widget-readout').forEach(e => e.remove());
    const pictures = Array.from(area.querySelectorAll('img')).map(i => i.src);
    return pictures.join('|') + '\\n' + copy.textContent;
}"""


def _save_and_read(page, lab: Lab):
    """Save the notebook from JupyterLab (File > Save) and read what it wrote to disk."""
    path = lab.root / lab.notebook
    before = path.stat().st_mtime_ns
    page.keyboard.press("Escape")  # leave any open menu
    page.click("li.lm-MenuBar-item:has-text('File')")
    page.click("li[data-command='docmanager:save']")

    def saved():
        if path.stat().st_mtime_ns == before:
            return None
        try:
            nb = nbformat.read(path, as_version=4)
        except (ValueError, nbformat.reader.NotJSONError):  # caught halfway through the write
            return None
        code = [c for c in nb.cells if c.cell_type == "code"]
        return nb if code and all(c.get("execution_count") for c in code) else None

    return _wait_for(saved, PAGE_READY_S, f"JupyterLab to save {lab.notebook} with every cell run")


def _check_ran_to_the_end(nb) -> None:
    """What the nbclient run of the student's lesson asserted (strict checks, no error output)."""
    from test_notebooks import outputs_text

    errors = [
        f"cell {n}: {out.get('ename')}: {out.get('evalue')}"
        for n, cell in enumerate(nb.cells)
        for out in cell.get("outputs", [])
        if out.get("output_type") == "error"
    ]
    assert not errors, "error outputs in the saved notebook:\n  " + "\n  ".join(errors)
    text = outputs_text(nb)
    assert "not implemented yet" in text, "no stub says 'not implemented yet': is this the student's version?"
    assert "all public cases pass" not in text, (
        "a check passes on the student's version: its stub is an answer"
    )


def _settle(lab: Lab) -> None:
    _wait_for(lambda: _idle_for(lab, 1.0), WIDGET_S, "the kernel to settle")


def _move_slider(cell, lab: Lab) -> tuple[str, str, str]:
    """Keyboard on the cell's first noUiSlider handle; return (label, readout before, after)."""
    slider = cell.locator(".widget-slider").first
    label = (slider.locator(".widget-label").first.text_content() or "").strip()
    readout = slider.locator(".widget-readout").first

    def readout_text() -> str:
        return (readout.text_content() or "").strip()

    before = readout_text()
    handle = slider.locator(".noUi-handle").first
    for key in ("ArrowRight", "ArrowLeft"):  # a slider at its maximum moves left only
        handle.focus()
        for _ in range(3 if key == "ArrowRight" else 6):
            handle.press(key)
        try:
            _wait_for(lambda: readout_text() != before, 5, f"the {label!r} readout to move")
            break
        except AssertionError:
            continue
    else:
        raise AssertionError(f"the slider {label!r} did not move: its readout stays {before!r}")
    return label, before, readout_text()


def _check_widgets(page, lab: Lab, dirs: list[Path], tag: str) -> list[str]:
    """Every widget cell renders; the first slider of each changes its output. One line per cell."""
    cells = page.locator(CODE_CELLS).filter(has=page.locator(".jupyter-widgets"))
    found = []
    for k in range(cells.count()):
        cell = cells.nth(k)
        cell.scroll_into_view_if_needed()
        source = (cell.locator(".cm-content").first.text_content() or "")[:50]
        where = f"widget cell {k + 1} ({source!r}...)"
        _wait_for(
            lambda cell=cell: "Loading widget" not in (cell.text_content() or ""),
            WIDGET_S,
            f'{where} to render (it still shows "Loading widget...")',
        )
        if not cell.locator(".widget-slider").count():
            kinds = "iframe" if cell.locator("iframe").count() else "widgets"
            found.append(f"{where}: renders ({kinds}, no slider)")
            continue
        _settle(lab)
        views = cell.locator("iframe")
        before = cell.evaluate(JS_CELL_OUTPUT)
        before_view = views.first.screenshot() if views.count() else b""
        if views.count():  # marked, to tell after the move whether it is still the same view
            views.first.evaluate("f => { f.dataset.volvisBefore = '1'; }")
        label, r0, r1 = _move_slider(cell, lab)

        def changed(cell=cell, views=views, before=before, before_view=before_view) -> bool:
            if cell.evaluate(JS_CELL_OUTPUT) != before:
                return True
            # a 3D view is redrawn in place (viz.lessons.LiveView): the same iframe, a new picture
            return bool(views.count()) and views.first.screenshot() != before_view

        try:
            _wait_for(changed, WIDGET_S, "its output to change", interval=1)
            outcome = "output changed"
        except AssertionError:
            if "not implemented" not in (cell.text_content() or ""):
                raise AssertionError(
                    f"{where}: moving {label!r} ({r0} -> {r1}) left its output unchanged; "
                    f"kernel {lab.kernel_states()}"
                ) from None
            outcome = "readout moved; output unchanged as it says 'not implemented' (exercise not written)"
        _settle(lab)
        assert "Loading widget" not in (cell.text_content() or ""), f"{where} shows 'Loading widget' again"
        if before_view:
            # A new plotter per move means a new trame view and websocket each time: flicker, and
            # now and then a view that loses its connection. Build the view once (LiveView).
            assert views.count() == 1 and views.first.evaluate("f => f.dataset.volvisBefore") == "1", (
                f"{where}: moving {label!r} replaced its 3D view by a new one instead of redrawing it"
            )
        _save(cell, f"{tag}-widget-{k + 1}.png", dirs)
        found.append(f"{where}: slider {label!r} {r0} -> {r1}: {outcome}")
    return found


def _check_views(page, dirs: list[Path], tag: str) -> list[str]:
    """Every trame view (an iframe in an output) holds a canvas with a drawn picture."""
    from playwright.sync_api import Error as PlaywrightError

    views = page.locator(f"{CODE_CELLS} .jp-OutputArea iframe")
    found = []
    for k in range(views.count()):
        iframe = views.nth(k)
        iframe.scroll_into_view_if_needed()
        canvas = iframe.content_frame.locator("canvas")
        try:
            canvas.first.wait_for(state="attached", timeout=CANVAS_S * 1000)
        except PlaywrightError:
            shown = iframe.content_frame.locator("body").text_content(timeout=5000) or ""
            raise AssertionError(
                f"3D view {k + 1}: no canvas in its iframe; it shows {shown[:300]!r}"
            ) from None
        try:
            _wait_for(
                lambda iframe=iframe: _distinct_colours(iframe.screenshot()) >= VIEW_COLOURS,
                CANVAS_S,
                f"3D view {k + 1} to draw",
                interval=1,
            )
        except AssertionError as exc:
            raise AssertionError(
                f"{exc}: {canvas.count()} canvas(es), {_distinct_colours(iframe.screenshot())} colours"
            ) from None
        colours = _distinct_colours(_save(iframe, f"{tag}-3d-{k + 1}.png", dirs)[0].read_bytes())
        found.append(f"3D view {k + 1}: {canvas.count()} canvas(es), {colours} colours")
    return found


# --------------------------------------------------------------------------------------------
# The test


@pytest.mark.parametrize("lab", LESSONS, ids=[p.stem for p in LESSONS], indirect=True)
def test_lesson_in_jupyterlab(lab: Lab, tmp_path: Path, screenshot_dirs: list[Path]):
    from playwright.sync_api import sync_playwright

    tag = f"lesson{lab.notebook[:2]}"
    started = time.monotonic()
    problems: list[str] = []  # browser console errors and failed requests, printed at the end
    report: list[str] = []
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(tmp_path / "chromium-profile"),  # a fresh user-data dir
            executable_path=str(CHROMIUM),
            headless=True,
            args=CHROMIUM_ARGS,
            viewport=VIEWPORT,
        )
        page = context.pages[0] if context.pages else context.new_page()
        page.set_default_timeout(30_000)
        page.on(
            "console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None
        )
        page.on(
            "response",
            lambda r: (
                problems.append(f"HTTP {r.status} {r.request.method} {r.url.split('?')[0]}")
                if r.status >= 400
                else None
            ),
        )
        try:
            n_code = _run_all(page, lab)
            t_run = time.monotonic() - started
            _check_ran_to_the_end(_save_and_read(page, lab))
            if tag == "lesson00":  # the first lesson's own, more detailed checks
                slider, before, after = _check_sliders(page, lab, screenshot_dirs)
                n_canvas = _check_3d_view(page, screenshot_dirs)
                report.append(
                    f"Explore: {slider!r} {before} -> {after} redrew the picture; "
                    f"isosurface view: {n_canvas} canvas(es)"
                )
            report += _check_widgets(page, lab, screenshot_dirs, tag)
            report += _check_views(page, screenshot_dirs, tag)
            full = _full_screenshot(page, screenshot_dirs, f"{tag}-full.png")
        except BaseException:
            try:
                _full_screenshot(page, screenshot_dirs, f"{tag}-failure.png")
            except Exception as exc:  # the original failure matters more
                print(f"(no failure screenshot: {exc})")
            print("--- browser problems ---\n" + "\n".join(problems[:20]))
            print("--- jupyter lab log (tail) ---\n" + _tail(lab.log))
            raise
        finally:
            context.close()
    print(
        f"{lab.notebook} in JupyterLab: {n_code} code cells ran in {t_run:.0f} s (page load included); "
        f"total {time.monotonic() - started:.0f} s\n  "
        + "\n  ".join(report)
        + f"\nfull screenshot: {full[0]}"
    )
    if problems:  # expected: trame's client probes POST /paraview/ (405) before its websocket
        print("browser console errors / failed requests (first 10):\n  " + "\n  ".join(problems[:10]))
