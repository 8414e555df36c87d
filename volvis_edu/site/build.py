"""``volvis-edu site``: the course as a static website, built from ``solutions/`` executed.

Each lesson is executed as the SOLVED notebook (every figure, 3D view and self-check as it
draws when the exercises are done), then turned into what a student receives with the release
machinery (``volvis_edu.grading.release``): exercise cells show the stub, ``instructor`` cells
are dropped, and the cells whose source the release changed lose their outputs (they could
print the answer). Sphinx with myst-nb renders the pages; search and navigation are Sphinx's.

- 3D views (``plotter.show()``) become standalone vtk.js scenes (``volvis_edu.site.scene``).
- Widgets need a kernel: each widget output is replaced by what its ``Output`` widgets drew for
  the default values, with a line naming the controls and their values.
- MathJax is served from the site itself (``sphinx-mathjax-offline``): the site works offline.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..grading.release import release_notebook, render
from . import scene

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
SETUP_TAG = "volvis-site-setup"
CELL_TIMEOUT_S = 600
DOWNLOADS = "_lesson_files"  # the clean student notebooks, offered for download

RUN_IT_YOURSELF = """\
```{{admonition}} Run it yourself
:class: tip

This page shows the lesson as a student receives it, with the results of the solved notebook.
To run it, change it and do the exercises (graded by the self-check cells), in a clone of the
repository:

    python3 -m venv .venv && .venv/bin/pip install -e ".[dev]" && .venv/bin/volvis-edu lab

then open `lessons/{notebook}` in JupyterLab (or download it: {{download}}`{notebook} <_lesson_files/{notebook}>`).
The first start compiles the library's kernels in the background, a few minutes
(`volvis-edu warmup` does it in the foreground). On Binder or a JupyterHub, the files in
`binder/` describe the environment (repo2docker reads them; the image is built warmed up).
```
"""


@dataclass(frozen=True)
class Lesson:
    number: str  # "00"
    path: Path  # the solution notebook
    title: str
    topic: str


def _source(cell: dict) -> str:
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def find_lessons(
    solutions: Path, wanted: list[str] | None = None, readme: Path | None = None
) -> list[Lesson]:
    """The solution notebooks to build, in course order; ``wanted`` holds lesson numbers.

    Raises
    ------
    ValueError
        When ``wanted`` names a lesson that has no notebook in ``solutions``.
    """
    topics = _readme_topics(readme) if readme else {}
    found = {}
    for path in sorted(solutions.glob("*.ipynb")):
        number = path.name.split("_", 1)[0]
        meta = json.loads(path.read_text(encoding="utf-8")).get("metadata", {}).get("volvis_edu", {})
        title = meta.get("title") or path.stem
        found[number] = Lesson(number, path, title, topics.get(number, title))
    if wanted is None:
        return list(found.values())
    missing = [w for w in wanted if w not in found]
    if missing:
        raise ValueError(f"lessons: no solution notebook for {missing} (have {sorted(found)})")
    return [found[w] for w in sorted(set(wanted))]


def _readme_topics(readme: Path) -> dict[str, str]:
    """Lesson number -> topic from the README's course table (``| 00 | ... |``)."""
    try:
        text = readme.read_text(encoding="utf-8")
    except OSError:
        return {}
    return dict(re.findall(r"^\|\s*(\d\d)\s*\|\s*(.+?)\s*\|\s*$", text, flags=re.M))


# --------------------------------------------------------------------------------------------
# Executing a lesson


def execute_lesson(lesson: Lesson, scenes: Path, workdir: Path) -> dict:
    """Run the solution notebook (all checks must pass) and return it with its outputs."""
    import nbformat

    from .._notebook_client import sliced_polling_client

    nb = nbformat.read(lesson.path, as_version=4)
    setup = nbformat.v4.new_code_cell(
        "from volvis_edu.site.scene import register as _register_site_backend\n_register_site_backend()",
        metadata={"tags": [SETUP_TAG]},
    )
    nb.cells.insert(0, setup)
    overrides = {
        "VOLVIS_EDU_PV_BACKEND": scene.BACKEND,
        scene.SCENES_ENV: str(scenes),
        scene.PREFIX_ENV: lesson.number,
        "VOLVIS_EDU_CHECK_STRICT": "1",  # the site shows solved lessons: a failing check is a bug
        "VTK_DEFAULT_OPENGL_WINDOW": os.environ.get("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow"),
    }
    saved = dict(os.environ)
    os.environ.update(overrides)
    os.environ.pop("MPLBACKEND", None)  # the kernel's inline backend must draw the figures
    try:
        client = sliced_polling_client()(
            nb,
            timeout=CELL_TIMEOUT_S,
            kernel_name="python3",
            store_widget_state=True,
            resources={"metadata": {"path": str(workdir)}},
        )
        client.execute()
    finally:
        os.environ.clear()
        os.environ.update(saved)
    nb.cells = [c for c in nb.cells if SETUP_TAG not in c.get("metadata", {}).get("tags", [])]
    return json.loads(nbformat.writes(nb))


