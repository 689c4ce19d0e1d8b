"""Build hook: the robot description (urdf/) and the scene presets (assets/) live at the top
of the source tree; a built wheel carries a copy of both inside the package, under
amoeba_bullet/_data/, where amoeba_bullet.paths finds them once installed. An editable
install reads them from the source tree instead."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
DATA_DIRS = ("urdf", "assets")


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        target = Path(self.build_lib) / "amoeba_bullet" / "_data"
        shutil.rmtree(target, ignore_errors=True)  # a reused build folder: no stale files
        for name in DATA_DIRS:
            shutil.copytree(ROOT / name, target / name, dirs_exist_ok=True,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


setup(cmdclass={"build_py": BuildPyWithData})
