"""Execute the tutorial notebooks and build the book (a static site) from them.

Two commands, each one Makefile target:

- ``python notebooks/book.py execute [NAME ...]`` (``make notebooks``): writes every
  ``notebooks/NN_*.ipynb`` from its jupytext ``.py`` source, executes it headless in a fresh
  kernel and stores it *with* its outputs, so a reader browsing the repository sees the
  pictures. Fails (exit 1, naming the notebook and the cell) on the first cell error or
  error output (a figure that fails to draw stores one without failing its cell).
- ``python notebooks/book.py build [--out DIR]`` (``make book``): stages the READMEs, the
  pictures of ``docs/`` and the executed notebooks into ``DIR/src`` and runs ``mkdocs
  build`` with ``mkdocs.yml`` into ``DIR/site`` (default ``out/book``). It does not
  execute anything: it renders the stored outputs, and refuses (exit 1) a notebook that
  holds an error output or no output at all.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"
CONFIG = ROOT / "mkdocs.yml"
DEFAULT_OUT = ROOT / "out" / "book"
CELL_TIMEOUT_S = 180
"""Per-cell execution limit, s (a notebook's whole budget, 60 s of CPU, is measured by
benchmarks/bench_notebooks.py)."""

FIGURE_DPI = 72
"""Resolution of the inline figures stored in the committed notebooks (small files)."""

MATHJAX_CONFIG = """window.MathJax = {
  config: ["TeX-AMS-MML_HTMLorMML-full.js"],
  tex2jax: {inlineMath: [["$", "$"], ["\\\\(", "\\\\)"]],
            displayMath: [["$$", "$$"], ["\\\\[", "\\\\]"]], processEscapes: true},
  "HTML-CSS": {availableFonts: [], webFont: "STIX-Web", imageFont: null},
  messageStyle: "none",
};
"""
"""MathJax's configuration: $...$ inline and $$...$$ display maths, as the notebooks write it
(MathJax skips <pre> and <code>, so code cells are left alone); the STIX-Web fonts, the ones
the local copy carries."""

MATHJAX_DIR = "javascripts/mathjax"
"""Where the book's pages find MathJax (``mkdocs.yml``'s ``extra_javascript``): a local copy,
so the equations typeset offline."""


def mathjax_files() -> Path:
    """The MathJax 2 files of the ``jupyter-server-mathjax`` package (the ``notebooks`` extra)."""
    try:
        import jupyter_server_mathjax
    except ImportError as exc:
        raise BookError("the book typesets its equations with a local MathJax: "
                        "pip install jupyter-server-mathjax (or .[notebooks])") from exc
    static = Path(jupyter_server_mathjax.__file__).parent / "static"
    if not (static / "MathJax.js").is_file():
        raise BookError(f"{static} holds no MathJax.js: reinstall jupyter-server-mathjax")
    return static


# the README pages of the book: (source in the repository, page in the book)
PAGES = (("README.md", "index.md"),
         ("notebooks/README.md", "notebooks/index.md"),
         ("planner/README.md", "planner.md"))


class BookError(RuntimeError):
    """A notebook that cannot go into the book (an error output, no output, a failed cell)."""


def sources(names: list[str] | None = None) -> list[Path]:
    """The notebooks' jupytext sources, all or those whose stem starts with one of ``names``."""
    paths = sorted(NOTEBOOK_DIR.glob("[0-9][0-9]_*.py"))
    if names:
        paths = [p for p in paths if any(p.stem.startswith(n) for n in names)]
        if not paths:
            raise BookError(f"no notebook matches {names}; expected a prefix such as '01'")
    return paths


HEADLESS_ENV = "AMOEBA_HEADLESS"
"""Set to "1" in the kernel's environment: interactive cells (sliders) draw fixed values."""


def execute_notebook(source: Path, timeout_s: float = CELL_TIMEOUT_S, extra_cells=()):
    """Read ``source`` (py:percent), execute it in a fresh kernel, with the code cells
    ``extra_cells`` (sources) appended; return the notebook."""
    import jupytext
    import nbclient
    import nbformat
    from nbclient.exceptions import CellExecutionError

    nb = jupytext.read(source)
    nb.cells.extend(nbformat.v4.new_code_cell(code) for code in extra_cells)
    nb.metadata.setdefault("kernelspec", {"name": "python3", "display_name": "Python 3",
                                          "language": "python"})
    client = nbclient.NotebookClient(
        nb, timeout=timeout_s, kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOK_DIR)}},
        # small stored figures: the inline backend's resolution, set before the first cell
        extra_arguments=[f"--InlineBackend.rc={{'figure.dpi': {FIGURE_DPI}}}"])
    os.environ[HEADLESS_ENV] = "1"  # the kernel inherits it
    try:
        client.execute()
    except CellExecutionError as exc:
        raise BookError(f"{source.name}: a cell failed:\n{exc}") from exc
    # an error while showing a cell's output (a figure that does not draw) is stored as an
    # error output without failing the cell
    errors = error_outputs(nb)
    if errors:
        raise BookError(f"{source.name}: {errors[0]}")
    return nb


