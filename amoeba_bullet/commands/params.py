"""``--param KEY=VALUE`` on the command line: each value typed as its planner parameter."""

from __future__ import annotations

import math

from amoeba_bullet.errors import UserInputError

#: Text accepted for a boolean planner parameter (``--param gap_probes=false``).
BOOL_WORDS = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}


def planner_param_types() -> dict[str, type]:
    """The type :class:`~planner.params.PlannerParams` declares for each parameter (bool,
    int, float or str), keyed by field name and by paper symbol."""
    import dataclasses
    import typing

    from planner.params import PlannerParams

    hints = typing.get_type_hints(PlannerParams)
    types = {f.name: hints[f.name] for f in dataclasses.fields(PlannerParams)}
    types.update({alias: types[name] for alias, name in PlannerParams.ALIASES.items()})
    return types


def _param_label(key: str) -> str:
    from planner.params import PlannerParams

    name = PlannerParams.ALIASES.get(key)
    return f"{key} ({name})" if name else key


def _param_value(item: str, key: str, raw: str, kind: type | None):
    """``raw`` as the type ``kind`` of parameter ``key`` (None: not a planner parameter,
    typed by its look so that PlannerParams can name it with the list of valid keys)."""
    low = raw.lower()

    def bad(expected: str) -> UserInputError:
        return UserInputError(f"--param {item!r}: expected {expected} for "
                              f"{_param_label(key)}, got {raw!r}")

    if kind is bool:
        if low not in BOOL_WORDS:
            raise bad("true or false (or yes/no, 1/0)")
        return BOOL_WORDS[low]
    if kind is int:
        try:
            return int(raw)
        except ValueError:
            pass
        try:
            value = float(raw)  # 12.0 is a whole number too, as PlannerParams takes it
        except ValueError:
            raise bad("a whole number") from None
        if not (math.isfinite(value) and value == int(value)):
            raise bad("a whole number")
        return int(value)
    if kind is float:
        try:
            value = float(raw)
        except ValueError:
            raise bad("a number") from None
        if not math.isfinite(value):
            raise bad("a finite number")
        return value
    if kind is str:
        return raw
    if low in ("true", "false"):
        return low == "true"
    for cast in (int, float):
        try:
            return cast(raw)
        except ValueError:
            pass
    return raw


def parse_params(items: list[str] | None) -> dict:
    """``KEY=VALUE`` strings (``--param``) to a dict of planner parameters.

    Each value takes the type :class:`~planner.params.PlannerParams` declares for its key:
    booleans from true/false, yes/no or 1/0; whole numbers for int fields; finite numbers for
    float fields; text as given for str fields (``follow_side=left``). The known values are
    then checked together by PlannerParams' own validation (choices such as follow_side's,
    ranges, relations between parameters). A key that is no planner parameter is kept, typed
    by its look, for PlannerParams to refuse with the list of valid keys. Every bad item
    raises :class:`UserInputError` naming it.
    """
    from planner.params import PlannerParams

    types = planner_param_types()
    out: dict = {}
    for item in items or []:
        if "=" not in item:
            raise UserInputError(f"--param {item!r}: expected KEY=VALUE, e.g. c3=16")
        key, _, raw = item.partition("=")
        key, raw = key.strip(), raw.strip()
        if not key or not raw:
            raise UserInputError(f"--param {item!r}: expected KEY=VALUE, e.g. c3=16")
        if key in out:
            raise UserInputError(f"--param {item!r}: {key} is given twice; give each "
                                 "parameter once")
        out[key] = _param_value(item, key, raw, types.get(key))
    try:
        PlannerParams.from_mapping({k: v for k, v in out.items() if k in types})
    except ValueError as exc:
        raise UserInputError(f"--param: {exc}") from None
    return out
