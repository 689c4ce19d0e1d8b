"""The tutorial notebooks: each executes headless, and each committed .ipynb matches its .py.

The jupytext "py:percent" files in notebooks/ are the source; the .ipynb next to them are
generated with ``jupytext --to ipynb`` and committed without outputs.
"""

from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("[0-9][0-9]_*.py"))
TIMEOUT_S = 180  # per cell


def _ids(paths):
    return [p.stem for p in paths]


def test_notebooks_exist():
    assert len(NOTEBOOKS) >= 4, f"expected the four tutorial notebooks in {NOTEBOOK_DIR}"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_executes(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # anything a notebook writes by mistake lands here
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(nb, timeout=TIMEOUT_S, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_ipynb_matches_source(path):
    ipynb = path.with_suffix(".ipynb")
    assert ipynb.is_file(), f"{ipynb.name} is missing: run jupytext --to ipynb {path.name}"
    source = jupytext.read(path)
    committed = jupytext.read(ipynb)
    got = [(c.cell_type, c.source) for c in committed.cells]
    want = [(c.cell_type, c.source) for c in source.cells]
    assert got == want, f"{ipynb.name} is out of date: run jupytext --to ipynb {path.name}"
    for cell in committed.cells:
        if cell.cell_type == "code":
            assert not cell.get("outputs"), f"{ipynb.name} was committed with outputs"
            assert cell.get("execution_count") is None
