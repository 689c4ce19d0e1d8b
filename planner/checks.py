"""Input checks shared by every module: is a value an integer, a finite number, a vector.

Each returns a plain answer or raises a one-line ``ValueError`` naming the value; callers at
the user's edge (command line, files) turn that into their own error type.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def is_int(value) -> bool:
    """An integer (Python or numpy), and not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


def is_number(value) -> bool:
    """A finite real number (Python or numpy), and not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_) \
        and math.isfinite(value)


def finite_numbers(value, count: int, what: str, layout: str) -> tuple[float, ...]:
    """``value`` as ``count`` finite floats, else a one-line ``ValueError`` naming ``what``
    and the expected ``layout`` (e.g. ``"(x, y, yaw)"``)."""
    arr = None
    if not isinstance(value, str | bytes):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):  # ragged nesting
            arr = None
    if arr is None or arr.shape != (count,) or arr.dtype.kind not in "iuf" \
            or not np.isfinite(arr).all():
        raise ValueError(f"{what} must be {count} finite numbers {layout}, got {value!r}")
    return tuple(float(v) for v in arr)
