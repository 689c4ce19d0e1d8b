"""Which planner a run uses: a built-in name, ``package.module:Class``,
``path/to/file.py:Class``, a planner class or a planner object.

A class is built as ``Class(catalogue, params, seed)``, the constructor of
:class:`planner.base.Planner`; an object is used as it is. Either must have ``reset`` and
``decide``. Every mistake is one :class:`~amoeba_bullet.errors.UserInputError` line naming
the value.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import sys
from pathlib import Path

from amoeba_bullet.errors import UserInputError

INTERFACE = ("reset", "decide")
"""The methods the loop calls on a planner."""


def _load_class(spec: str):
    """The object named by ``module:Name`` or ``file.py:Name``."""
    where, _, name = spec.rpartition(":")
    if not where or not name:
        raise UserInputError(f"--planner {spec!r}: expected a built-in name, "
                             "package.module:Class or path/to/file.py:Class")
    if where.endswith(".py"):
        path = Path(where)
        if not path.is_file():
            raise UserInputError(f"--planner {spec!r}: no file {where}")
        mod_name = f"amoeba_user_planner_{abs(hash(str(path.resolve())))}"
        try:
            module_spec = importlib.util.spec_from_file_location(mod_name, path)
            module = importlib.util.module_from_spec(module_spec)
            sys.modules[mod_name] = module
            module_spec.loader.exec_module(module)
        except Exception as exc:  # a user's file may raise anything while it loads
            sys.modules.pop(mod_name, None)
            raise UserInputError(f"--planner {spec!r}: {where} failed to load: "
                                 f"{type(exc).__name__}: {exc}") from None
    else:
        try:
            module = importlib.import_module(where)
        except ImportError as exc:
            raise UserInputError(f"--planner {spec!r}: cannot import module {where!r} "
                                 f"({exc})") from None
        except Exception as exc:
            raise UserInputError(f"--planner {spec!r}: module {where!r} failed to load: "
                                 f"{type(exc).__name__}: {exc}") from None
    if not hasattr(module, name):
        raise UserInputError(f"--planner {spec!r}: {where} has no {name!r}")
    return getattr(module, name)


def check_interface(obj, label: str) -> None:
    """Refuse an object without callable ``reset`` and ``decide``."""
    missing = [m for m in INTERFACE if not callable(getattr(obj, m, None))]
    if missing:
        raise UserInputError(f"planner {label}: expected an object with reset() and decide() "
                             f"(the planner.base.Planner interface); it has no "
                             f"{' or '.join(m + '()' for m in missing)}")


def build_planner(spec, catalogue, params, seed: int, configuration: str, grid_fn):
    """``(planner object, its name)`` for ``spec``.

    Built-in names get the options their names imply: the start shape for "fixed" (and the
    shape of "bug2" and "apf"), the map ``grid_fn()`` (grid, origin, resolution) for
    "oracle", the map's extent (bounds, not its cells) for "shape-shifting-map".
    """
    import planner as planner_pkg

    if isinstance(spec, str) and spec in planner_pkg.PLANNER_NAMES:
        kw = {}
        if spec == "fixed":
            kw["configuration"] = configuration
        if spec == "oracle":
            grid, origin, res = grid_fn()
            kw.update(grid=grid, origin_xy=origin, resolution_m=res)
        if spec == "shape-shifting-map":  # the map's extent only, never its cells
            grid, origin, res = grid_fn()
            ny, nx = grid.shape
            kw["bounds"] = (origin[0], origin[1], origin[0] + nx * res, origin[1] + ny * res)
        try:
            return planner_pkg.make_planner(spec, catalogue, params, seed=seed, **kw), spec
        except ValueError as exc:
            raise UserInputError(str(exc)) from None
    if isinstance(spec, str):
        if ":" not in spec:
            raise UserInputError(f"unknown planner {spec!r}; valid planners are "
                                 f"{', '.join(planner_pkg.PLANNER_NAMES)}, or "
                                 "package.module:Class or path/to/file.py:Class")
        obj, label = _load_class(spec), spec
    else:
        obj, label = spec, type(spec).__name__ if not inspect.isclass(spec) else spec.__name__
    if inspect.isclass(obj):
        check_interface(obj, repr(label))
        try:
            obj = obj(catalogue, params, seed)
        except Exception as exc:
            raise UserInputError(f"planner {label!r}: Class(catalogue, params, seed) failed: "
                                 f"{type(exc).__name__}: {exc}") from None
    check_interface(obj, repr(label))
    name = getattr(obj, "name", None)
    if not isinstance(name, str) or not name or name == "planner":
        name = label if isinstance(label, str) else type(obj).__name__
    return obj, name
