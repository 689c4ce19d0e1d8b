"""One run of one planner in one scene: Scene -> World -> Scanner -> Observation -> Planner
-> Decision -> Robot -> physics -> trajectory record -> result.

:class:`Simulation` assembles the parts: it loads the scene, builds the planner (a built-in
name, ``module:Class``, ``path/to/file.py:Class``, a class or an object with ``reset`` and
``decide``) and the engine (``bullet``: PyBullet physics, ``planar``: the kinematic 2-D world;
:mod:`amoeba_bullet.engines`), and hands them to the one loop, :class:`planner.episode.Episode`.
:meth:`Simulation.step` is one cycle (a :class:`StepRecord` a notebook can print or plot);
:meth:`Simulation.run` runs to the end and returns the fields of ``result.json``.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
from pathlib import Path

import numpy as np

from amoeba_bullet.configurations import (
    TURNS_IN_PLACE,
    Hashed,
    default_catalogue,
    planner_catalogue,
)
from amoeba_bullet.engines import ENGINES, BulletContext, make_engine
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.planner_spec import build_planner
from planner.checks import is_int, is_number
from planner.episode import STUCK_DECISIONS, Episode, StepRecord, StopRules

NOISE_SEED_OFFSET = 7919
"""The scanner noise Generator is seeded with the run's seed plus this prime, so that the
noise and the planner's own draws (seeded with the seed itself) are independent streams."""

ORACLE_RESOLUTION_M = 0.1
"""Cell size of the occupancy grid the oracle plans on, m."""

SAFE_DISTANCE_RESOLUTION_M = 0.05
"""Cell size of the grid of the oracle that keeps d_s to every obstacle (``oracle_length``'s
``at_safe_distance``), m: at the oracle's 0.1 m the whole cell of margin it adds to each
side would close gaps the robot passes."""

ORACLE_CACHE_SIZE = 64
"""Oracle lengths kept per process (batch workers run one scene with many seeds)."""

ORACLE_MAPS_KEPT = 2
"""Oracles (with their free masks, tens of MB each) kept per process."""


def load_scene(scene) -> object:
    """A :class:`~amoeba_bullet.scene.Scene` from a Scene, a file path or a preset name."""
    from amoeba_bullet.scene import Scene, resolve_scene

    if isinstance(scene, Scene):
        scene.validate()  # a Scene built in code gets the checks a loaded file gets
        return scene
    if not isinstance(scene, str | os.PathLike):
        raise UserInputError(f"scene: expected a Scene, a scene file or a preset name, got "
                             f"{type(scene).__name__}")
    return Scene.load(resolve_scene(str(scene)))


def check_run_settings(seed, noise_std_m, max_time_s, max_decisions,
                       stuck_decisions=1) -> None:
    """Raise :class:`UserInputError` naming the first unusable setting of a run (the
    command-line option in brackets): ``seed`` an integer >= 0 (numpy seeds), ``noise_std_m``
    a finite standard deviation >= 0 m, ``max_time_s`` a finite time > 0 s, ``max_decisions``
    and ``stuck_decisions`` integers >= 1. Both engines check the same way."""
    if not is_int(seed) or seed < 0:
        raise UserInputError(f"seed (--seed) {seed!r}: expected an integer >= 0")
    if not is_number(noise_std_m) or noise_std_m < 0:
        raise UserInputError(f"noise_std_m (--noise) {noise_std_m!r}: expected a scanner "
                             "range noise standard deviation >= 0 m")
    if not is_number(max_time_s) or max_time_s <= 0:
        raise UserInputError(f"max_time_s (--max-time) {max_time_s!r}: expected a simulated "
                             "time budget > 0 s")
    if not is_int(max_decisions) or max_decisions < 1:
        raise UserInputError(f"max_decisions (--max-decisions) {max_decisions!r}: expected "
                             "an integer >= 1")
    if not is_int(stuck_decisions) or stuck_decisions < 1:
        raise UserInputError(f"stuck_decisions {stuck_decisions!r}: expected an integer >= 1")


