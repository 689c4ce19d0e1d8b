"""Where the package's data are: the robot description (``urdf/``) and the scene presets
(``assets/``). In a source checkout (and an editable install) they sit at the top of the
tree, beside the package; a built wheel carries a copy inside the package, under
``amoeba_bullet/_data/``."""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """The folder ``name`` (``"urdf"`` or ``"assets"``): the installed package's copy if
    there is one (so that an unrelated ``urdf`` or ``assets`` folder beside the installed
    package cannot shadow it), else the source tree's."""
    installed = PACKAGE_DIR / "_data" / name
    return installed if installed.is_dir() else PACKAGE_DIR.parent / name
