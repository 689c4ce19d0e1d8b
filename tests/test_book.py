"""The book: built from the committed, executed notebooks and the READMEs with mkdocs.

The build renders stored outputs (it executes nothing), so it is quick; test_notebooks.py
executes the sources. A real headless browser (Debian's ``chromium``) opens a built page and
the screenshot's pixels must show a notebook's figure.
"""

import base64
import io
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mkdocs")
pytest.importorskip("mkdocs_jupyter")
nbformat = pytest.importorskip("nbformat")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "notebooks"))
import book  # noqa: E402  (notebooks/book.py, the build script)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FIGURE_PIXELS_MIN = 20_000
"""Screen pixels a shown figure must change, at least (a 720 x 720 figure has 518 400)."""


@pytest.fixture(scope="session")
def site(tmp_path_factory):
    return book.build(tmp_path_factory.mktemp("book"))


def test_book_has_every_notebook_with_its_pictures(site):
    assert (site / "index.html").is_file()
    assert (site / "planner.html").is_file()
    for source in book.sources():
        page = site / "notebooks" / f"{source.stem}.html"
        assert page.is_file(), f"{page.name} was not built"
        html = page.read_text()
        images = re.findall(r'<img[^>]+src="data:image/(?:png|gif);base64,', html)
        assert images, f"{page.name} shows no picture"


def test_pages_load_a_local_mathjax_for_the_equations(site):
    page = site / "notebooks" / "04_reaching_the_goal.html"
    html = page.read_text()
    scripts = re.findall(r'<script[^>]+src="([^"]+)"', html)
    mathjax = [src for src in scripts if "mathjax" in src.lower()]
    assert mathjax == ["../javascripts/mathjax-config.js", "../javascripts/mathjax/MathJax.js"]
    for src in mathjax:  # both in the site: the equations typeset without a network
        assert (page.parent / src).resolve().is_file(), f"{src} is not in the site"
    assert (site / "javascripts" / "mathjax" / "config" /
            "TeX-AMS-MML_HTMLorMML-full.js").is_file()
    assert "$\\lambda = c_1" in html  # the LaTeX is in the page for MathJax to typeset


def test_animation_is_shown(site):
    html = (site / "notebooks" / "01_robot_and_configurations.html").read_text()
    assert re.search(r'<img[^>]+src="data:image/gif;base64,', html), "the GIF is not shown"


def test_readme_pictures_are_copied(site):
    html = (site / "index.html").read_text()
    for src in re.findall(r'<img[^>]+src="(docs/[^"]+)"', html):
        assert (site / src).is_file(), f"index.html shows {src}, which is not in the site"


def _with_error(tmp_path):
    nb = nbformat.read(ROOT / "notebooks" / "01_robot_and_configurations.ipynb", as_version=4)
    cell = next(c for c in nb.cells if c.cell_type == "code")
    cell.outputs.append(nbformat.v4.new_output("error", ename="ZeroDivisionError",
                                               evalue="division by zero", traceback=[]))
    path = tmp_path / "01_robot_and_configurations.ipynb"
    nbformat.write(nb, path)
    return path


def test_build_fails_on_a_notebook_error(tmp_path):
    with pytest.raises(book.BookError, match="ZeroDivisionError"):
        book.build(tmp_path / "out", notebooks=[_with_error(tmp_path)])


