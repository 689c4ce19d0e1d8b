"""The tutorial notebooks: each executes headless in time, shows a picture, checks its
exercises, and each committed .ipynb matches its .py and holds its outputs.

The jupytext "py:percent" files in notebooks/ are the source; the .ipynb next to them are
written and executed by ``make notebooks`` (notebooks/book.py) and committed with outputs.

Exercises: a notebook defines ``check_<name>(answer)`` functions (None = not answered yet,
a wrong answer raises AssertionError); each has a solution cell tagged ``solution`` that
runs the check, and the same code in a collapsible ``<details>`` block. The execution test
runs the solutions (they must pass) and then every check with a wrong answer from WRONG
(it must fail).
"""

import re
import time
from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")
nbformat = pytest.importorskip("nbformat")

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("[0-9][0-9]_*.py"))
CELL_TIMEOUT_S = 180
CPU_CELL = "import os as _os\nprint(f'kernel CPU {sum(_os.times()[:4]):.2f} s')"
"""Appended to each executed notebook: the CPU it used is printed (the course's budget,
60 s a notebook, is measured by benchmarks/bench_notebooks.py, not asserted here)."""

# A wrong answer for every exercise check (Python expressions, evaluated in the kernel).
WRONG = {
    "check_d_width": "1.08",
    "check_widest": "'T'",
    "check_reconfiguration_time": "2.0",
    "check_free_cells": "0",
    "check_planar_points": "10",
    "check_step_length": "1.0",
    "check_survivors": "-1",
    "check_region": "(1.0, 1.0)",
    "check_success_rate": "0.0",
    "check_shorter": "'fixed'",
    "check_planner_status": "'timeout'",
    "check_occupied_cells": "0",
    "check_straight_length": "1.0",
    "check_decision_count": "-1",
    "check_step_function": "lambda obs: 1.0",
    "check_voxel_count": "0",
    "check_scan_count": "-1",
    "check_gap_interval": "(0.32, 1.08)",
    "check_reversals": "-1",
    "check_d_block": "0.0",
    "check_returned_rows": "-1",
    "check_return_target": "(2.0, 0.0)",
}
COURSE = ("01_robot_and_configurations", "02_scene_and_scanner", "03_point_clouds",
          "04_reaching_the_goal", "05_narrow_space", "06_boundary_following",
          "07_reconfiguration_memory", "08_oracle_and_baselines", "09_reproducing_figs_9_11",
          "10_your_own_planner")
"""The course, one notebook per step, in order."""
CHECK_DEF = re.compile(r"^def (check_\w+)\(", re.M)
CHECK_CALL = re.compile(r"\b(check_\w+)\(")


def _ids(paths):
    return [p.stem for p in paths]


def _code(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def _checks(nb):
    return [name for c in _code(nb) for name in CHECK_DEF.findall(c.source)]


def test_notebooks_are_the_course_in_order():
    assert tuple(p.stem for p in NOTEBOOKS) == COURSE, (
        f"expected the course {COURSE} in {NOTEBOOK_DIR}")


def test_book_lists_every_notebook_in_order():
    config = (NOTEBOOK_DIR.parent / "mkdocs.yml").read_text()
    nav = re.findall(r"notebooks/(\d\d_\w+)\.ipynb", config)
    assert tuple(nav) == COURSE, f"mkdocs.yml's nav lists {nav}"
    readme = (NOTEBOOK_DIR / "README.md").read_text()
    missing = [name for name in COURSE if f"`{name}`" not in readme]
    assert not missing, f"notebooks/README.md does not describe {missing}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_exercises_have_checks_and_solutions(path):
    nb = jupytext.read(path)
    checks = _checks(nb)
    assert 2 <= len(checks) <= 3, f"{path.name}: {len(checks)} exercise checks, expected 2-3"
    solutions = [c for c in _code(nb) if "solution" in c.metadata.get("tags", [])]
    solved = {name for c in solutions for name in CHECK_CALL.findall(c.source)}
    assert solved == set(checks), f"{path.name}: checks {checks}, solved {sorted(solved)}"
    details = [c.source for c in nb.cells if c.cell_type == "markdown"
               and "<details>" in c.source]
    for cell in solutions:  # the collapsible text shows the code the solution cell runs
        body = "\n".join(line for line in cell.source.splitlines()
                         if not CHECK_CALL.search(line)).strip()
        assert any(body in text for text in details), (
            f"{path.name}: no <details> block shows the solution\n{body}")
    missing = [name for name in checks if name not in WRONG]
    assert not missing, f"give a wrong answer for {missing} in WRONG"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_heading_hides_in_a_code_cell(path):
    """A "# %% [markdown]" marker lost in editing turns a section's heading and text into
    comments of the cell above, out of the page's table of contents."""
    for i, cell in enumerate(_code(jupytext.read(path))):
        headings = [line for line in cell.source.splitlines() if re.match(r"# #+ ", line)]
        assert not headings, f"{path.name}: code cell {i + 1} holds the heading {headings[0]!r}"


def _wrong_answer_cell(checks):
    lines = ["_accepted = []"]
    for name in checks:
        lines += ["try:", f"    {name}({WRONG[name]})", f"    _accepted.append({name!r})",
                  "except AssertionError:", "    pass"]
    lines.append("assert not _accepted, f'wrong answers accepted by {_accepted}'")
    return nbformat.v4.new_code_cell("\n".join(lines))


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_executes(path, monkeypatch):
    monkeypatch.setenv("AMOEBA_HEADLESS", "1")  # sliders draw fixed values
    nb = jupytext.read(path)
    nb.cells.append(_wrong_answer_cell(_checks(nb)))
    nb.cells.append(nbformat.v4.new_code_cell(CPU_CELL))
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT_S, kernel_name="python3",
                                     resources={"metadata": {"path": str(NOTEBOOK_DIR)}})
    t0 = time.perf_counter()
    client.execute()  # raises CellExecutionError, naming the cell, on any error
    elapsed = time.perf_counter() - t0
    cpu = float(re.search(r"kernel CPU ([0-9.]+) s", nb.cells[-1].outputs[0]["text"]).group(1))
    print(f"{path.name}: {cpu:.1f} s kernel CPU, {elapsed:.1f} s wall")
    outputs = [o for c in _code(nb) for o in c.get("outputs", [])]
    assert any("image/png" in o.get("data", {}) or "image/gif" in o.get("data", {})
               for o in outputs), f"{path.name} shows no image"
    texts = "".join(o.get("text", "") for o in outputs)
    for name in _checks(nb):
        assert f"{name}: correct" in texts, f"the solution of {name} did not pass"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_ipynb_matches_source_and_is_executed(path):
    ipynb = path.with_suffix(".ipynb")
    assert ipynb.is_file(), f"{ipynb.name} is missing: run make notebooks"
    source = jupytext.read(path)
    committed = nbformat.read(ipynb, as_version=4)
    got = [(c.cell_type, c.source) for c in committed.cells]
    want = [(c.cell_type, c.source) for c in source.cells]
    assert got == want, f"{ipynb.name} is out of date: run make notebooks"
    code = _code(committed)
    assert all(c.get("execution_count") for c in code), (
        f"{ipynb.name} was not executed in full: run make notebooks")
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, f"{ipynb.name} was committed with an error output"
