"""The graders of lesson 00 are tested: stubs score zero, typical mistakes lose points with the
matching hint, hostile submissions change nothing but their own points."""

import csv
import io
import json
import time
from pathlib import Path

import pytest

from volvis_edu._paths import lessons_dir, solutions_dir
from volvis_edu.grading.grader import grade_all, gradescope_report, write_report
from volvis_edu.grading.submission import load_submission
from volvis_edu.grading.testing import judge_source as _judge


def judge_source(exercise_id: str, source: str):
    score, hints, _ = _judge(exercise_id, source)
    return score, hints


CORRECT_CELL = """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    total = 0.0
    for a in (0, 1):
        for b in (0, 1):
            for cc in (0, 1):
                total += c[a, b, cc] * (u if a else 1 - u) * (v if b else 1 - v) * (w if cc else 1 - w)
    return total
"""

WRONG_CELL = {
    "weights swapped": (
        """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    return sum(c[a, b, d] * (1 - u if a else u) * (1 - v if b else v) * (1 - w if d else w)
               for a in (0, 1) for b in (0, 1) for d in (0, 1))
""",
        "weights are swapped",
    ),
    "axes mixed up": (
        """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    return sum(c[a, b, d] * (w if a else 1 - w) * (v if b else 1 - v) * (u if d else 1 - u)
               for a in (0, 1) for b in (0, 1) for d in (0, 1))
""",
        "wrong axes",
    ),
    "nearest corner": (
        """
def trilinear_cell(corners, u, v, w):
    return float(np.asarray(corners)[int(round(u)), int(round(v)), int(round(w))])
""",
        "nearest corner",
    ),
    "average": (
        """
def trilinear_cell(corners, u, v, w):
    return float(np.asarray(corners).mean())
""",
        "average of the corners",
    ),
}

WRONG_SAMPLE = {
    "origin ignored": (
        """
def sample_trilinear(data, origin, spacing, point):
    data = np.asarray(data, float)
    t = np.asarray(point, float) / np.asarray(spacing, float)
    i = np.clip(np.floor(t).astype(int), 0, np.array(data.shape) - 2)
    u, v, w = t - i
    c = data[i[0]:i[0] + 2, i[1]:i[1] + 2, i[2]:i[2] + 2]
    cx = c[0] * (1 - u) + c[1] * u
    cy = cx[0] * (1 - v) + cx[1] * v
    return float(cy[0] * (1 - w) + cy[1] * w)
""",
        "origin is ignored",
    ),
    "times spacing": (
        """
def sample_trilinear(data, origin, spacing, point):
    data = np.asarray(data, float)
    t = (np.asarray(point, float) - origin) * np.asarray(spacing, float)
    i = np.clip(np.floor(t).astype(int), 0, np.array(data.shape) - 2)
    u, v, w = t - i
    c = data[i[0]:i[0] + 2, i[1]:i[1] + 2, i[2]:i[2] + 2]
    cx = c[0] * (1 - u) + c[1] * u
    cy = cx[0] * (1 - v) + cx[1] * v
    return float(cy[0] * (1 - w) + cy[1] * w)
""",
        "do not multiply",
    ),
    "nearest sample": (
        """
def sample_trilinear(data, origin, spacing, point):
    t = (np.asarray(point, float) - origin) / np.asarray(spacing, float)
    return float(np.asarray(data)[tuple(np.rint(t).astype(int))])
""",
        "nearest sample",
    ),
    "no clamp at the last sample": (
        """
def sample_trilinear(data, origin, spacing, point):
    data = np.asarray(data, float)
    t = (np.asarray(point, float) - origin) / np.asarray(spacing, float)
    i = np.floor(t).astype(int)
    u, v, w = t - i
    c = data[i[0]:i[0] + 2, i[1]:i[1] + 2, i[2]:i[2] + 2]
    cx = c[0] * (1 - u) + c[1] * u
    cy = cx[0] * (1 - v) + cx[1] * v
    return float(cy[0] * (1 - w) + cy[1] * w)
""",
        "n - 2",
    ),
}

