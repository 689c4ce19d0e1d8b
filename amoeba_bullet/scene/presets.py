"""Committed scene presets under ``assets/scenes/<name>/<name>.yaml`` and name lookup."""

from __future__ import annotations

import os
from pathlib import Path

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.paths import data_dir

#: The preset directory: the source tree's ``assets/scenes``, or the installed package's copy.
PRESET_DIR = data_dir("assets") / "scenes"


def preset_names() -> list[str]:
    """Sorted names of the committed presets."""
    if not PRESET_DIR.is_dir():
        return []
    return sorted(d.name for d in PRESET_DIR.iterdir() if (d / f"{d.name}.yaml").is_file())


def resolve_scene(name_or_path: str | os.PathLike) -> Path:
    """The scene file for ``--scene``: an existing file path, or a preset name.

    Raises UserInputError naming the value and listing the valid preset names.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    name = str(name_or_path)
    if name in preset_names():
        return PRESET_DIR / name / f"{name}.yaml"
    names = ", ".join(preset_names()) or "(none installed)"
    raise UserInputError(
        f"--scene: {name!r} is neither a scene file nor a preset; presets: {names}"
    )
