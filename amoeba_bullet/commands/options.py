"""Option types shared by the commands (the output checks are
:func:`amoeba_bullet.run_output.prepare_out_dir` and ``prepare_out_file``).

The types are argparse ``type=`` callables: a bad value is refused while the command line
is parsed, before anything runs or is written, with one line naming the option and the
value (``amoeba-bullet run: error: argument --seed: expected an integer >= 0, got '-1'``).
"""

from __future__ import annotations

import argparse
import math


def _integer(text: str, low: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return value


def _number(text: str, low: float, strict: bool, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not math.isfinite(value) or value < low or (strict and value == low):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return value


def seed(text: str) -> int:
    """A random seed: an integer >= 0 (numpy's generators take no negative seeds)."""
    return _integer(text, 0, "an integer >= 0")


def count(text: str) -> int:
    """An integer >= 0."""
    return _integer(text, 0, "an integer >= 0")


def positive_int(text: str) -> int:
    """An integer >= 1."""
    return _integer(text, 1, "an integer >= 1")


def positive_float(text: str) -> float:
    """A finite number > 0."""
    return _number(text, 0.0, True, "a finite number > 0")


def non_negative_float(text: str) -> float:
    """A finite number >= 0."""
    return _number(text, 0.0, False, "a finite number >= 0")


def finite_float(text: str) -> float:
    """Any finite number."""
    return _number(text, -math.inf, False, "a finite number")