# --------------------------------------------------------------------------------------------
# From the solved, executed notebook to the page a student may see


def student_page(executed: dict, *, where: str = "") -> dict:
    """``executed`` as released to students, keeping the outputs of the cells release leaves alone.

    A cell whose source the release changes (an exercise: its solution became a stub) keeps
    no output; ``instructor`` cells are gone; widget outputs become their static form.
    """
    released = release_notebook(executed, where=where)
    by_id = {c.get("id"): c for c in executed.get("cells", []) if c.get("id")}
    if len(by_id) != len(executed.get("cells", [])):
        raise ValueError(f"{where}: every cell needs a distinct id (nbformat 4.5) to keep its outputs")
    widgets = executed.get("metadata", {}).get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    for cell in released["cells"]:
        if cell.get("cell_type") != "code":
            continue
        original = by_id[cell["id"]]
        if _source(original) != _source(cell):
            continue  # the stub: no output of the answer
        cell["execution_count"] = original.get("execution_count")
        cell["outputs"] = [out for o in original.get("outputs", []) for out in _static_outputs(o, widgets)]
    released.setdefault("metadata", {}).pop("widgets", None)
    return released


def _static_outputs(output: dict, widgets: dict) -> list[dict]:
    data = output.get("data", {})
    if WIDGET_VIEW not in data:
        return [output]
    root = data[WIDGET_VIEW].get("model_id")
    drawn: list = []
    controls: list = []
    _walk_widget(root, widgets, drawn, controls, seen=set())
    note = "Interactive in JupyterLab"
    if controls:
        note += " (" + ", ".join(controls) + ")"
    note += ": here, what it draws for these values."
    html = f'<p class="volvis-widget-note">{_escape(note)}</p>'
    return [{"output_type": "display_data", "data": {"text/html": html}, "metadata": {}}, *drawn]


def _walk_widget(model_id, widgets, drawn, controls, seen) -> None:
    if not isinstance(model_id, str):
        return
    model_id = model_id.removeprefix("IPY_MODEL_")
    if model_id in seen or model_id not in widgets:
        return
    seen.add(model_id)
    model = widgets[model_id]
    state = model.get("state", {})
    name = model.get("model_name", "")
    if name == "OutputModel":
        drawn.extend(o for o in state.get("outputs", []) if WIDGET_VIEW not in o.get("data", {}))
    elif "description" in state and "value" in state and state.get("description"):
        value = state["value"]
        if "_options_labels" in state and isinstance(value, int) and name.endswith("DropdownModel"):
            labels = state["_options_labels"]
            value = labels[value] if 0 <= state.get("index", value) < len(labels) else value
        controls.append(f"{state['description']} = {value}")
    for child in state.get("children", []):
        _walk_widget(child, widgets, drawn, controls, seen)


def _escape(text: str) -> str:
    import html

    return html.escape(text, quote=False)


def add_run_box(nb: dict, notebook_name: str) -> dict:
    """Put the "run it yourself" box after the title cell."""
    box = {
        "cell_type": "markdown",
        "id": "volvis-run-it-yourself",
        "metadata": {},
        "source": RUN_IT_YOURSELF.format(notebook=notebook_name),
    }
    cells = nb["cells"]
    first_md = next((i for i, c in enumerate(cells) if c.get("cell_type") == "markdown"), -1)
    cells.insert(first_md + 1, box)
    return nb


# --------------------------------------------------------------------------------------------
# The Sphinx project

CONF = """\
# Generated by volvis-edu site: do not edit (rebuild instead).
project = "volvis-edu"
copyright = "the volvis-edu authors (BSD-3-Clause)"
html_title = "volvis-edu: a course on volume visualization"
version = release = {version!r}
extensions = ["myst_nb", "sphinx-mathjax-offline"]
myst_enable_extensions = ["dollarmath", "amsmath"]
nb_execution_mode = "off"  # executed by volvis-edu site, with the solved exercises
nb_merge_streams = True
exclude_patterns = ["_build", "_lesson_files"]
html_static_path = ["_static"]
html_css_files = ["volvis.css"]
html_favicon = "_static/favicon.svg"  # else browsers ask for /favicon.ico and log a 404
html_theme = {theme!r}
html_copy_source = False
html_show_sourcelink = False
suppress_warnings = ["mystnb.unknown_mime_type"]
"""

FAVICON = (  # a shaded ball: an isosurface
    '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 16 16"><defs><radialGradient id="g" cx="35%" '
    'cy="35%"><stop offset="0" stop-color="#fde725"/><stop offset="1" stop-color="#21918c"/>'
    '</radialGradient></defs><circle cx="8" cy="8" r="7" fill="url(#g)"/></svg>\n'
)

