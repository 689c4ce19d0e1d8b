"""Option types and output checks shared by the commands.

The types are argparse ``type=`` callables: a bad value is refused while the command line
is parsed, before anything runs or is written, with one line naming the option and the
value (``amoeba-bullet run: error: argument --seed: expected an integer >= 0, got '-1'``).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from amoeba_bullet.errors import UserInputError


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


def prepare_out_file(
    out: str | os.PathLike, suffixes: tuple[str, ...], option: str = "--out"
) -> Path:
    """Check that the file ``out`` can be written before the work that produces it: the
    name ends in one of ``suffixes``, it is not a folder, its folder exists or is created
    (:func:`~amoeba_bullet.run_output.prepare_out_dir`) and a file can be opened there.
    Raises :class:`UserInputError` naming ``option`` and the path; leaves no file behind."""
    from amoeba_bullet.run_output import prepare_out_dir

    path = Path(out)
    if path.suffix.lower() not in suffixes:
        raise UserInputError(
            f"{option} {str(path)!r}: expected a file name ending in {' or '.join(suffixes)}"
        )
    if path.is_dir():
        raise UserInputError(f"{option} {str(path)!r}: is an existing folder, not a file")
    try:
        prepare_out_dir(path.parent)
    except UserInputError as exc:
        raise UserInputError(f"{option} {str(path)!r}: its folder cannot be used ({exc})") from None
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise UserInputError(
            f"{option} {str(path)!r}: cannot write the file ({exc.strerror})"
        ) from None
    if not existed:
        path.unlink()
    return path
