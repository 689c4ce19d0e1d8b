"""Footprints: each configuration's rectangle R_X, and the catalogue of all of them.

The robot team computes the real catalogue from the robot description; the planner takes any
catalogue with at least one entry and only needs each rectangle's size and placement.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass

DEFAULT_TRAVELLING = "T"
"""The travelling configuration's name unless told otherwise (``travelling_configuration``)."""


def rect_bounding_radius(length_m: float, width_m: float, offset_m) -> float:
    """Largest distance from the reference point to a corner of a ``length_m`` x
    ``width_m`` rectangle whose centre lies at ``offset_m`` (x, y) from it, m."""
    ox, oy = offset_m
    return math.hypot(abs(ox) + 0.5 * length_m, abs(oy) + 0.5 * width_m)


@dataclass(frozen=True)
class Footprint:
    """The simplified shape R_X of one configuration (paper section III.A).

    Attributes:
        name: configuration name, e.g. ``"T"`` or ``"d"``.
        code: binary code stored in the reconfiguration memory (``"00"`` for T, ``"01"`` for d).
        length_m: extent along the robot's x axis (forward), m.
        width_m: extent along the robot's y axis (left), m.
        offset_m: rectangle centre in the body frame relative to the reference point (the
            centre module's origin), (x, y) in m; (0, 0) for symmetric shapes.
    """

    name: str
    code: str
    length_m: float
    width_m: float
    offset_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"footprint name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.code, str) or not self.code or set(self.code) - {"0", "1"}:
            raise ValueError(
                f"footprint {self.name!r}: code must be a binary string, got {self.code!r}"
            )
        for label, value in (("length_m", self.length_m), ("width_m", self.width_m)):
            if not math.isfinite(float(value)) or value <= 0:
                raise ValueError(
                    f"footprint {self.name!r}: {label} must be a finite number > 0, got {value!r}"
                )
        offset = tuple(float(v) for v in self.offset_m)
        if len(offset) != 2 or not all(math.isfinite(v) for v in offset):
            raise ValueError(
                f"footprint {self.name!r}: offset_m must be two finite numbers, "
                f"got {self.offset_m!r}"
            )
        object.__setattr__(self, "offset_m", offset)

    @functools.cached_property
    def half_extent_m(self) -> tuple[float, float]:
        """(length / 2, width / 2), m."""
        return (0.5 * self.length_m, 0.5 * self.width_m)

    @functools.cached_property
    def bounding_radius_m(self) -> float:
        """Largest distance from the reference point to a corner of the rectangle, m."""
        return rect_bounding_radius(self.length_m, self.width_m, self.offset_m)


