"""A procedural collapsed building, seeded and deterministic.

Layout: an outer shell (the scene boundary) split into a grid of rooms by interior walls.
Each wall between two adjacent rooms gets one opening kind:

* ``doorway`` - the travelling shape "T" passes (width >= ``doorway_min_m``); a random
  spanning tree of the ordinary rooms gets doorways, so every ordinary room is reachable in T;
* ``d_gap`` - wider than the narrow shape "d" plus twice the safe distance, narrower than T's
  width: only "d" fits. ``d_only_rooms`` rooms are reached only through such a gap, and
  further d-gaps are short cuts between ordinary rooms;
* ``narrow`` - narrower than "d": nothing fits;
* ``solid`` - no opening; ``n_collapsed_walls`` of these have a broken section (a low, jagged
  stub with debris).

Walls are given out in that order: the doorways, a d-gap into each d-only room, d-gaps
between ordinary rooms, the narrow gaps, then (while ``n_d_gaps`` is not reached) second
d-gaps into d-only rooms. A grid of rooms with too few interior walls gets fewer openings
than asked; ``BuildingMetadata.openings`` records placed and asked, and
``BuildingMetadata.shortfall()`` says it in one line.

Then: leaning slabs against walls (their low end blocks the body band, the high part not),
flat slabs on posts leaving low overhangs the robot passes under, and rubble fields of cinder
blocks (0.41 x 0.20 x 0.20 m), lumber (0.61 to 2.44 x 0.10 x 0.05 m) and concrete chunks
(convex, 0.15 to 0.5 m), kept clear of openings and of the start and goal.

All numbers are rounded to 0.1 mm before they enter the scene, so a written and re-read scene
is the same scene, and the same seed and parameters give byte-identical files.

Reachability (the start/goal pair and each gap's ``fits``) is checked on the occupancy grid
of the body band: a configuration of width b can be at a cell when no obstacle cell lies
within b / 2 of it (a necessary condition for the rectangle to get there).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import amoeba_bullet.scene.geometry as geo
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene.model import (
    DEFAULT_Z_BAND,
    GENERATORS,
    Boundary,
    Box,
    MeshItem,
    Pose2D,
    Scene,
    Wall,
    _fail,
    _mapping,
    _number,
    _text,
    _vector,
)
from planner.checks import is_int

KEEP_CLEAR_M = 1.0
"""Half the side of the square kept clear of rubble round the start and round the goal, m;
the two squares may not overlap (a goal that close to the start is no task)."""

COLORS = {
    "wall": (0.72, 0.68, 0.62),
    "broken_wall": (0.62, 0.58, 0.52),
    "slab": (0.55, 0.57, 0.62),
    "post": (0.45, 0.45, 0.48),
    "cinder_block": (0.58, 0.58, 0.56),
    "lumber": (0.70, 0.52, 0.30),
    "concrete": (0.52, 0.50, 0.47),
}


@dataclass
class BuildingParams:
    """Generator parameters (metres unless stated). Gap thresholds follow the footprints.

    ``footprint_T_m`` / ``footprint_d_m`` are (length, width) of the travelling and narrow
    configurations; ``safe_distance_m`` is the planner's d_s.
    """

    extent: tuple[float, float] = (20.0, 12.0)
    rooms: tuple[int, int] = (3, 2)
    wall_thickness: float = 0.2
    wall_height: float = 1.5
    boundary_height: float = 1.8
    rubble_density: float = 0.25
    n_d_gaps: int = 2
    n_narrow_gaps: int = 1
    d_only_rooms: int = 1
    n_slabs: int = 3
    n_collapsed_walls: int = 2
    footprint_T_m: tuple[float, float] = (0.67, 1.08)
    footprint_d_m: tuple[float, float] = (2.56, 0.32)
    safe_distance_m: float = 0.1
    doorway_min_m: float = 1.4
    gap_margin_m: float = 0.03
    t_block_margin_m: float = 0.18
    grid_resolution_m: float = 0.05
    #: "rooms": start and goal at random spots of the first and last column of rooms;
    #: "across_d_gap": facing each other through a gap only "d" fits (the paper's Fig. 9
    #: situation), ``start_goal_distance_m`` from it on either side.
    start_goal: str = "rooms"
    start_goal_distance_m: float = 3.0
    name: str = ""
    #: check the start and goal with the planner's lattice oracle (the robot's own motion
    #: model: turning room and the room each reconfiguration sweeps, d_s kept); the grid
    #: flood fill alone lets through goals that no shape can turn into. A few seconds.
    oracle_check: bool = True

    def __post_init__(self) -> None:
        self.extent = tuple(float(v) for v in self.extent)
        self.rooms = tuple(int(v) for v in self.rooms)
        self.footprint_T_m = tuple(float(v) for v in self.footprint_T_m)
        self.footprint_d_m = tuple(float(v) for v in self.footprint_d_m)
        if len(self.extent) != 2 or min(self.extent) < 4.0:
            raise UserInputError(
                f"extent: expected [x, y] of at least 4 m each (got {self.extent})"
            )
        cols, rows = self.rooms
        if cols < 1 or rows < 1 or cols * rows < 2:
            raise UserInputError(
                f"rooms: expected [cols, rows] with at least 2 rooms (got {self.rooms})"
            )
        if self.extent[0] / cols < 3.0 or self.extent[1] / rows < 3.0:
            raise UserInputError(
                f"rooms: {self.rooms} makes rooms smaller than 3 m for extent {self.extent}"
            )
        if self.start_goal not in ("rooms", "across_d_gap"):
            raise UserInputError(
                f"start_goal: expected 'rooms' or 'across_d_gap' (got {self.start_goal!r})"
            )
        if self.start_goal == "across_d_gap" and self.n_d_gaps < 1:
            raise UserInputError("start_goal: 'across_d_gap' needs n_d_gaps >= 1")
        if int(self.n_d_gaps) < int(self.d_only_rooms):
            raise UserInputError(
                f"n_d_gaps: {self.n_d_gaps} is fewer than d_only_rooms {self.d_only_rooms}; "
                "each d-only room is entered through a d-gap of its own"
            )
        if self.start_goal_distance_m <= 0:
            raise UserInputError(
                f"start_goal_distance_m: expected a distance > 0 m "
                f"(got {self.start_goal_distance_m})"
            )
        if self.rubble_density < 0:
            raise UserInputError(
                f"rubble_density: expected pieces per m^2 >= 0 (got {self.rubble_density})"
            )
        for key in ("n_d_gaps", "n_narrow_gaps", "d_only_rooms", "n_slabs", "n_collapsed_walls"):
            if int(getattr(self, key)) < 0:
                raise UserInputError(f"{key}: expected an integer >= 0 (got {getattr(self, key)})")
        lo, hi = self.d_gap_range()
        if lo >= hi:
            raise UserInputError(
                f"footprints: no d-only gap width exists between {lo:.2f} and {hi:.2f} m; "
                "expected the d width + 2 safe distances to be well below the T width"
            )

    # thresholds derived from the footprints ---------------------------------------------
    def d_gap_range(self) -> tuple[float, float]:
        """(min, max) width of a gap only "d" fits: d width + 2 d_s + margin .. T width - margin."""
        b_t, b_d = self.footprint_T_m[1], self.footprint_d_m[1]
        return (b_d + 2 * self.safe_distance_m + self.gap_margin_m, b_t - self.t_block_margin_m)

    def narrow_range(self) -> tuple[float, float]:
        """(min, max) width of a gap nothing fits through: below the d width."""
        b_d = self.footprint_d_m[1]
        return (0.4 * b_d, b_d - 0.05)

    def doorway_range(self) -> tuple[float, float]:
        """(min, max) doorway width: T width + 2 d_s + margin, at least ``doorway_min_m``."""
        lo = max(self.doorway_min_m, self.footprint_T_m[1] + 2 * self.safe_distance_m + 0.12)
        return (lo, lo + 0.4)

    def fits(self, width_m: float) -> list[str]:
        """Configurations whose width plus twice the safe distance fit a gap of ``width_m``."""
        out = []
        for name, (_, b) in (("T", self.footprint_T_m), ("d", self.footprint_d_m)):
            if width_m >= b + 2 * self.safe_distance_m:
                out.append(name)
        return out


@dataclass
class BuildingMetadata:
    """What the generator knows about its building (metres, degrees).

    ``gaps``: dicts with ``kind``, ``center`` [x, y], ``width_m``, ``wall_axis`` ('x' or 'y':
    the direction the wall runs), ``fits`` (configurations). ``reachable_by``: the
    configurations that reach the goal from the start on their own, plus ``any`` when the
    shape-shifting robot does (by the lattice oracle when ``params["oracle_check"]``, else
    by the grid flood fill, without ``any``);
    ``oracle_length_m``: the oracle's path length for the shape-shifting robot (None
    without the oracle check). ``grid``: the occupancy grid (ny, nx)
    bool of the body band, origin (0, 0), ``grid_resolution_m`` cells.
    """

    seed: int
    params: dict
    start: dict
    goal: dict
    gaps: list[dict]
    reachable_by: list[str]
    rooms: list[dict]
    thresholds: dict
    grid_resolution_m: float
    grid: np.ndarray = field(repr=False)
    #: {"d_gap": [placed, asked], "narrow": [placed, asked]}: an opening needs an interior
    #: wall of its own, so a small grid of rooms can hold fewer than asked
    openings: dict = field(default_factory=dict)
    oracle_length_m: float | None = None

    def to_json_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if k != "grid"}
        d["grid_shape"] = list(self.grid.shape)
        return d

    def shortfall(self) -> str | None:
        """One line saying which openings got fewer walls than asked, or None."""
        names = {"d_gap": "d-gaps", "narrow": "narrow gaps"}
        short = [f"{placed} of {asked} {names.get(kind, kind)}"
                 for kind, (placed, asked) in sorted(self.openings.items()) if placed < asked]
        if not short:
            return None
        return ("placed " + " and ".join(short) + ": each opening needs an interior wall "
                "of its own, and the others hold the doorways that keep every ordinary room "
                "reachable; ask for more rooms (--rooms) or fewer openings")


def _r(x: float) -> float:
    v = round(float(x), 4)
    return 0.0 if v == 0 else v


# ------------------------------------------------------------------------------ grids
def dilate(grid: np.ndarray, radius_cells: float) -> np.ndarray:
    """Binary dilation of a bool grid by a disc of ``radius_cells`` (numpy shifts)."""
    r = int(math.floor(radius_cells))
    if r <= 0:
        return grid.copy()
    ny, nx = grid.shape
    padded = np.pad(grid, r, constant_values=True)  # outside the floor is blocked
    out = np.zeros_like(grid)
    for dj in range(-r, r + 1):
        span = int(math.floor(math.sqrt(max(radius_cells**2 - dj * dj, 0.0))))
        # OR of a horizontal run of the padded grid: shift by each di in [-span, span]
        rows = padded[r + dj : r + dj + ny]
        for di in range(-span, span + 1):
            out |= rows[:, r + di : r + di + nx]
    return out


def flood_fill(free: np.ndarray, seed_ij: tuple[int, int]) -> np.ndarray:
    """Cells 4-connected to ``seed_ij`` = (row, col) through ``free`` cells (bool grid)."""
    reached = np.zeros_like(free)
    j, i = seed_ij
    if not (0 <= j < free.shape[0] and 0 <= i < free.shape[1]) or not free[j, i]:
        return reached
    reached[j, i] = True
    while True:
        grown = reached.copy()
        grown[1:] |= reached[:-1]
        grown[:-1] |= reached[1:]
        grown[:, 1:] |= reached[:, :-1]
        grown[:, :-1] |= reached[:, 1:]
        grown &= free
        if np.array_equal(grown, reached):
            return reached
        # several steps per comparison keep the loop count low
        for _ in range(8):
            g = grown.copy()
            g[1:] |= grown[:-1]
            g[:-1] |= grown[1:]
            g[:, 1:] |= grown[:, :-1]
            g[:, :-1] |= grown[:, 1:]
            grown = g & free
        reached = grown


# ------------------------------------------------------------------------------ pieces
def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    t = (1.0 + math.sqrt(5.0)) / 2.0
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        float,
    )
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    return v / np.linalg.norm(v[0]), f


def concrete_chunk(rng: np.random.Generator, xy, size_m: float):
    """A convex chunk: an icosahedron scaled per axis (affine, so still convex), rotated,
    resting on the floor at ``xy``. Returns (vertices (12, 3), faces (20, 3))."""
    v, f = _icosahedron()
    scale = size_m / 2 * rng.uniform([0.7, 0.5, 0.35], [1.0, 0.9, 0.6])
    rot = geo.rotation_matrix(*rng.uniform([-15, -15, -180], [15, 15, 180]))
    v = (v * scale) @ rot.T
    v[:, 0] += xy[0]
    v[:, 1] += xy[1]
    v[:, 2] -= v[:, 2].min() + 0.01  # sunk 1 cm into the floor
    return np.round(v, 5), f


def write_obj(path: Path, chunks: list[tuple[np.ndarray, np.ndarray]]) -> None:
    """Write chunks (vertices, faces) as one OBJ, one ``o`` object each. Deterministic text."""
    lines = ["# concrete rubble chunks, world coordinates in metres (amoeba-bullet)"]
    offset = 1
    for k, (v, f) in enumerate(chunks):
        lines.append(f"o chunk_{k:03d}")
        lines.extend(f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in v)
        lines.extend(f"f {a + offset} {b + offset} {c + offset}" for a, b, c in f)
        offset += len(v)
    path.write_text("\n".join(lines) + "\n")


class _Keepout:
    """Axis-aligned rectangles rubble must stay out of."""

    def __init__(self) -> None:
        self.rects: list[tuple[float, float, float, float]] = []

    def add(self, x0, y0, x1, y1) -> None:
        self.rects.append((min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1)))

    def hits(self, pts: np.ndarray) -> bool:
        for x0, y0, x1, y1 in self.rects:
            if np.any(
                (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
            ):
                return True
        return False


# ------------------------------------------------------------------------------ generator
@dataclass
class _Build:
    """The building as the stages of :func:`generate_building` make it (metres).

    ``segments``: one interior wall between two adjacent rooms each, as (room_a, room_b,
    axis, fixed, lo, hi): the wall runs along ``axis`` at ``fixed`` from ``lo`` to ``hi``;
    ``kinds`` its opening kind; ``order`` the random order walls are given out in.
    """

    prm: BuildingParams
    rng: np.random.Generator
    xs: np.ndarray
    ys: np.ndarray
    rooms: list[dict]
    room_id: dict
    segments: list[tuple]
    kinds: list[str] = field(default_factory=list)
    order: list[int] = field(default_factory=list)
    start_room: int = 0
    goal_room: int = 0
    d_only: set = field(default_factory=set)
    openings: dict = field(default_factory=dict)
    walls: list[Wall] = field(default_factory=list)
    boxes: list[Box] = field(default_factory=list)
    gaps: list[dict] = field(default_factory=list)
    keep: _Keepout = field(default_factory=lambda: _Keepout())
    chunks: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    start_xy: np.ndarray | None = None
    goal_xy: np.ndarray | None = None
    oracle_length_m: float | None = None

    @property
    def n_rooms(self) -> int:
        return len(self.rooms)

    def room_point(self, room: int, margin: float = 1.2) -> np.ndarray:
        """A uniform random point of ``room`` at least ``margin`` from its walls."""
        i, j = self.rooms[room]["cell"]
        return np.array(
            [
                self.rng.uniform(self.xs[i] + margin, self.xs[i + 1] - margin),
                self.rng.uniform(self.ys[j] + margin, self.ys[j + 1] - margin),
            ]
        )

    def room_interior(self, room: int, margin: float) -> tuple[float, float, float, float]:
        i, j = self.rooms[room]["cell"]
        xs, ys = self.xs, self.ys
        return (xs[i] + margin, ys[j] + margin, xs[i + 1] - margin, ys[j + 1] - margin)

    def wall_piece(self, axis, fixed, a, b, height=None, tag="wall", color=COLORS["wall"]):
        """A straight wall along ``axis`` at ``fixed`` from ``a`` to ``b`` (none if shorter
        than 5 cm)."""
        if b - a < 0.05:
            return
        pts = (
            [[_r(a), _r(fixed)], [_r(b), _r(fixed)]]
            if axis == "x"
            else ([[_r(fixed), _r(a)], [_r(fixed), _r(b)]])
        )
        height = self.prm.wall_height if height is None else height
        self.walls.append(
            Wall(points=[tuple(p) for p in pts], thickness=self.prm.wall_thickness,
                 height=_r(height), color=color, tag=tag)
        )


def _check_params(seed, params: dict) -> BuildingParams:
    unknown = [k for k in params if k not in BuildingParams.__dataclass_fields__]
    if unknown:
        raise UserInputError(
            f"generator: unknown parameter {unknown[0]!r}; expected one of "
            f"{', '.join(BuildingParams.__dataclass_fields__)}"
        )
    prm = BuildingParams(**params)
    if not is_int(seed) or seed < 0:
        raise UserInputError(f"seed: expected an integer >= 0 (got {seed!r})")
    return prm


def _stage_rooms(prm: BuildingParams, rng: np.random.Generator) -> _Build:
    """Stage 1, rooms: the grid of rooms and the interior wall between each adjacent pair."""
    sx, sy = prm.extent
    cols, rows = prm.rooms
    xs = np.linspace(0.0, sx, cols + 1)
    ys = np.linspace(0.0, sy, rows + 1)
    room_id = {(i, j): j * cols + i for j in range(rows) for i in range(cols)}
    rooms = [
        {
            "index": room_id[(i, j)],
            "cell": [i, j],
            "bounds": [_r(xs[i]), _r(ys[j]), _r(xs[i + 1]), _r(ys[j + 1])],
        }
        for j in range(rows)
        for i in range(cols)
    ]
    segments = []
    for j in range(rows):
        for i in range(cols - 1):  # vertical wall at x = xs[i+1], runs along y
            segments.append(
                (room_id[(i, j)], room_id[(i + 1, j)], "y", xs[i + 1], ys[j], ys[j + 1])
            )
    for j in range(rows - 1):
        for i in range(cols):  # horizontal wall at y = ys[j+1], runs along x
            segments.append(
                (room_id[(i, j)], room_id[(i, j + 1)], "x", ys[j + 1], xs[i], xs[i + 1])
            )
    return _Build(prm, rng, xs, ys, rooms, room_id, segments, kinds=["solid"] * len(segments))


def _stage_openings(b: _Build) -> None:
    """Stage 2, doorways and gaps (which wall gets which opening): the start and goal rooms,
    the d-only rooms, a random spanning tree of doorways through the ordinary rooms, then
    d-gaps, narrow gaps and collapsed walls in the order of the module docstring."""
    prm, rng, kinds, segments = b.prm, b.rng, b.kinds, b.segments
    cols, rows = prm.rooms
    b.start_room = b.room_id[(0, int(rng.integers(rows)))]
    b.goal_room = b.room_id[(cols - 1, int(rng.integers(rows)))]
    candidates = [r for r in range(b.n_rooms) if r != b.start_room]
    n_donly = min(prm.d_only_rooms, max(len(candidates) - 1, 0))
    d_only = set(rng.choice(candidates, size=n_donly, replace=False).tolist()) if n_donly else set()
    b.d_only = d_only
    parent = list(range(b.n_rooms))  # spanning tree of the ordinary rooms (random Kruskal)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    order = b.order = rng.permutation(len(segments)).tolist()
    for s in order:
        ra, rb = segments[s][0], segments[s][1]
        if ra in d_only or rb in d_only:
            continue
        ra, rb = find(ra), find(rb)
        if ra != rb:
            parent[ra] = rb
            kinds[s] = "doorway"
    n_d = 0
    for room in sorted(d_only):  # each d-only room: one d-gap to an ordinary neighbour
        options = [
            s
            for s in order
            if kinds[s] == "solid"
            and room in segments[s][:2]
            and (set(segments[s][:2]) - {room}).isdisjoint(d_only)
        ]
        if options:
            kinds[options[0]] = "d_gap"
            n_d += 1
    n_d = _give_out(b, n_d, prm.n_d_gaps, "d_gap", ordinary_only=True)  # short cuts
    n_narrow = _give_out(b, 0, prm.n_narrow_gaps, "narrow")
    n_d = _give_out(b, n_d, prm.n_d_gaps, "d_gap")  # second entrances to d-only rooms
    # what was asked for and what the interior walls had room for
    b.openings = {"d_gap": [n_d, int(prm.n_d_gaps)],
                  "narrow": [n_narrow, int(prm.n_narrow_gaps)]}
    solid_left = [s for s in order if kinds[s] == "solid"]
    for s in solid_left[: prm.n_collapsed_walls]:
        kinds[s] = "collapsed"


def _give_out(b: _Build, placed: int, wanted: int, kind: str, ordinary_only=False) -> int:
    """Turn solid walls, in ``b.order``, into ``kind`` until ``placed`` reaches ``wanted``
    (``ordinary_only``: only walls between two rooms that are not d-only). Returns placed."""
    for s in b.order:
        if placed >= wanted:
            break
        ra, rb = b.segments[s][0], b.segments[s][1]
        if b.kinds[s] == "solid" and not (
            ordinary_only and (ra in b.d_only or rb in b.d_only)
        ):
            b.kinds[s] = kind
            placed += 1
    return placed


def _stage_walls(b: _Build) -> None:
    """Stage 2b, the walls themselves: each interior wall with its opening cut at a random
    place (gaps recorded and kept clear of rubble) or its broken section and debris."""
    prm, t = b.prm, b.prm.wall_thickness
    sx, sy = prm.extent
    ranges = {
        "doorway": prm.doorway_range(),
        "d_gap": prm.d_gap_range(),
        "narrow": prm.narrow_range(),
    }
    for (ra, rb, axis, fixed, lo, hi), kind in zip(b.segments, b.kinds, strict=True):
        # walls meet the boundary or other walls: keep segment ends flush
        # at junctions, walls running along y go through and walls along x stop at them
        inner = t / 2 if axis == "x" else -t / 2
        lo_w = lo + (t if lo <= 1e-9 else inner)
        hi_w = hi - (t if hi >= (sx if axis == "x" else sy) - 1e-9 else inner)
        if kind in ranges:
            _cut_gap(b, (ra, rb, axis, fixed), lo_w, hi_w, kind, ranges[kind])
        elif kind == "collapsed":
            _break_wall(b, axis, fixed, lo_w, hi_w)
        else:
            b.wall_piece(axis, fixed, lo_w, hi_w)


def _cut_gap(b: _Build, wall: tuple, lo_w: float, hi_w: float, kind: str, width_range) -> None:
    """A wall from ``lo_w`` to ``hi_w`` with an opening of ``kind`` and random width."""
    ra, rb, axis, fixed = wall
    width = _r(b.rng.uniform(*width_range))
    margin = 0.5 + width / 2
    centre = _r(b.rng.uniform(lo_w + margin, hi_w - margin))
    b.wall_piece(axis, fixed, lo_w, centre - width / 2)
    b.wall_piece(axis, fixed, centre + width / 2, hi_w)
    cxy = [centre, _r(fixed)] if axis == "x" else [_r(fixed), centre]
    b.gaps.append(
        {
            "kind": kind,
            "center": cxy,
            "width_m": _r(width),
            "wall_axis": axis,
            "rooms": [int(ra), int(rb)],
            "fits": b.prm.fits(width),
        }
    )
    along, across = width / 2 + 0.4, 1.6
    if axis == "x":
        b.keep.add(centre - along, fixed - across, centre + along, fixed + across)
    else:
        b.keep.add(fixed - across, centre - along, fixed + across, centre + along)


def _break_wall(b: _Build, axis: str, fixed: float, lo_w: float, hi_w: float) -> None:
    """A wall with a broken section: a low, jagged stub of random heights and debris."""
    rng = b.rng
    length = rng.uniform(1.0, min(2.2, hi_w - lo_w - 1.0))
    a = rng.uniform(lo_w + 0.5, hi_w - 0.5 - length)
    b.wall_piece(axis, fixed, lo_w, a)
    b.wall_piece(axis, fixed, a + length, hi_w)
    n_pieces = int(rng.integers(3, 6))
    edges_ = np.linspace(a, a + length, n_pieces + 1)
    for e0, e1 in zip(edges_[:-1], edges_[1:], strict=True):
        b.wall_piece(axis, fixed, e0, e1, height=rng.uniform(0.15, 0.6), tag="broken_wall",
                     color=COLORS["broken_wall"])
    for _ in range(int(rng.integers(2, 5))):  # debris next to the break
        u = rng.uniform(a, a + length)
        off = rng.choice([-1.0, 1.0]) * rng.uniform(0.25, 0.7)
        xy = (u, fixed + off) if axis == "x" else (fixed + off, u)
        b.chunks.append(concrete_chunk(rng, xy, rng.uniform(0.2, 0.45)))


def _stage_start_goal(b: _Build) -> None:
    """Stage 3, start and goal: a spot in the start and in the goal room (or, for
    ``start_goal="across_d_gap"``, facing each other through a d-gap, the paper's Fig. 9),
    each kept clear of rubble by a 2 x 2 m square."""
    prm, rng = b.prm, b.rng
    start_xy = np.round(b.room_point(b.start_room), 3)
    goal_xy = np.round(b.room_point(b.goal_room), 3)
    d_gaps = [g for g in b.gaps if g["kind"] == "d_gap"]
    if prm.start_goal == "across_d_gap" and d_gaps:
        # Fig. 9: the straight line from start to goal runs through a gap only "d" fits.
        gap = d_gaps[int(rng.integers(len(d_gaps)))]
        normal = np.array([1.0, 0.0]) if gap["wall_axis"] == "y" else np.array([0.0, 1.0])
        centre = np.array(gap["center"], dtype=float)
        ends = []
        for room, sign in zip(gap["rooms"], (-1.0, 1.0), strict=True):
            x0, y0, x1, y1 = b.rooms[room]["bounds"]
            lo, hi = np.array([x0 + 0.8, y0 + 0.8]), np.array([x1 - 0.8, y1 - 0.8])
            ends.append(np.clip(centre + sign * prm.start_goal_distance_m * normal, lo, hi))
        start_xy, goal_xy = (np.round(e, 3) for e in ends)
    for xy in (start_xy, goal_xy):
        b.keep.add(xy[0] - KEEP_CLEAR_M, xy[1] - KEEP_CLEAR_M, xy[0] + KEEP_CLEAR_M,
                   xy[1] + KEEP_CLEAR_M)
    b.start_xy, b.goal_xy = start_xy, goal_xy


def _stage_slabs(b: _Build) -> None:
    """Stage 4, slabs: every other one leaning against a wall of a random room, the others
    flat on four posts leaving a low overhang."""
    rng, t = b.rng, b.prm.wall_thickness
    for k in range(b.prm.n_slabs):
        room = int(rng.integers(b.n_rooms))
        interior = b.room_interior(room, t / 2)
        length, width, thick = rng.uniform(1.6, 2.4), rng.uniform(0.9, 1.4), 0.12
        if k % 2 == 0:
            _leaning_slab(b, interior, length, width, thick)
        else:
            _slab_on_posts(b, interior, length, width, thick)


def _leaning_slab(b: _Build, interior, length: float, width: float, thick: float) -> None:
    """A slab with its foot on the floor and its top on a wall of the room ``interior``."""
    rng = b.rng
    x0, y0, x1, y1 = interior
    side = int(rng.integers(4))
    top_h = rng.uniform(0.9, 1.4)
    run = math.sqrt(max(length**2 - top_h**2, 0.25))
    pitch = math.degrees(math.atan2(top_h, run))
    u = rng.uniform(0.3, 0.7)
    # the slab's long axis points away from the wall; yaw gives that direction
    if side == 0:
        wall_xy, yaw = (x0 + u * (x1 - x0), y0), 90.0
    elif side == 1:
        wall_xy, yaw = (x0 + u * (x1 - x0), y1), -90.0
    elif side == 2:
        wall_xy, yaw = (x0, y0 + u * (y1 - y0)), 0.0
    else:
        wall_xy, yaw = (x1, y0 + u * (y1 - y0)), 180.0
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    cx, cy = wall_xy[0] + c * run / 2, wall_xy[1] + s * run / 2
    # pitch the far (foot) end down: about the slab's y axis
    b.boxes.append(
        Box((_r(cx), _r(cy), _r(top_h / 2)), (_r(length), _r(width), thick), yaw_deg=_r(yaw),
            pitch_deg=_r(pitch), color=COLORS["slab"], tag="slab")
    )


def _slab_on_posts(b: _Build, interior, length: float, width: float, thick: float) -> None:
    """A flat slab on four posts, its underside 0.5 to 0.7 m up, in the room ``interior``."""
    rng = b.rng
    x0, y0, x1, y1 = interior
    under = rng.uniform(0.5, 0.7)
    cx, cy = rng.uniform(x0 + 1.4, x1 - 1.4), rng.uniform(y0 + 1.4, y1 - 1.4)
    yaw = rng.uniform(-90, 90)
    b.boxes.append(
        Box((_r(cx), _r(cy), _r(under + thick / 2)), (_r(length), _r(width), thick),
            yaw_deg=_r(yaw), color=COLORS["slab"], tag="overhang_slab")
    )
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    for fx, fy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        lx, ly = fx * (length / 2 - 0.15), fy * (width / 2 - 0.15)
        px, py = cx + c * lx - s * ly, cy + s * lx + c * ly
        b.boxes.append(
            Box((_r(px), _r(py), _r(under / 2)), (0.2, 0.2, _r(under)), yaw_deg=_r(yaw),
                color=COLORS["post"], tag="post")
        )


def _stage_rubble(b: _Build) -> None:
    """Stage 5, rubble: pieces scattered normally round a field centre per room, inside the
    shell and clear of the openings, start and goal."""
    prm, rng, t = b.prm, b.rng, b.prm.wall_thickness
    sx, sy = prm.extent
    n_pieces = int(round(prm.rubble_density * sx * sy))
    n_fields = max(1, b.n_rooms)
    field_centres = [b.room_point(r, 1.0) for r in rng.permutation(b.n_rooms)[:n_fields]]
    placed = 0
    tries = 0
    while placed < n_pieces and tries < 20 * n_pieces + 20:
        tries += 1
        fc = field_centres[tries % len(field_centres)]
        xy = fc + rng.normal(0.0, 0.8, size=2)
        if not (t + 0.3 < xy[0] < sx - t - 0.3 and t + 0.3 < xy[1] < sy - t - 0.3):
            continue
        if _rubble_piece(b, xy):
            placed += 1


def _rubble_piece(b: _Build, xy: np.ndarray) -> bool:
    """One random piece of rubble at ``xy``: False (nothing added) when it would reach into
    a kept-clear area."""
    rng = b.rng
    kind = rng.choice(["cinder_block", "lumber", "concrete"], p=[0.35, 0.3, 0.35])
    yaw = rng.uniform(-180, 180)
    if kind == "concrete":
        v, f = concrete_chunk(rng, xy, rng.uniform(0.15, 0.5))
        if b.keep.hits(v[:, :2]):
            return False
        b.chunks.append((v, f))
        return True
    if kind == "cinder_block":
        size = (0.41, 0.2, 0.2) if rng.random() < 0.7 else (0.2, 0.2, 0.41)
        roll = 0.0
    else:
        size = (rng.uniform(0.61, 2.44), 0.1, 0.05)
        roll = 90.0 if rng.random() < 0.3 else 0.0
    box = Box((0.0, 0.0, 0.0), tuple(_r(s) for s in size), yaw_deg=_r(yaw), roll_deg=roll,
              color=COLORS[kind], tag=str(kind))
    corners = geo.box_vertices((0, 0, 0), box.size, box.rotation)
    z = -corners[:, 2].min()
    box.center = (_r(xy[0]), _r(xy[1]), _r(z))
    if b.keep.hits(corners[:, :2] + xy):
        return False
    b.boxes.append(box)
    return True


def _assemble(b: _Build, seed: int) -> Scene:
    """The scene of the building: shell, walls, boxes and the rubble chunks as one mesh."""
    prm = b.prm
    scene = Scene(
        name=prm.name or f"collapsed-building-{int(seed)}",
        size=tuple(prm.extent),
        boundary=Boundary(height=prm.boundary_height, thickness=prm.wall_thickness),
        walls=b.walls,
        boxes=b.boxes,
        description=f"collapsed building, seed {int(seed)} (amoeba-bullet scene generate)",
    )
    if b.chunks:
        import trimesh

        chunks = b.chunks
        offs = np.cumsum([0] + [len(v) for v, _ in chunks[:-1]])
        mesh = trimesh.Trimesh(
            np.concatenate([v for v, _ in chunks]),
            np.concatenate([f + o for (_, f), o in zip(chunks, offs, strict=True)]),
            process=False,
        )
        scene.meshes.append(
            MeshItem("rubble.obj", color=COLORS["concrete"], tag="concrete", mesh=mesh,
                     obstacles="hull")
        )
        scene.meshes[0].chunks = chunks
    return scene


ORACLE_RESOLUTION_M = 0.1
"""Grid of the generator's oracle check, m (the simulation's oracle uses the same)."""


class _OracleCheck:
    """The lattice oracle on the building's map, for the robot of the URDF in the shapes
    that turn on the spot, keeping d_s: ``ok(start, goal)`` when the shape-shifting robot
    reaches the goal from the start pose in T, ``alone(start, goal)`` the shapes that reach
    it on their own."""

    def __init__(self, scene: Scene, safe_distance_m: float) -> None:
        from amoeba_bullet.configurations import (
            TURNS_IN_PLACE,
            default_catalogue,
            planner_catalogue,
        )
        from planner.oracle import Oracle

        grid, origin, res = scene.occupancy_grid(ORACLE_RESOLUTION_M, DEFAULT_Z_BAND)
        names = tuple(n for n in default_catalogue().names if n in TURNS_IN_PLACE)
        self.oracle = Oracle(grid, origin, res, planner_catalogue(names=names),
                             safe_distance_m)
        self.length_m: float | None = None

    def ok(self, start_xy, goal_xy) -> bool:
        path = self.oracle.plan((float(start_xy[0]), float(start_xy[1]), 0.0), goal_xy, "T")
        self.length_m = None if path is None else round(float(path.length_m), 4)
        return path is not None

    def alone(self, start_xy, goal_xy) -> list[str]:
        return [n for n in ("T", "d") if self.oracle.plan(
            (float(start_xy[0]), float(start_xy[1]), 0.0), goal_xy, n, [n]) is not None]


def _stage_checks(b: _Build, scene: Scene, seed: int) -> tuple[list[str], np.ndarray]:
    """Stage 6, checks: a start T can stand at and a goal some configuration reaches on the
    body-band grid, their keep-clear squares apart (``KEEP_CLEAR_M``), then
    (``oracle_check``) confirmed by the lattice oracle with the robot's motion model; the
    goal is moved within its room, then to any room, and the start within its room, until
    both hold. Each gap's ``fits_on_grid``. Sets the scene's
    start and goal; returns (reachable_by, grid)."""
    prm, rng = b.prm, b.rng
    res = prm.grid_resolution_m
    grid, _, _ = scene.occupancy_grid(res, DEFAULT_Z_BAND)

    def cell(xy):
        return (int(xy[1] / res), int(xy[0] / res))

    free = {
        name: ~dilate(grid, (fp[1] / 2) / res)
        for name, fp in (("T", prm.footprint_T_m), ("d", prm.footprint_d_m))
    }
    oracle = _OracleCheck(scene, prm.safe_distance_m) if prm.oracle_check else None
    start_xy, goal_xy = b.start_xy, b.goal_xy
    reach = {name: flood_fill(free[name], cell(start_xy)) for name in free}
    reachable_by: list[str] = []
    for attempt in range(60):
        j, i = cell(goal_xy)
        reachable_by = [n for n in ("T", "d") if reach[n][j, i]]
        apart = float(np.max(np.abs(np.subtract(goal_xy, start_xy)))) >= 2 * KEEP_CLEAR_M
        if apart and reachable_by and reach["T"][cell(start_xy)] and (
                oracle is None or oracle.ok(start_xy, goal_xy)):
            break
        # move the goal (later attempts: any room), then the start if T cannot stand there
        room = b.goal_room if attempt < 20 else int(rng.integers(b.n_rooms))
        goal_xy = np.round(b.room_point(room, 0.8), 3)
        if not reach["T"][cell(start_xy)] or (oracle is not None and attempt % 5 == 4):
            # the start moves within its room, and in the last tries to any room
            start_room = b.start_room if attempt < 40 else int(rng.integers(b.n_rooms))
            start_xy = np.round(b.room_point(start_room, 0.8), 3)
            reach = {name: flood_fill(free[name], cell(start_xy)) for name in free}
    else:
        how = ("the lattice oracle (the robot's turning and reconfiguration room, d_s kept) "
               "joins" if oracle is not None else "some configuration reaches on the grid")
        raise RuntimeError(f"seed {seed}: found no start/goal pair that {how} in 60 tries; "
                           "try another seed, larger rooms, or oracle_check=False "
                           "(--no-oracle-check)")
    if oracle is not None:
        reachable_by = [*oracle.alone(start_xy, goal_xy), "any"]
        b.oracle_length_m = oracle.length_m
    scene.start = Pose2D((float(start_xy[0]), float(start_xy[1])), 0.0)
    scene.goal = Pose2D((float(goal_xy[0]), float(goal_xy[1])), 0.0)
    for gap in b.gaps:  # check the declared fits on the grid: a free cell at the gap centre
        j, i = cell(gap["center"])
        gap["fits_on_grid"] = [n for n in ("T", "d") if free[n][j, i]]
    return reachable_by, grid


def generate_building(seed: int, **params) -> tuple[Scene, BuildingMetadata]:
    """Generate a collapsed building from ``seed`` and :class:`BuildingParams` fields.

    The stages, in the order they draw from the seeded generator: rooms, doorways and gaps
    (which wall gets which opening, then the walls with their openings cut), start and
    goal, slabs, rubble, checks (reachability on the body-band grid).

    Returns ``(scene, metadata)``; the scene's rubble chunks are an in-memory mesh item
    (``file="rubble.obj"``) that :func:`write_building` writes. Raises UserInputError on bad
    parameters, RuntimeError if no reachable start/goal pair is found.
    """
    prm = _check_params(seed, params)
    b = _stage_rooms(prm, np.random.default_rng(int(seed)))
    _stage_openings(b)
    _stage_walls(b)
    _stage_start_goal(b)
    _stage_slabs(b)
    _stage_rubble(b)
    scene = _assemble(b, seed)
    reachable_by, grid = _stage_checks(b, scene, seed)
    meta = BuildingMetadata(
        seed=int(seed),
        params=_jsonable(asdict(prm)),
        start=scene.start.to_dict(),
        goal=scene.goal.to_dict(),
        gaps=b.gaps,
        reachable_by=reachable_by,
        rooms=b.rooms,
        thresholds={
            "d_gap_m": [_r(v) for v in prm.d_gap_range()],
            "narrow_m": [_r(v) for v in prm.narrow_range()],
            "doorway_m": [_r(v) for v in prm.doorway_range()],
        },
        grid_resolution_m=prm.grid_resolution_m,
        grid=grid,
    )
    meta.d_only_rooms = sorted(int(r) for r in b.d_only)
    meta.openings = b.openings
    meta.oracle_length_m = b.oracle_length_m
    return scene, meta


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float):
        return _r(value)
    return value


def write_building(scene: Scene, meta: BuildingMetadata, out_dir, png: bool = True) -> dict:
    """Write ``<name>.yaml``, ``rubble.obj``, ``metadata.json``, ``occupancy.npy`` and a
    top-down ``topdown.png`` into ``out_dir``. Returns {kind: path}. Byte-deterministic."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    for item in scene.meshes:
        chunks = getattr(item, "chunks", None)
        if chunks is not None:
            write_obj(out / item.file, chunks)
            item.base_dir = out.resolve()
            files["mesh"] = out / item.file
    files["scene"] = scene.save(out / f"{scene.name}.yaml")
    md = meta.to_json_dict()
    md["d_only_rooms"] = getattr(meta, "d_only_rooms", [])
    (out / "metadata.json").write_text(json.dumps(md, indent=1, sort_keys=True) + "\n")
    files["metadata"] = out / "metadata.json"
    np.save(out / "occupancy.npy", meta.grid)
    files["grid"] = out / "occupancy.npy"
    if png:
        from amoeba_bullet.scene.topdown import save_topdown_png

        files["png"] = save_topdown_png(
            scene, out / "topdown.png", meta=md, grid=meta.grid, resolution_m=meta.grid_resolution_m
        )
    return files