CSS = """\
.volvis-widget-note { font-style: italic; color: #555; margin: 0.2em 0; }
.volvis-scene-note { font-size: 0.85em; color: #555; margin: 0.2em 0 1em 0; }
iframe.volvis-scene { display: block; background: #fff; }
"""


def _theme() -> str:
    try:
        import furo  # noqa: F401
    except ImportError:
        return "alabaster"
    return "furo"


def write_index(src: Path, lessons: list[Lesson], pages: list[str]) -> None:
    rows = "\n".join(
        f"| [{lesson.number}]({page}.ipynb) | {lesson.title} | {lesson.topic} |"
        for lesson, page in zip(lessons, pages, strict=True)
    )
    toctree = "\n".join(f"{page}" for page in pages)
    (src / "index.md").write_text(
        f"""# volvis-edu: a course on volume visualization

An open, autograded course on volume visualization in Python: scalar fields, colour mapping,
contours, marching squares and cubes, the asymptotic decider, marching tetrahedra, fast
marching, direct volume rendering. Each page is a lesson as a student receives it (the
exercises are left to do), with the figures, 3D views and results of the solved notebook.
Every data set is computed; nothing is downloaded.

## Course map

| lesson | title | topics |
|---|---|---|
{rows}

Read the lessons in order: each one uses the ideas of the ones before it. To run them and do
the exercises, see the "Run it yourself" box at the top of every lesson.

```{{toctree}}
:maxdepth: 1
:caption: Lessons
:hidden:

{toctree}
```
""",
        encoding="utf-8",
    )


def build_site(
    out: Path,
    *,
    lessons: list[str] | None = None,
    root: Path | None = None,
    keep_source: Path | None = None,
    progress=None,
) -> Path:
    """Execute the lessons, write a Sphinx project and build it to HTML in ``out``.

    Parameters
    ----------
    out : Path
        Folder for the site (``index.html`` at its top); replaced if it exists.
    lessons : list of str, optional
        Lesson numbers (``["00", "03"]``); default all.
    root : Path, optional
        The checkout (``solutions/``, ``README.md``); default ``volvis_edu._paths.repo_root()``.
    keep_source : Path, optional
        Where to leave the generated Sphinx project (default: a temporary folder, removed).
    progress : callable, optional
        Receives one line per step (default: print it).

    Returns
    -------
    Path
        ``out / "index.html"``.
    """
    from .._paths import repo_root

    if progress is None:

        def progress(line: str) -> None:
            print(line, flush=True)

    root = Path(root) if root else repo_root()
    chosen = find_lessons(root / "solutions", lessons, root / "README.md")
    if not chosen:
        raise ValueError(f"lessons: no solution notebooks under {root / 'solutions'}")
    out = Path(out).resolve()
    with tempfile.TemporaryDirectory(prefix="volvis-site-") as tmp:
        src = Path(keep_source).resolve() if keep_source else Path(tmp) / "src"
        if src.exists():
            shutil.rmtree(src)
        static = src / "_static"
        scenes = static / "scenes"
        scenes.mkdir(parents=True)
        (static / "volvis.css").write_text(CSS, encoding="utf-8")
        (static / "favicon.svg").write_text(FAVICON, encoding="utf-8")
        (src / "conf.py").write_text(CONF.format(version=__version__, theme=_theme()), encoding="utf-8")
        pages = []
        for lesson in chosen:
            started = time.monotonic()
            progress(f"volvis-edu site: executing lesson {lesson.number} ({lesson.path.name}) ...")
            workdir = Path(tmp) / f"run-{lesson.number}"
            workdir.mkdir()
            executed = execute_lesson(lesson, scenes, workdir)
            page = student_page(executed, where=lesson.path.name)
            (src / lesson.path.name).write_text(
                json.dumps(add_run_box(page, lesson.path.name), indent=1, ensure_ascii=False) + "\n",
                encoding="utf-8",
            )
            pages.append(lesson.path.stem)
            # The page's download link: the notebook exactly as `volvis-edu release` writes it.
            downloads = src / DOWNLOADS
            downloads.mkdir(exist_ok=True)
            (downloads / lesson.path.name).write_text(
                render(release_notebook(json.loads(lesson.path.read_text(encoding="utf-8")))),
                encoding="utf-8",
            )
            progress(f"volvis-edu site: lesson {lesson.number} done in {time.monotonic() - started:.0f} s")
        write_index(src, chosen, pages)
        progress("volvis-edu site: rendering with Sphinx ...")
        if out.exists():
            shutil.rmtree(out)
        command = [sys.executable, "-m", "sphinx", "-b", "html", "-q", "-j", "1", str(src), str(out)]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"sphinx-build failed ({result.returncode}):\n{result.stderr[-4000:]}")
        if result.stderr.strip():
            progress(result.stderr.strip())
    index = out / "index.html"
    progress(f"volvis-edu site: {len(chosen)} lesson(s) in {out} (open {index})")
    return index