def error_outputs(nb) -> list[str]:
    """One line per error output of the notebook's code cells (numbered from 1)."""
    code = [c for c in nb.cells if c.cell_type == "code"]
    return [f"code cell {i + 1} holds an error output ({out.get('ename')}: "
            f"{out.get('evalue')})"
            for i, cell in enumerate(code) for out in cell.get("outputs", [])
            if out.get("output_type") == "error"]


def write_executed(source: Path) -> Path:
    """Execute ``source`` and write its ``.ipynb`` with outputs (keeping committed cell ids)."""
    import jupytext

    target = source.with_suffix(".ipynb")
    nb = execute_notebook(source)
    if target.is_file():  # keep the cell ids of the committed notebook (small diffs)
        old = jupytext.read(target)
        if len(old.cells) == len(nb.cells):
            for new_cell, old_cell in zip(nb.cells, old.cells, strict=True):
                if "id" in old_cell:
                    new_cell["id"] = old_cell["id"]
    jupytext.write(nb, target)
    return target


def check_outputs(ipynb: Path) -> None:
    """Raise BookError if the stored notebook holds an error output or no output at all."""
    import nbformat

    nb = nbformat.read(ipynb, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = error_outputs(nb)
    if errors:
        raise BookError(f"{ipynb.name}: {errors[0]}; fix it and run `make notebooks`")
    if code and not any(c.get("outputs") for c in code):
        raise BookError(f"{ipynb.name} holds no outputs: run `make notebooks` first")


def stage(src: Path, notebooks: list[Path] | None = None) -> Path:
    """Copy the READMEs, ``docs/`` pictures and executed notebooks into ``src``."""
    if src.exists():
        shutil.rmtree(src)
    (src / "notebooks").mkdir(parents=True)
    for origin, page in PAGES:
        text = (ROOT / origin).read_text()
        if page == "index.md":  # the top README's links to the other pages
            text = text.replace("](notebooks/README.md)", "](notebooks/index.md)")
            text = text.replace("](planner/README.md)", "](planner.md)")
        (src / page).write_text(text)
    shutil.copytree(ROOT / "docs", src / "docs", ignore=shutil.ignore_patterns("_build"))
    (src / "javascripts").mkdir()
    (src / "javascripts" / "mathjax-config.js").write_text(MATHJAX_CONFIG)
    shutil.copytree(mathjax_files(), src / MATHJAX_DIR)
    if notebooks is None:
        notebooks = [p.with_suffix(".ipynb") for p in sources()]
    for ipynb in notebooks:
        check_outputs(ipynb)
        shutil.copy2(ipynb, src / "notebooks" / ipynb.name)
    return src


def build(out: Path = DEFAULT_OUT, notebooks: list[Path] | None = None) -> Path:
    """Stage and build the site into ``out / "site"``; return the site directory."""
    out = Path(out).resolve()
    src = stage(out / "src", notebooks)
    site = out / "site"
    cmd = [sys.executable, "-m", "mkdocs", "build", "--quiet", "--config-file", str(CONFIG),
           "--site-dir", str(site)]
    # run in ``out``: mkdocs-jupyter keeps its conversion cache in ./.cache
    done = subprocess.run(cmd, env={**os.environ, "AMOEBA_BOOK_SRC": str(src)}, cwd=out,
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise BookError(f"mkdocs build failed:\n{done.stderr.strip()}")
    return site


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    ex = sub.add_parser("execute", help="execute the notebooks and store their outputs")
    ex.add_argument("names", nargs="*", help="notebook prefixes (e.g. 01 03); default all")
    bd = sub.add_parser("build", help="build the book from the executed notebooks")
    bd.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    try:
        if args.command == "execute":
            for source in sources(args.names):
                t0 = time.perf_counter()
                target = write_executed(source)
                print(f"{target.relative_to(ROOT)}: executed in "
                      f"{time.perf_counter() - t0:.1f} s, {target.stat().st_size // 1024} KiB")
        else:
            site = build(args.out)
            print(f"book written to {site / 'index.html'}")
    except BookError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
