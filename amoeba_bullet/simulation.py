"""The sense-plan-act loop: Scene -> World -> Scanner -> Observation -> Planner -> Decision
-> Robot -> physics -> trajectory record -> result.

:class:`Simulation` ties one scene, one robot, one scanner and one planner together.
:meth:`Simulation.step` is one cycle (returns a :class:`StepRecord` a notebook can print or
plot) and :meth:`Simulation.run` runs to the end and returns the result as a dict with the
fields of ``result.json``.

Two engines run the same loop from the same scene file and the same planner object:

* ``bullet``: PyBullet physics; the tracks drive the robot to each ``q_i`` under closed-loop
  control and a change of configuration is actuated with the joint motors;
* ``planar``: the planner package's kinematic 2-D world, for fast experiments.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from amoeba_bullet.configurations import (
    TURNS_IN_PLACE,
    ConfigurationCatalogue,
    default_catalogue,
)
from amoeba_bullet.errors import UserInputError

ENGINES = ("bullet", "planar")
STATUSES = ("reached", "timeout", "stuck", "tipped_over", "unreachable")


def planner_catalogue(cat: ConfigurationCatalogue | None = None,
                      names: tuple[str, ...] | None = None, travelling: str = "T"):
    """The planner's footprint catalogue built from the robot's configurations (``names``,
    default all), with the area every reconfiguration between them sweeps; ``travelling``
    is the shape the planner prefers (``travelling_configuration``)."""
    import inspect

    from planner.footprint import Footprint, FootprintCatalogue

    cat = cat or default_catalogue()
    names = tuple(names or cat.names)
    fps = [Footprint(c.name, c.code, c.footprint.length_m, c.footprint.width_m,
                     c.footprint.offset_m) for c in cat if c.name in names]
    kw = {}
    if "sweeps" in inspect.signature(FootprintCatalogue).parameters:
        sweeps = {}
        for a in names:
            for b in names:
                if a != b:
                    e = cat.transition_envelope(a, b)
                    sweeps[(a, b)] = Footprint(f"{a}->{b}", cat[b].code, e.length_m,
                                               e.width_m, e.offset_m)
        kw["sweeps"] = sweeps
    if travelling not in names:
        raise UserInputError(f"travelling_configuration {travelling!r}: expected one of "
                             f"{', '.join(names)}")
    return FootprintCatalogue(fps, travelling=travelling, narrow="d", **kw)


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


def check_run_settings(seed, noise_std_m, max_time_s, max_decisions,
                       stuck_decisions=1) -> None:
    """Raise :class:`UserInputError` naming the first unusable setting of a run (the
    command-line option in brackets): ``seed`` an integer >= 0 (numpy seeds), ``noise_std_m``
    a finite standard deviation >= 0 m, ``max_time_s`` a finite time > 0 s, ``max_decisions``
    and ``stuck_decisions`` integers >= 1. Both engines check the same way."""

    def is_int(v) -> bool:
        return isinstance(v, int | np.integer) and not isinstance(v, bool)

    def is_number(v) -> bool:
        return isinstance(v, int | float | np.integer | np.floating) and \
            not isinstance(v, bool) and math.isfinite(v)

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


@dataclass
class StepRecord:
    """One sense-plan-act cycle."""

    index: int
    time_s: float
    pose: tuple[float, float, float]
    configuration: str
    state: str
    target_xy: tuple[float, float]
    reason: str | None
    n_points: int
    reconfiguration: dict | None = None
    moved_m: float = 0.0
    clearance_m: float = math.inf
    distance_to_goal_m: float = math.nan
    candidates: np.ndarray | None = None
    decided_configuration: str | None = None


class BulletContext:
    """A PyBullet world with a scene and the robot loaded once.

    :meth:`reset` puts everything back to the state saved right after loading (PyBullet's
    saveState/restoreState) and re-issues the motor commands, so that many runs reuse one
    client without reloading (which is slow and leaks memory over many episodes). Every
    run, the first included, starts from :meth:`reset`, so a reused context and a new one
    give identical runs.
    """

    def __init__(self, scene, configuration: str = "T",
                 catalogue: ConfigurationCatalogue | None = None, gui: bool = False) -> None:
        import pybullet as p

        from amoeba_bullet.robot import Robot
        from amoeba_bullet.scene import load_into_bullet
        from amoeba_bullet.world import World

        self.scene = scene
        self.configuration = configuration
        start = (*scene.start.xy, math.radians(scene.start.yaw_deg))
        self.world = World(gui=gui, floor=False)
        self.handle = load_into_bullet(self.world.client, scene)
        self.world.floor_id = self.handle.floor_id
        p.changeDynamics(self.handle.floor_id, -1,
                         lateralFriction=self.world.params.floor_friction,
                         physicsClientId=self.world.client)
        self.robot = Robot(self.world, start[:2], start[2], configuration,
                           catalogue=catalogue or default_catalogue())
        self.world.step(48)  # let the robot settle on its tracks
        self.state_id = p.saveState(physicsClientId=self.world.client)

    def reset(self) -> None:
        import pybullet as p

        p.restoreState(stateId=self.state_id, physicsClientId=self.world.client)
        self.robot.reset_commands(self.configuration)
        self.world.sim_time_s = 0.0

    def close(self) -> None:
        self.world.close()


class Simulation:
    """One run of one planner in one scene.

    Args:
        scene: a Scene, a scene file path or a preset name.
        planner: planner name (``planner.PLANNER_NAMES``).
        seed: seeds the planner's Generator and the scanner noise.
        engine: ``bullet`` or ``planar``.
        configuration: the shape to start in (default: travelling, or the fixed planner's).
        params: planner parameters (field names or the paper's symbols).
        max_time_s: simulated time budget; max_decisions: decision budget.
        stuck_decisions: decisions without 1 cm of progress before giving up ("stuck").
        noise_std_m: scanner range noise (m).
        gui: open the PyBullet window (falls back to headless without a display).
        record_points: keep every scan's world points (for point-cloud export).
        context: a :class:`BulletContext` to reuse (batch workers load a scene once and
            reset it with a saved state for every run); made anew when not given.
    """

    def __init__(
        self,
        scene,
        planner: str = "shape-shifting",
        seed: int = 0,
        engine: str = "bullet",
        configuration: str | None = None,
        params: dict | None = None,
        max_time_s: float = 900.0,
        max_decisions: int = 600,
        stuck_decisions: int = 40,
        noise_std_m: float = 0.0,
        gui: bool = False,
        record_points: bool = False,
        context: BulletContext | None = None,
    ) -> None:
        import planner as planner_pkg
        from planner.params import PlannerParams

        if engine not in ENGINES:
            raise UserInputError(f"unknown engine {engine!r}; valid engines are "
                                 f"{', '.join(ENGINES)}")
        if planner not in planner_pkg.PLANNER_NAMES:
            raise UserInputError(f"unknown planner {planner!r}; valid planners are "
                                 f"{', '.join(planner_pkg.PLANNER_NAMES)}")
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
        self.planner_name, self.seed, self.engine = planner, int(seed), engine
        self.max_time_s, self.max_decisions = float(max_time_s), int(max_decisions)
        self.stuck_decisions = int(stuck_decisions)
        self.rng = np.random.default_rng(self.seed + 7919)
        self.noise_std_m = float(noise_std_m)
        self.record_points = record_points
        self.start = (*self.scene.start.xy, math.radians(self.scene.start.yaw_deg))
        self.goal = tuple(self.scene.goal.xy)
        self._check_start(cfg)
        kw = {}
        if planner == "fixed":
            kw["configuration"] = cfg
        if planner == "oracle":
            grid, origin, res = self.scene.occupancy_grid(0.1)
            kw.update(grid=grid, origin_xy=origin, resolution_m=res)
        try:
            self.planner = planner_pkg.make_planner(planner, self.fp_catalogue, self.params,
                                                    seed=self.seed, **kw)
        except ValueError as exc:
            raise UserInputError(str(exc)) from None
        self.planner.reset(self.start, self.goal, cfg)
        self.configuration = cfg
        self.sim_time_s = 0.0
        self.decisions: list[StepRecord] = []
        self.reconfigurations: list[dict] = []
        self.trajectory: list[dict] = []
        self.points: list[np.ndarray] = []
        self.point_times: list[float] = []
        self.sensor_origins: list[np.ndarray] = []
        self.contacts_with_scene = 0
        self.min_clearance_m = math.inf
        self.status: str | None = None
        self.unreachable_reason: str | None = None
        self._last_ok: bool | None = None
        self._still = 0
        self._wall0 = time.perf_counter()
        self._own_context = False
        if engine == "bullet":
            self._init_bullet(gui, context)
        else:
            self._init_planar()
        self._record_row()

    # -- engines ---------------------------------------------------------------------------
    def _init_bullet(self, gui: bool, context: BulletContext | None) -> None:
        from amoeba_bullet.scanner import LaserScanner

        if context is None:
            context = BulletContext(self.scene, self.configuration, self.catalogue, gui=gui)
            self._own_context = True
        elif context.configuration != self.configuration or context.scene is not self.scene:
            raise ValueError("the BulletContext was made for another scene or configuration")
        context.reset()
        self.context = context
        self.world, self.handle, self.robot = context.world, context.handle, context.robot
        self.scanner = LaserScanner(self.world.client, self.scanner_params(),
                                    mount=(self.robot.body, self.robot.laser_link))
        self._scene_ids = set(self.handle.body_ids)
        self._ctrl_count = 0
        self.robot.on_control.append(self._on_control)

    def scanner_params(self):
        """The scanner of the bullet engine: 360 beams in 8 layers from 20 degrees down to
        level, so that rubble lower than the sensor (0.42 m) is seen too; hits in the body
        band become the planner's p_j."""
        from amoeba_bullet.scanner import ScannerParams

        return ScannerParams(beams=360, layers=8, vertical_fov_deg=(-20.0, 0.0),
                             noise_std_m=self.noise_std_m)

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

    def _init_planar(self) -> None:
        from planner.planar_world import ScannerLayout

        self.planar = self._planar_world
        self.layout = ScannerLayout(noise_sigma_m=self.noise_std_m) if self.noise_std_m else None
        self.pose = tuple(float(v) for v in self.start)

    def _on_control(self, robot) -> None:
        self._ctrl_count += 1
        if self._ctrl_count % 6 == 0:  # 10 Hz trajectory rows
            self._record_row()
        if self._ctrl_count % 3 == 0:
            import pybullet as p

            for c in p.getContactPoints(bodyA=robot.body, physicsClientId=self.world.client):
                if c[2] in self._scene_ids:
                    self.contacts_with_scene += 1
                    break

    def current_pose(self) -> tuple[float, float, float]:
        if self.engine == "bullet":
            return self.robot.pose()
        return self.pose

    def current_time(self) -> float:
        return self.world.sim_time_s if self.engine == "bullet" else self.sim_time_s

    def arm_angles(self) -> np.ndarray:
        if self.engine == "bullet":
            return self.robot.arm_angles()
        return self.catalogue[self.configuration].joint_vector()

    def _record_row(self) -> None:
        x, y, yaw = self.current_pose()
        q = self.arm_angles()
        state = self.decisions[-1].state if self.decisions else "reaching_goal"
        self.trajectory.append({
            "time_s": round(self.current_time(), 4), "x": round(x, 5), "y": round(y, 5),
            "yaw": round(yaw, 5), "configuration": self.configuration, "state": state,
            **{f"q_{i}": round(float(v), 5) for i, v in enumerate(q)},
        })

    def _sense(self) -> np.ndarray:
        if self.engine == "bullet":
            scan = self.scanner.scan(rng=self.rng if self.noise_std_m else None,
                                     time_s=self.current_time())
            if self.record_points:
                self.points.append(scan.points_world.astype(np.float32))
                self.point_times.append(self.current_time())
                self.sensor_origins.append(np.asarray(scan.origin_world))
            return scan.planar_points
        return self.planar.scan(self.pose, self.layout, self.rng if self.noise_std_m else None)

    # -- the loop --------------------------------------------------------------------------
    def done(self) -> bool:
        return self.status is not None

    def step(self) -> StepRecord:
        """One sense-plan-act cycle; sets :attr:`status` when the run ends."""
        from planner.observation import Observation

        if self.status is not None:
            raise RuntimeError(f"the run has ended ({self.status})")
        pose = self.current_pose()
        pts = self._sense()
        obs = Observation(pose, self.configuration, pts, self.goal, self.current_time(),
                          self._last_ok)
        dec = self.planner.decide(obs)
        state = getattr(dec.state, "value", str(dec.state))
        rec = StepRecord(len(self.decisions), self.current_time(), pose, self.configuration,
                         state, tuple(map(float, dec.target_xy)), dec.reason, len(pts),
                         clearance_m=float(dec.clearance_m), candidates=dec.candidates,
                         decided_configuration=dec.configuration)
        self.decisions.append(rec)
        if dec.unreachable:
            self.status, self.unreachable_reason = "unreachable", str(dec.unreachable)
            rec.distance_to_goal_m = math.dist(pose[:2], self.goal)
            self._record_row()
            return rec
        if math.dist(dec.target_xy, pose[:2]) > 1e-6 and math.isfinite(dec.clearance_m):
            self.min_clearance_m = min(self.min_clearance_m, float(dec.clearance_m))
        if self.engine == "bullet":
            self._act_bullet(dec, rec)
        else:
            self._act_planar(dec, rec)
        new_pose = self.current_pose()
        if self.engine == "bullet" and self.world.gui:
            self._draw_gui(pose, new_pose, dec)
        rec.moved_m = math.dist(new_pose[:2], pose[:2])
        rec.distance_to_goal_m = math.dist(new_pose[:2], self.goal)
        self._record_row()
        self._still = self._still + 1 if rec.moved_m < 0.01 else 0
        self._check_end(rec)
        return rec

    def _draw_gui(self, before, after, dec) -> None:
        """In the PyBullet window: the camera follows the robot, the driven path stays drawn
        (coloured by state) and the latest candidates are shown (admissible green, abolished
        red)."""
        import pybullet as p

        from amoeba_bullet.figures import STATE_COLOURS

        cid = self.world.client
        p.resetDebugVisualizerCamera(4.5, math.degrees(after[2]) - 90, -40,
                                     [after[0], after[1], 0.2], physicsClientId=cid)
        hexcol = STATE_COLOURS.get(getattr(dec.state, "value", str(dec.state)), "#000000")
        rgb = [int(hexcol[i:i + 2], 16) / 255 for i in (1, 3, 5)]
        p.addUserDebugLine([before[0], before[1], 0.05], [after[0], after[1], 0.05], rgb, 3,
                           physicsClientId=cid)
        for item in getattr(self, "_gui_items", []):
            p.removeUserDebugItem(item, physicsClientId=cid)
        self._gui_items = []
        if dec.candidates is not None:
            ok = dec.admissible if dec.admissible is not None else [True] * len(dec.candidates)
            for c, good in zip(dec.candidates, ok, strict=False):
                self._gui_items.append(p.addUserDebugLine(
                    [before[0], before[1], 0.1], [float(c[0]), float(c[1]), 0.1],
                    [0.1, 0.8, 0.1] if good else [0.9, 0.1, 0.1], 1, physicsClientId=cid))

    def _act_bullet(self, dec, rec: StepRecord) -> None:
        robot = self.robot
        self._last_ok = None
        if dec.configuration != self.configuration:
            xy = self.current_pose()[:2]
            res = robot.reconfigure(dec.configuration)
            self._last_ok = res.reached
            entry = {"decision": rec.index, "xy": [round(xy[0], 4), round(xy[1], 4)],
                     **res.as_dict(), "ok": res.reached}
            entry["from"] = self.configuration
            self.reconfigurations.append(entry)
            rec.reconfiguration = entry
            if not res.reached:
                # Report to the planner and do not move on with a half-changed shape.
                back = robot.reconfigure(self.configuration)
                if not back.reached:
                    self.configuration = robot.catalogue.match(robot.arm_angles()) or \
                        self.configuration
                return
            self.configuration = dec.configuration
        dist = math.dist(dec.target_xy, self.current_pose()[:2])
        timeout = 10.0 + 4.0 * dist / robot.drive_params.max_speed_m_s
        robot.drive_segment(dec.target_xy, timeout_s=timeout, line_start=rec.pose[:2])

    def _act_planar(self, dec, rec: StepRecord) -> None:
        res = self.planar.step(self.pose, self.configuration, dec, self.fp_catalogue,
                               self.params.sweep_tolerance_m)
        if res.reconfiguration_ok is not None:
            entry = {"decision": rec.index,
                     "xy": [round(self.pose[0], 4), round(self.pose[1], 4)],
                     "from": self.configuration, "to": dec.configuration,
                     "reached": bool(res.reconfiguration_ok), "duration_s": 0.0,
                     "max_joint_error_rad": 0.0, "reason": None if res.reconfiguration_ok
                     else "blocked", "ok": bool(res.reconfiguration_ok)}
            self.reconfigurations.append(entry)
            rec.reconfiguration = entry
        self._last_ok = res.reconfiguration_ok
        if res.collided:
            self.contacts_with_scene += 1
        # Time in the planar world: travel at the robot's top speed, 3 s per reconfiguration.
        self.sim_time_s += res.travelled_m / 0.5 + (3.0 if res.reconfiguration_ok else 0.0)
        self.pose, self.configuration = res.pose, res.configuration

    def _check_end(self, rec: StepRecord) -> None:
        if rec.distance_to_goal_m <= self.params.goal_tolerance_m + 0.05:
            self.status = "reached"
        elif self.engine == "bullet" and self.robot.tipped_over():
            self.status = "tipped_over"
        elif self.current_time() >= self.max_time_s or len(self.decisions) >= self.max_decisions:
            self.status = "timeout"
        elif self._still >= self.stuck_decisions:
            self.status = "stuck"

    def run(self, progress: bool = False) -> dict:
        """Step until the run ends; returns :meth:`result`."""
        bar = None
        if progress:
            from amoeba_bullet.progress import progress_bar

            bar = progress_bar(None, total=self.max_decisions, desc=self.planner_name)
            bar = bar if hasattr(bar, "update") else None
        while not self.done():
            rec = self.step()
            if bar is not None:
                bar.update(1)
                bar.set_postfix(d=f"{rec.distance_to_goal_m:.1f}m", s=rec.state[:8])
        if bar is not None:
            bar.close()
        return self.result()

    # -- results ---------------------------------------------------------------------------
    def path_xy(self) -> np.ndarray:
        return np.array([[r["x"], r["y"]] for r in self.trajectory])

    def result(self) -> dict:
        from planner.observation import Reason

        xy = self.path_xy()
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0
        transitions = list(getattr(self.planner, "transitions", []))
        deadlocks = [
            {"decision": t.decision_index, "xy": [round(t.position[0], 4),
                                                  round(t.position[1], 4)],
             "D_block": round(math.dist(t.position, self.goal), 4)}
            for t in transitions if t.reason == Reason.DEADLOCK.value
        ]
        states: dict[str, int] = {}
        for r in self.decisions:
            states[r.state] = states.get(r.state, 0) + 1
        x, y, _ = self.current_pose()
        return {
            "status": self.status or "running",
            "planner": self.planner_name,
            "engine": self.engine,
            "seed": self.seed,
            "scene": self.scene.name,
            "params": self.params.to_dict(),
            "start": [round(v, 4) for v in self.start],
            "goal": [round(v, 4) for v in self.goal],
            "path_length_m": round(length, 4),
            "straight_line_m": round(math.dist(self.start[:2], self.goal), 4),
            "oracle_length_m": self.oracle_length(),
            "decisions": len(self.decisions),
            "sim_time_s": round(self.current_time(), 3),
            "wall_time_s": round(time.perf_counter() - self._wall0, 3),
            "reconfigurations": self.reconfigurations,
            "deadlocks": deadlocks,
            "boundary_following_decisions": states.get("boundary_following", 0),
            "memory_returns": sum(1 for t in transitions
                                  if t.reason == Reason.MEMORY_RETURN.value),
            "min_clearance_m": None if not math.isfinite(self.min_clearance_m)
            else round(self.min_clearance_m, 4),
            "contacts_with_scene": self.contacts_with_scene,
            "final_distance_m": round(math.dist((x, y), self.goal), 4),
            "state_counts": states,
            "final_configuration": self.configuration,
            "unreachable_reason": self.unreachable_reason,
        }

    _oracle_cache: dict = {}

    def oracle_length(self) -> float | None:
        """Length of the oracle's shortest path with reconfigurations (None if unknown)."""
        import hashlib

        from planner.oracle import Oracle

        grid, origin, res = self.scene.occupancy_grid(0.1)
        # Keyed by the map itself: scenes of the same name may differ (generated buildings).
        key = (hashlib.sha1(np.packbits(grid).tobytes()).hexdigest(), grid.shape,
               self.start[:2], self.goal, self.params.safe_distance_m, self.shapes)
        if key in Simulation._oracle_cache:
            return Simulation._oracle_cache[key]
        oracle = Oracle(grid, origin, res, self.fp_catalogue, self.params.safe_distance_m)
        path = oracle.plan(self.start[:2], self.goal, self.fp_catalogue.travelling)
        value = None if path is None else round(float(path.length_m), 4)
        Simulation._oracle_cache[key] = value
        return value

    def close(self) -> None:
        if self.engine == "bullet":
            self.robot.on_control.clear()
            if self._own_context:
                self.context.close()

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