# ------------------------------------------------------------------------------ scene files
def generator_keys() -> tuple[str, ...]:
    """The keys a scene file's ``generator:`` mapping may have."""
    return ("kind", "seed", *BuildingParams.__dataclass_fields__.keys())


def _check_value(key: str, value: Any) -> None:
    """Check the type of generator parameter ``key`` against its default in
    :class:`BuildingParams` (the generator checks ranges)."""
    if key not in BuildingParams.__dataclass_fields__:
        return  # the generator reports unknown parameters
    default = BuildingParams.__dataclass_fields__[key].default
    where = f"generator.{key}"

    def integer(v: Any) -> bool:
        return is_int(v)

    if isinstance(default, tuple):
        if all(integer(v) for v in default):
            if not (
                isinstance(value, (list, tuple))
                and len(value) == len(default)
                and all(integer(v) for v in value)
            ):
                raise _fail(where, f"a list of {len(default)} integers", value)
        else:
            _vector(value, where, len(default))
    elif isinstance(default, str):
        _text(value, where)
    elif integer(default):
        if not integer(value):
            raise _fail(where, "an integer", value)
    elif isinstance(default, float):
        _number(value, where)


def expand_scene_generator(scene: Scene, spec: Any) -> None:
    """Check a scene file's ``generator:`` mapping ``spec`` and add its building to
    ``scene`` (``scene.generated``; start, goal and boundary where the file gives none).
    UserInputError names the key, e.g. ``generator.rooms``."""
    scene.generator = dict(_mapping(spec, "generator", generator_keys(), ("seed",)))
    params = dict(scene.generator)
    kind = params.pop("kind", "collapsed_building")
    if kind != "collapsed_building":
        raise _fail("generator.kind", "'collapsed_building'", kind)
    seed = params.pop("seed")
    if not is_int(seed) or seed < 0:
        raise _fail("generator.seed", "an integer >= 0", seed)
    for key, value in params.items():
        _check_value(key, value)
    params.setdefault("extent", list(scene.size))
    try:
        generated, _ = generate_building(seed, **params)
    except UserInputError as exc:  # named by its parameter: "rooms: expected ..."
        key, _, rest = str(exc).partition(": ")
        named = key in generator_keys() and rest
        raise UserInputError(f"generator.{exc}" if named else f"generator: {exc}") from exc
    except (TypeError, ValueError) as exc:
        raise UserInputError(f"generator: bad parameter: {exc}") from exc
    scene.generated = generated
    if scene.start is None:
        scene.start = generated.start
    if scene.goal is None:
        scene.goal = generated.goal
    if scene.boundary is None:
        scene.boundary = generated.boundary


GENERATORS["collapsed_building"] = expand_scene_generator