class FootprintCatalogue(Mapping[str, Footprint]):
    """An ordered, validated set of footprints keyed by configuration name.

    Args:
        footprints: the footprints (a mapping name -> Footprint or an iterable of them).
        travelling: name of the travelling configuration; it must be in the catalogue. None
            (the default) means ``"T"``, or the only footprint of a one-footprint catalogue
            without ``"T"``.
        narrow: optional name of the configuration meant for narrow spaces (default: the one
            with the smallest width).
        sweeps: optional envelopes of the reconfigurations, ``{(a, b): Footprint}``: the
            body-frame rectangle holding every part of the robot while it changes from ``a``
            to ``b`` in place (one entry serves both directions unless ``(b, a)`` is given
            too). A missing pair defaults to the smallest rectangle holding both footprints.
    """

    def __init__(
        self,
        footprints: Mapping[str, Footprint] | Iterable[Footprint],
        travelling: str | None = None,
        narrow: str | None = None,
        sweeps: Mapping[tuple[str, str], Footprint] | None = None,
    ) -> None:
        items = list(footprints.values()) if isinstance(footprints, Mapping) else list(footprints)
        if not items:
            raise ValueError("footprint catalogue is empty; expected at least one Footprint")
        table: dict[str, Footprint] = {}
        codes: dict[str, str] = {}
        for fp in items:
            if not isinstance(fp, Footprint):
                raise ValueError(f"catalogue entries must be Footprint objects, got {fp!r}")
            if fp.name in table:
                raise ValueError(f"configuration {fp.name!r} appears twice in the catalogue")
            if fp.code in codes:
                raise ValueError(
                    f"configurations {codes[fp.code]!r} and {fp.name!r} share code {fp.code!r}"
                )
            table[fp.name] = fp
            codes[fp.code] = fp.name
        if isinstance(footprints, Mapping):
            for key, fp in footprints.items():
                if key != fp.name:
                    raise ValueError(f"catalogue key {key!r} differs from footprint name "
                                     f"{fp.name!r}")
        if travelling is None:
            if DEFAULT_TRAVELLING in table or len(table) > 1:
                travelling = DEFAULT_TRAVELLING
            else:  # a one-shape robot travels in its only shape
                travelling = next(iter(table))
        if not isinstance(travelling, str) or travelling not in table:
            raise ValueError(
                f"travelling configuration {travelling!r} is not in the catalogue; expected "
                f"one of: {', '.join(table)}"
            )
        if narrow is None:
            narrow = min(table.values(), key=lambda f: (f.width_m, f.name)).name
        elif narrow not in table:
            raise ValueError(f"narrow configuration {narrow!r} is not in the catalogue "
                             f"({', '.join(table)})")
        self._table = table
        self.travelling = travelling
        self.narrow = narrow
        self._sweeps: dict[tuple[str, str], Footprint] = {}
        for key, fp in (sweeps or {}).items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise ValueError(f"sweep keys must be (from, to) name pairs, got {key!r}")
            for name in key:
                if name not in table:
                    raise ValueError(f"sweep {key!r}: unknown configuration {name!r} "
                                     f"({', '.join(table)})")
            if not isinstance(fp, Footprint):
                raise ValueError(f"sweep {key!r} must be a Footprint, got {fp!r}")
            self._sweeps[key] = fp
        self._sweep_cache: dict[tuple[str, str], Footprint] = {}

    def __getitem__(self, name: str) -> Footprint:
        try:
            return self._table[name]
        except KeyError:
            raise KeyError(
                f"unknown configuration {name!r}; catalogue has {', '.join(self._table)}"
            ) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._table)

    def __len__(self) -> int:
        return len(self._table)

    def __repr__(self) -> str:
        return f"FootprintCatalogue({list(self._table)}, travelling={self.travelling!r})"

    @property
    def sweeps(self) -> dict[tuple[str, str], Footprint]:
        """The envelopes given to the constructor, ``{(a, b): Footprint}``."""
        return dict(self._sweeps)

    def sweep(self, a: str, b: str) -> Footprint:
        """The body-frame rectangle (length, width, offset) holding every part of the robot
        during the change ``a`` -> ``b`` made in place: the given envelope of the pair (either
        order), else the smallest rectangle holding both footprints; ``a == b`` gives the
        footprint itself."""
        key = (a, b)
        hit = self._sweep_cache.get(key)
        if hit is not None:
            return hit
        fa, fb = self[a], self[b]
        if a == b:
            env = fa
        elif key in self._sweeps or (b, a) in self._sweeps:
            env = self._sweeps.get(key) or self._sweeps[(b, a)]
        else:
            x0 = min(fa.offset_m[0] - fa.length_m / 2, fb.offset_m[0] - fb.length_m / 2)
            x1 = max(fa.offset_m[0] + fa.length_m / 2, fb.offset_m[0] + fb.length_m / 2)
            y0 = min(fa.offset_m[1] - fa.width_m / 2, fb.offset_m[1] - fb.width_m / 2)
            y1 = max(fa.offset_m[1] + fa.width_m / 2, fb.offset_m[1] + fb.width_m / 2)
            env = Footprint(f"{a}->{b}", "0", x1 - x0, y1 - y0,
                            (0.5 * (x0 + x1), 0.5 * (y0 + y1)))
        self._sweep_cache[key] = env
        return env

    def by_code(self, code: str) -> Footprint:
        """The footprint with the given binary code."""
        for fp in self._table.values():
            if fp.code == code:
                return fp
        raise KeyError(f"no configuration with code {code!r}")

    def preference_order(self, exclude: str | None = None) -> list[str]:
        """Names in the order the narrow-space rule tries them: the travelling shape first,
        then the others from the widest to the narrowest (the least drastic change first),
        ties by name."""
        others = sorted(
            (fp for fp in self._table.values() if fp.name != self.travelling),
            key=lambda f: (-f.width_m, f.name),
        )
        order = [self.travelling] + [fp.name for fp in others]
        return [n for n in order if n != exclude]


def as_catalogue(catalogue: FootprintCatalogue | Mapping[str, Footprint] | Iterable[Footprint],
                 travelling: str | None = None) -> FootprintCatalogue:
    """Accept a catalogue, a dict name -> Footprint or a list of footprints, with the
    travelling configuration asked for.

    ``travelling`` None keeps a :class:`FootprintCatalogue`'s own travelling shape (and gives
    a dict or list the constructor's default). A name in the catalogue becomes the travelling
    shape: a :class:`FootprintCatalogue` with another one is copied (same footprints, narrow
    shape and sweeps) with this one. The default name ``"T"`` asked of a one-footprint
    catalogue without ``"T"`` gives that footprint (a one-shape robot travels in its only
    shape; that is how a planner with default parameters takes such a catalogue). Any other
    name not in the catalogue raises ``ValueError`` listing the names.
    """
    if not isinstance(catalogue, FootprintCatalogue):
        if isinstance(catalogue, str) or not isinstance(catalogue, Mapping | Iterable):
            raise ValueError(f"catalogue must be a FootprintCatalogue, a dict name -> "
                             f"Footprint or a list of Footprints, got {type(catalogue).__name__}")
        entries = catalogue if isinstance(catalogue, Mapping) else list(catalogue)
        if travelling == DEFAULT_TRAVELLING and len(entries) == 1:
            travelling = None
        return FootprintCatalogue(entries, travelling=travelling)
    if travelling is None or travelling == catalogue.travelling or (
            travelling == DEFAULT_TRAVELLING and len(catalogue) == 1):
        return catalogue
    if not isinstance(travelling, str) or travelling not in catalogue:
        raise ValueError(f"travelling configuration {travelling!r} is not in the catalogue; "
                         f"expected one of: {', '.join(catalogue)}")
    return FootprintCatalogue(list(catalogue.values()), travelling=travelling,
                              narrow=catalogue.narrow, sweeps=catalogue.sweeps)