@functools.lru_cache(maxsize=ORACLE_MAPS_KEPT)
def _oracle_for(scene, fp_catalogue, safe_distance_m: float, at_safe_distance: bool = False):
    """The oracle of a scene's map (keyed by the map's digest: scenes of the same name may
    differ, as generated buildings do); its free masks are shared by every plan on it.
    ``at_safe_distance``: on the finer grid, every footprint, turn and sweep keeping d_s to
    the cells' squares, so to the obstacles in them."""
    from planner.oracle import Oracle

    if at_safe_distance:
        grid, origin, res = scene.value.occupancy_grid(SAFE_DISTANCE_RESOLUTION_M)
        return Oracle(grid, origin, res, fp_catalogue.value, safe_distance_m,
                      margin_m=safe_distance_m, lattice_m=ORACLE_RESOLUTION_M)
    grid, origin, res = scene.value.occupancy_grid(ORACLE_RESOLUTION_M)
    return Oracle(grid, origin, res, fp_catalogue.value, safe_distance_m)


#: The modules whose code decides an oracle length (a change to any makes new cache entries).
ORACLE_CODE = ("planner.oracle", "planner.lattice", "planner.footprint", "planner.geometry")


@functools.lru_cache(maxsize=ORACLE_CACHE_SIZE)
def _oracle_length(scene, fp_catalogue, safe_distance_m: float, start_pose, goal_xy,
                   start_shape: str, only_start_shape: bool, at_safe_distance: bool = False
                   ) -> float | None:
    """The oracle's path length from the start pose in ``start_shape`` (with every shape,
    or in that shape alone; ``at_safe_distance``: the oracle keeping d_s), None when no
    path exists; kept in the file cache (:mod:`amoeba_bullet.disk_cache`) by the map, the
    catalogue and the oracle's code, so batch workers and later runs do not plan it
    again."""
    from amoeba_bullet.disk_cache import cached

    def compute():
        oracle = _oracle_for(scene, fp_catalogue, safe_distance_m, at_safe_distance)
        shapes = [start_shape] if only_start_shape else None
        path = oracle.plan(start_pose, goal_xy, start_shape, shapes)
        return None if path is None else round(float(path.length_m), 4)

    grid, origin, res = scene.value.occupancy_grid(ORACLE_RESOLUTION_M)
    inputs = {"map": scene.key, "origin": [float(v) for v in origin], "resolution": float(res),
              "catalogue": _catalogue_content(fp_catalogue.value),
              "safe_distance_m": float(safe_distance_m),
              "start": [float(v) for v in start_pose], "goal": [float(v) for v in goal_xy],
              "start_shape": start_shape, "only_start_shape": bool(only_start_shape)}
    if at_safe_distance:  # a key of its own (the lengths cached before keep theirs)
        inputs.update(at_safe_distance=True, fine_resolution=SAFE_DISTANCE_RESOLUTION_M)
    return cached("oracle-length", inputs, ORACLE_CODE, compute)


def _catalogue_content(fp_catalogue) -> dict:
    """Every number of a planner footprint catalogue the oracle plans with."""
    def row(fp):
        return [fp.name, fp.code, fp.length_m, fp.width_m, list(fp.offset_m)]

    return {"shapes": [row(fp_catalogue[n]) for n in fp_catalogue],
            "sweeps": sorted(row(fp) for fp in fp_catalogue.sweeps.values()),
            "travelling": fp_catalogue.travelling, "narrow": fp_catalogue.narrow}