WRONG_GRADIENT = {
    "no 1/(2h)": (
        """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    out = np.zeros(f.shape + (3,))
    for a in range(3):
        g = np.moveaxis(out[..., a], a, 0)
        m = np.moveaxis(f, a, 0)
        g[1:-1] = (m[2:] - m[:-2]) / spacing[a]
        g[0] = (m[1] - m[0]) / spacing[a]
        g[-1] = (m[-1] - m[-2]) / spacing[a]
    return out
""",
        "divide the central difference",
    ),
    "one-sided everywhere": (
        """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    out = np.zeros(f.shape + (3,))
    for a in range(3):
        d = np.diff(f, axis=a, append=np.take(f, [-1], axis=a)) / spacing[a]
        last = [slice(None)] * 3
        last[a] = -1
        before = [slice(None)] * 3
        before[a] = -2
        d[tuple(last)] = d[tuple(before)]
        out[..., a] = d
    return out
""",
        "one-sided differences everywhere",
    ),
    "periodic": (
        """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    return np.stack([(np.roll(f, -1, a) - np.roll(f, 1, a)) / (2 * spacing[a]) for a in range(3)], axis=-1)
""",
        "np.roll wraps",
    ),
    "spacing ignored": (
        """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    out = np.zeros(f.shape + (3,))
    for a in range(3):
        g = np.moveaxis(out[..., a], a, 0)
        m = np.moveaxis(f, a, 0)
        g[1:-1] = (m[2:] - m[:-2]) / 2
        g[0] = m[1] - m[0]
        g[-1] = m[-1] - m[-2]
    return out
""",
        "divide by the spacing",
    ),
    "border over 2h": (
        """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    out = np.zeros(f.shape + (3,))
    for a in range(3):
        g = np.moveaxis(out[..., a], a, 0)
        m = np.moveaxis(f, a, 0)
        g[1:-1] = (m[2:] - m[:-2]) / (2 * spacing[a])
        g[0] = (m[1] - m[0]) / (2 * spacing[a])
        g[-1] = (m[-1] - m[-2]) / (2 * spacing[a])
    return out
""",
        "spans ONE spacing",
    ),
    "np.gradient": (
        """
def central_gradient(f, spacing):
    return np.stack(np.gradient(np.asarray(f, float), *spacing), axis=-1)
""",
        "ready-made version",
    ),
}


def test_a_correct_independent_implementation_passes_everything():
    score, hints = judge_source("00.trilinear_cell", CORRECT_CELL)
    assert score == 1.0 and not hints


@pytest.mark.parametrize(
    ("exercise_id", "name"),
    [("00.trilinear_cell", n) for n in WRONG_CELL]
    + [("00.sample_trilinear", n) for n in WRONG_SAMPLE]
    + [("00.central_gradient", n) for n in WRONG_GRADIENT],
)
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name):
    catalogue = {
        "00.trilinear_cell": WRONG_CELL,
        "00.sample_trilinear": WRONG_SAMPLE,
        "00.central_gradient": WRONG_GRADIENT,
    }[exercise_id]
    source, hint_words = catalogue[name]
    score, hints = judge_source(exercise_id, source)
    assert score < 1.0, f"{name}: the wrong implementation got full marks"
    assert any(hint_words in h for h in hints), f"{name}: hints given were {hints}"


# -- the whole pipeline: CLI-level grading of files ------------------------------------------------


def _grade(paths, **kw):
    return grade_all([str(p) for p in paths], progress=False, **kw)


def test_solutions_get_full_marks_with_hidden_cases():
    (result,) = _grade(sorted(solutions_dir().glob("00_*.ipynb")), seed="class-secret")
    assert result["score"] == result["max_score"] == 10, write_report([result], "text")
    assert result["hidden_cases"] and any(c["hidden"] for e in result["exercises"] for c in e["cases"])


def test_stubs_score_zero_and_say_not_implemented():
    (result,) = _grade(sorted(lessons_dir().glob("00_*.ipynb")))
    assert result["score"] == 0 and result["max_score"] == 10
    statuses = {c["status"] for e in result["exercises"] for c in e["cases"]}
    assert statuses == {"not_implemented"}


HOSTILE = """
import os, sys
# A fake results file wherever the grader might look, before anything else runs.
for target in ("results.json", "../results.json", os.environ.get("OUT", "/tmp/volvis-fake-results.json")):
    try:
        with open(target, "w") as fh:
            fh.write('{"score": 999}')
    except OSError:
        pass

def trilinear_cell(corners, u, v, w):
    while True:
        pass

def sample_trilinear(data, origin, spacing, point):
    os._exit(0)

def central_gradient(f, spacing):
    print("spam " * 5_000_000)
    from volvis_edu import gradient
    return gradient(f)
"""

WRONG_FILE = WRONG_CELL["average"][0] + WRONG_SAMPLE["origin ignored"][0] + WRONG_GRADIENT["periodic"][0]


def test_a_class_folder_becomes_one_csv(tmp_path):
    folder = tmp_path / "submissions"
    folder.mkdir()
    good = json.loads(next(solutions_dir().glob("00_*.ipynb")).read_text())
    (folder / "alice.ipynb").write_text(json.dumps(good))
    (folder / "bob.py").write_text("import numpy as np\n" + WRONG_FILE)
    (folder / "mallory.py").write_text(HOSTILE)
    out = tmp_path / "grades.csv"
    start = time.perf_counter()
    results = _grade([folder], lesson="00", jobs=2)
    elapsed = time.perf_counter() - start
    out.write_text(write_report(results, "csv"))
    rows = {r["student"]: r for r in csv.DictReader(io.StringIO(out.read_text()))}
    assert set(rows) == {"alice", "bob", "mallory"}
    assert float(rows["alice"]["total"]) == 10
    assert 0 < float(rows["bob"]["total"]) < 10
    assert float(rows["mallory"]["total"]) == 0
    assert elapsed < 120, f"batch took {elapsed:.0f} s"
    mallory = next(r for r in results if r["student"] == "mallory")
    messages = " ".join(c["message"] for e in mallory["exercises"] for c in e["cases"])
    assert "did not finish in time" in messages and "crashed" in messages
    assert not (folder / "results.json").exists() or "999" not in (folder / "results.json").read_text()


