"""Build hooks.

- The robot description (urdf/) and the scene presets (assets/) live at the top of the
  source tree; a built wheel carries a copy of both inside the package, under
  amoeba_bullet/_data/, where amoeba_bullet.paths finds them once installed. An editable
  install reads them from the source tree instead.
- amoeba_bullet._raycast, the scanner's per-scan work in C, and planner._astar, the route
  search in C, are optional: without a C compiler the build goes on without them and the
  scanner and the planner do the same work in numpy and Python.
"""

import shutil
import sys
from pathlib import Path

from setuptools import Extension, setup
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


# no contraction of a * b + c into one fused operation, so the C code rounds as numpy does
FLAGS = [] if sys.platform == "win32" else ["-ffp-contract=off"]


def c_module(name: str, source: str) -> Extension:
    """An optional C module built with the shared buffer checks (csrc/buffers.h)."""
    return Extension(name, [source], include_dirs=["csrc"], depends=["csrc/buffers.h"],
                     extra_compile_args=FLAGS, optional=True)


setup(
    cmdclass={"build_py": BuildPyWithData},
    ext_modules=[
        c_module("amoeba_bullet._raycast", "amoeba_bullet/_raycast.c"),
        c_module("planner._astar", "planner/_astar.c"),
    ],
)