class Simulation:
    """One run of one planner in one scene.

    Args:
        scene: a Scene, a scene file path or a preset name.
        planner: a built-in planner name (``planner.PLANNER_NAMES``), ``package.module:Class``
            or ``path/to/file.py:Class``, a planner class, or a planner object (anything
            with ``reset(start_pose, goal_xy, configuration)`` and ``decide(observation)``).
            A class is built as ``Class(catalogue, params, seed)``.
        seed: seeds the planner's Generator and the scanner noise.
        engine: ``bullet`` or ``planar``.
        configuration: the shape to start in (default T; the fixed planner's shape).
        params: planner parameters (field names or the paper's symbols).
        max_time_s: simulated time budget; max_decisions: decision budget.
        stuck_decisions: decisions without 1 cm of progress before giving up ("stuck").
        noise_std_m: scanner range noise (m).
        gui: open the PyBullet window (falls back to headless without a display).
        record_points: keep every scan's world points (for point-cloud export).
        context: a :class:`BulletContext` to reuse (batch workers load a scene once and
            reset it with a saved state for every run); made anew when not given.
    """

    def __init__(self, scene, planner="shape-shifting", seed: int = 0, engine: str = "bullet",
                 configuration: str | None = None, params: dict | None = None,
                 max_time_s: float = 900.0, max_decisions: int = 600,
                 stuck_decisions: int = STUCK_DECISIONS, noise_std_m: float = 0.0,
                 gui: bool = False, record_points: bool = False,
                 context: BulletContext | None = None) -> None:
        from planner.params import PlannerParams

        if engine not in ENGINES:
            raise UserInputError(f"unknown engine {engine!r}; valid engines are "
                                 f"{', '.join(ENGINES)}")
        check_run_settings(seed, noise_std_m, max_time_s, max_decisions, stuck_decisions)
        self.scene = load_scene(scene)
        if self.scene.start is None or self.scene.goal is None:
            raise UserInputError(f"scene {self.scene.name!r} has no start or no goal")
        self.catalogue = default_catalogue()
        cfg = configuration or "T"
        if cfg not in self.catalogue.names:
            raise UserInputError(f"unknown configuration {cfg!r}; valid names are "
                                 f"{', '.join(self.catalogue.names)}")
        # The planner may choose among the shapes that turn on the spot in physics (and the
        # start shape); both engines offer it the same catalogue.
        self.shapes = tuple(n for n in self.catalogue.names if n in TURNS_IN_PLACE or n == cfg)
        try:
            self.params = PlannerParams.from_mapping(params or {})
            self.params.validate()
        except ValueError as exc:
            raise UserInputError(f"--param: {exc}") from None
        self.fp_catalogue = planner_catalogue(self.catalogue, self.shapes,
                                              self.params.travelling_configuration or "T")
        self.seed, self.engine_name = int(seed), engine
        self.start = (*self.scene.start.xy, math.radians(self.scene.start.yaw_deg))
        self.goal = tuple(self.scene.goal.xy)
        self.configuration0 = cfg
        self._check_start(cfg)
        self.planner, self.planner_name = build_planner(
            planner, self.fp_catalogue, self.params, self.seed, cfg,
            lambda: self.scene.occupancy_grid(ORACLE_RESOLUTION_M))
        self.engine = make_engine(
            engine, scene=self.scene, configuration=cfg, catalogue=self.catalogue,
            fp_catalogue=self.fp_catalogue, planar_world=self._planar_world, start=self.start,
            noise_std_m=float(noise_std_m), sweep_tolerance_m=self.params.sweep_tolerance_m,
            gui=gui, record_points=record_points, context=context)
        rules = StopRules(goal_tolerance_m=self.params.goal_tolerance_m,
                          max_decisions=int(max_decisions), max_time_s=float(max_time_s),
                          stuck_decisions=int(stuck_decisions))
        self.episode = Episode(
            self.engine, self.planner, self.start, self.goal, cfg, rules,
            noise_rng=np.random.default_rng(self.seed + NOISE_SEED_OFFSET),
            labels={"planner": self.planner_name, "engine": engine, "seed": self.seed,
                    "scene": self.scene.name, "params": self.params.to_dict()})

    def _check_start(self, cfg: str) -> None:
        """Refuse a start pose where the robot's footprint in its start shape overlaps an
        obstacle of the body band (the scene only checks the start point itself)."""
        from planner.planar_world import PlanarWorld

        sx, sy = self.scene.size
        self._planar_world = PlanarWorld(self.scene.obstacle_polygons(), (0.0, 0.0, sx, sy))
        fp = self.fp_catalogue[cfg]
        clearance = self._planar_world.clearance(self.start[:2], fp, self.start[2])
        if clearance <= 0:
            x, y = self.start[:2]
            raise UserInputError(
                f"scene {self.scene.name!r}: start.xy [{x:g}, {y:g}] (yaw "
                f"{self.scene.start.yaw_deg:g} deg): the robot in {cfg!r} "
                f"({fp.length_m:.2f} x {fp.width_m:.2f} m) overlaps an obstacle there; "
                "expected a start where the whole robot is in free space")

    # -- the loop (the episode's) ----------------------------------------------------------
    def step(self) -> StepRecord:
        """One sense-plan-act cycle; sets :attr:`status` when the run ends."""
        return self.episode.step()

    def done(self) -> bool:
        return self.episode.done()

    def run(self, progress: bool = False) -> dict:
        """Step until the run ends; returns :meth:`result`."""
        bar = None
        if progress:
            from amoeba_bullet.progress import progress_bar

            bar = progress_bar(None, total=self.episode.rules.max_decisions,
                               desc=self.planner_name)
            bar = bar if hasattr(bar, "update") else None

        def tick(rec: StepRecord) -> None:
            bar.update(1)
            bar.set_postfix(d=f"{rec.distance_to_goal_m:.1f}m", s=rec.state[:8])

        self.episode.run(tick if bar is not None else None)
        if bar is not None:
            bar.close()
        return self.result()

    # -- what the loop recorded ------------------------------------------------------------
    status = property(lambda self: self.episode.status)
    configuration = property(lambda self: self.episode.configuration)
    decisions = property(lambda self: self.episode.decisions)
    trajectory = property(lambda self: self.episode.trajectory)
    reconfigurations = property(lambda self: self.episode.reconfigurations)
    robot = property(lambda self: getattr(self.engine, "robot", None))
    world = property(lambda self: getattr(self.engine, "world", None))
    scanner = property(lambda self: getattr(self.engine, "scanner", None))
    handle = property(lambda self: getattr(self.engine, "handle", None))
    points = property(lambda self: getattr(self.engine, "points", []))
    point_times = property(lambda self: getattr(self.engine, "point_times", []))
    sensor_origins = property(lambda self: getattr(self.engine, "sensor_origins", []))

    def current_pose(self) -> tuple[float, float, float]:
        return self.engine.pose()

    def current_time(self) -> float:
        return self.engine.time_s()

    def path_xy(self) -> np.ndarray:
        return self.episode.path_xy()

    def episode_result(self):
        """The run's :class:`planner.episode.EpisodeResult` (arrays included)."""
        res = self.episode.result(self.oracle_length())
        res.oracle_length_in_start_shape_m = self.oracle_length(only_start_shape=True)
        return res

    def result(self) -> dict:
        """The fields of ``result.json``."""
        return self.episode_result().to_dict()

    def oracle_length(self, only_start_shape: bool = False, at_safe_distance: bool = False
                      ) -> float | None:
        """Length of the oracle's shortest executable path from the start pose in the start
        shape, with reconfigurations (or, ``only_start_shape``, in that shape alone), m;
        None when it finds none. Cached per map, start, goal and shapes.

        The oracle keeps d_s less half a 0.1 m cell to the occupied cells' squares, so its
        path may pass 0.05 m from an obstacle. ``at_safe_distance``: the oracle on a 0.05 m
        grid (:data:`SAFE_DISTANCE_RESOLUTION_M`) whose footprints, turns and sweeps keep
        d_s to the squares, so to every obstacle: a goal it reaches is reachable by
        motions that all keep d_s (its length is longer, not the reference)."""
        grid, _, _ = self.scene.occupancy_grid(ORACLE_RESOLUTION_M)
        digest = hashlib.sha1(np.packbits(grid).tobytes()).hexdigest()
        scene = Hashed(self.scene, f"{digest}{grid.shape}")
        cat = Hashed(self.fp_catalogue, f"{self.shapes!r}{self.fp_catalogue.travelling}")
        return _oracle_length(scene, cat, float(self.params.safe_distance_m),
                              tuple(self.start), tuple(self.goal), self.configuration0,
                              bool(only_start_shape), bool(at_safe_distance))

    def close(self) -> None:
        self.engine.close()

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def write_trajectory_csv(rows: list[dict], path: Path) -> Path:
    """Write trajectory rows (dicts with the same keys) as CSV."""
    import csv

    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path