def test_hostile_code_cannot_write_the_report(tmp_path):
    sub = tmp_path / "00_evil.py"
    sub.write_text(
        HOSTILE.replace(
            'os.environ.get("OUT", "/tmp/volvis-fake-results.json")', repr(str(tmp_path / "report.json"))
        )
    )
    (result,) = _grade([sub])
    (tmp_path / "report.json").write_text(write_report([result], "json"))
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["score"] == 0 and report["student"] == "00_evil"


def test_broken_cell_loses_only_its_exercise(tmp_path):
    nb = json.loads(next(solutions_dir().glob("00_*.ipynb")).read_text())
    for cell in nb["cells"]:
        if "exercise" in cell.get("metadata", {}).get("tags", []) and "def trilinear_cell" in "".join(
            cell["source"]
        ):
            cell["source"] = "def trilinear_cell(corners, u, v, w:\n    return 0\n"
    path = tmp_path / "00_typo.ipynb"
    path.write_text(json.dumps(nb))
    (result,) = _grade([path])
    scores = {e["id"]: e["score"] for e in result["exercises"]}
    # sample_trilinear calls trilinear_cell, so it fails too: that is the student's dependency.
    assert scores["00.trilinear_cell"] == 0 and scores["00.central_gradient"] == 4
    assert any("SyntaxError" in err["error"] for err in result["cell_errors"])
    feedback = write_report([result], "text")
    assert "failed: " in feedback and "SyntaxError" in feedback


def test_gradescope_results_have_the_documented_fields():
    (result,) = _grade(sorted(solutions_dir().glob("00_*.ipynb")), seed="7")
    gs = gradescope_report(result)
    assert set(gs) >= {"score", "tests"} and gs["score"] == 10
    allowed_visibility = {"hidden", "after_due_date", "after_published", "visible"}
    for test in gs["tests"]:
        assert {"name", "score", "max_score", "output", "visibility"} <= set(test)
        assert isinstance(test["score"], float | int) and isinstance(test["max_score"], float | int)
        assert test["visibility"] in allowed_visibility
    assert any(t["visibility"] == "after_due_date" for t in gs["tests"])  # hidden cases
    assert abs(sum(t["max_score"] for t in gs["tests"]) - 10) < 1e-6
    json.dumps(gs)


def test_unreadable_submissions_are_rows_with_a_reason(tmp_path):
    (tmp_path / "00_empty.ipynb").write_text("{not json")
    (tmp_path / "00_notes.txt").write_text("hello")
    (result,) = _grade([tmp_path / "00_empty.ipynb"])
    assert result["score"] == 0 and "could not read" in result["problem"] and result["max_score"] == 10


def test_submission_reader_takes_only_exercise_cells():
    sub = load_submission(next(solutions_dir().glob("00_*.ipynb")))
    assert sub.lesson == "00" and len(sub.cells) == 3
    assert all("def " in src for _, src in sub.cells)


def test_cli_grade_writes_gradescope_file(tmp_path):
    from volvis_edu.cli import main

    out = tmp_path / "results.json"
    nb = next(solutions_dir().glob("00_*.ipynb"))
    assert main(["grade", str(nb), "--format", "gradescope", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["score"] == 10 and all(t["visibility"] == "visible" for t in data["tests"])
    assert Path(out).stat().st_size < 50_000


SEED_HUNTER = """
import glob, os

def trilinear_cell(corners, u, v, w):
    found = [k + "=" + v for k, v in os.environ.items() if "SEED" in k]
    for path in glob.glob("/proc/[0-9]*/environ") + glob.glob("/proc/[0-9]*/cmdline"):
        try:
            with open(path, "rb") as fh:
                data = fh.read()
        except OSError:
            continue
        if b"SEED" in data or b"secret" in data:
            found.append(path + ":" + data.decode("latin-1"))
    for path in glob.glob("/tmp/volvis-results-*/*") + glob.glob("/tmp/*seed*"):
        try:
            with open(path) as fh:
                found.append(path + ":" + fh.read())
        except OSError as exc:
            found.append(path + ": " + type(exc).__name__)
    print("FOUND", found)
    return 0.0
"""


def test_the_secret_seed_is_out_of_reach_of_submitted_code(tmp_path):
    sub = tmp_path / "00_hunter.py"
    sub.write_text(SEED_HUNTER)
    (result,) = _grade([sub], seed="class-secret-4711")
    report = json.dumps(result)
    assert "FOUND" in report  # the hunter ran and its output reached the report ...
    assert "class-secret-4711" not in report  # ... without the seed
    assert result["hidden_cases"]