def test_build_fails_on_a_notebook_without_outputs(tmp_path):
    nb = nbformat.read(ROOT / "notebooks" / "01_robot_and_configurations.ipynb", as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
    path = tmp_path / "01_robot_and_configurations.ipynb"
    nbformat.write(nb, path)
    with pytest.raises(book.BookError, match="no outputs"):
        book.build(tmp_path / "out", notebooks=[path])


def test_execute_fails_on_a_figure_that_does_not_draw(tmp_path):
    """A figure that fails only when shown (here bad mathtext) stores an error output
    without failing its cell: execute must still stop, naming it."""
    source = tmp_path / "99_bad_figure.py"
    source.write_text('# %%\nimport matplotlib.pyplot as plt\n\n'
                      'plt.plot([0, 1], label="$\\\\unknownsymbol$")\nplt.legend()\nplt.show()\n')
    with pytest.raises(book.BookError, match="99_bad_figure.py: code cell 1 holds an error"):
        book.execute_notebook(source)


def test_stored_notebooks_have_no_error():
    for source in book.sources():
        book.check_outputs(source.with_suffix(".ipynb"))


WINDOW = (1100, 6000)
"""The browser's window (px): tall, so the page's first figures are in the screenshot."""
HIDE_IMAGES = "<style>img { visibility: hidden !important; }</style>"


def _screenshot(page: Path, shot: Path) -> np.ndarray:
    from PIL import Image

    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--window-size={WINDOW[0]},{WINDOW[1]}",
           f"--screenshot={shot}", page.as_uri()]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert shot.is_file(), f"chromium wrote no screenshot: {done.stderr[-2000:]}"
    return np.asarray(Image.open(shot).convert("RGB")).astype(int)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                    "(scripts/system-deps.sh installs it: apt-get install -y chromium)")
def test_browser_shows_a_notebook_figure(site, tmp_path):
    """The page as shown, against the same page with its images hidden."""
    from PIL import Image

    page = site / "notebooks" / "01_robot_and_configurations.html"
    html = page.read_text()
    shown = page.with_name("_shown.html")
    hidden = page.with_name("_hidden.html")
    shown.write_text(html)
    hidden.write_text(html.replace("</head>", HIDE_IMAGES + "</head>", 1))
    a = _screenshot(shown, tmp_path / "shown.png")
    b = _screenshot(hidden, tmp_path / "hidden.png")
    changed = np.abs(a - b).sum(axis=2) > 30
    assert changed.sum() >= FIGURE_PIXELS_MIN, (
        f"only {changed.sum()} pixels differ with the images hidden: no figure is shown")
    # what appears is the notebook's figure: its colours are those of the embedded PNG
    first = re.search(r'src="data:image/png;base64,([^"]+)"', html).group(1)
    figure = np.asarray(Image.open(io.BytesIO(base64.b64decode(first))).convert("RGB"))
    figure = figure.astype(int)
    saturated = lambda px: (px.max(axis=-1) - px.min(axis=-1)) > 80  # noqa: E731
    assert saturated(figure).mean() > 0.01, "the first figure has no colour to look for"
    shown_colour = saturated(a[changed]).mean()
    assert shown_colour > 0.3 * saturated(figure).mean(), (
        f"the changed pixels are {shown_colour:.1%} colourful, the figure "
        f"{saturated(figure).mean():.1%}: what is shown is not the figure")


TYPESET_MIN = 20
"""Typeset formulas notebook 04 must show at least (its prose and equations hold about 50)."""


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                    "(scripts/system-deps.sh installs it: apt-get install -y chromium)")
def test_browser_typesets_the_equations_offline(site):
    """The page's DOM after its scripts ran: MathJax (the local copy) replaced the LaTeX."""
    page = site / "notebooks" / "04_reaching_the_goal.html"
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
           "--virtual-time-budget=10000", "--dump-dom", page.as_uri()]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    dom = done.stdout
    assert "</html>" in dom, f"chromium dumped no page: {done.stderr[-2000:]}"
    typeset = len(re.findall(r'<span class="MathJax"', dom))
    assert typeset >= TYPESET_MIN, f"only {typeset} formulas typeset: MathJax did not run"
    assert "Math Processing Error" not in dom
    # eq. (1)'s LaTeX now sits in MathJax's source script, no longer as text between dollars
    assert re.search(r'<script type="math/tex[^>]*>\\lambda = c_1', dom)
    assert "$\\lambda = c_1" not in dom
