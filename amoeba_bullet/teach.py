"""The classroom demo: a running :class:`~amoeba_bullet.simulation.Simulation` explained in
its PyBullet window.

:class:`Classroom` drives ``sim.step()`` in its own loop and, after every decision, draws with
PyBullet debug items what the planner just did: the scan points p_j it saw, the candidates
x_i(k) with their rectangles R_X (teal), the chosen step to q_i (orange, with its R_X), the
state of the paper's Fig. 3 with the configuration and the reason of the last state change
(text above the robot), and the Reconfiguration Memory's targets P_mi (purple posts). Keys,
read with ``p.getKeyboardEvents``: ``p`` pause / resume, ``n`` one decision while paused,
``r`` restart the run, ``q`` quit.

``amoeba-bullet demo --gui`` opens it (see :mod:`amoeba_bullet.commands.demo_cmd`).
Headless, ``amoeba-bullet demo --gif`` writes the same drawing into a GIF
(:func:`record_explained_gif`): one frame per decision, the chase-camera render beside the
top-down view with the decision drawn on it. Both draw what :func:`explain` extracts from
the simulation, in the same colours.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

KEYS = {"p": "pause", "n": "step", "r": "restart", "q": "quit"}
"""Key (character) -> action of the classroom loop."""

STATE_LABELS = {"reaching_goal": "Reaching The Goal",
                "narrow_space": "Accessibility to Narrow Space",
                "boundary_following": "Boundary Following",
                "reconfiguration_memory": "Reconfiguration Memory"}
"""The four states of the paper's Fig. 3, by the planner's state value."""

DRAW_Z_M = 0.08
"""Height above the floor of the drawn points, rectangles and lines, m."""

POLL_S = 0.05
"""Pause between two keyboard polls while the run is paused or has ended, s (UI idle)."""

MAX_DRAWN_POINTS = 240
"""Scan points drawn per decision at most (every k-th point beyond that)."""

POINT_RGB = (0.1, 0.3, 1.0)
"""Colour of the scan points p_j (RGB in 0..1), in the window and in the GIF."""
CANDIDATE_RGB = (0.2, 0.6, 0.6)
"""Colour of the candidates x_i(k) and their rectangles R_X (teal)."""
STEP_RGB = (1.0, 0.55, 0.0)
"""Colour of the chosen step to q_i and its R_X (orange)."""
MEMORY_RGB = (0.6, 0.1, 0.7)
"""Colour of the Reconfiguration Memory's targets P_mi (purple)."""
KEYS_HINT = "keys: p pause  n step  r restart  q quit"
"""The line under the caption in the window."""

GIF_SIZE = (480, 360)
"""Width and height (px) of each of the explained GIF's two panels."""
GIF_FPS = 2.0
"""Frames (decisions) per second of the explained GIF: slow enough to read each one."""


def _corners(xy, heading: float, fp) -> np.ndarray:
    """The four corners (4, 2) of footprint ``fp`` placed at ``xy`` facing ``heading``."""
    c, s = math.cos(heading), math.sin(heading)
    off = getattr(fp, "offset_m", (0.0, 0.0))
    hx, hy = fp.length_m / 2, fp.width_m / 2
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]) + np.asarray(off, float)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(xy, float)


@dataclass
class Explanation:
    """What the classroom draws for one decision (the window's debug items, the GIF's
    top-down overlay): positions in m, in the world frame."""

    robot_xy: np.ndarray
    """q_{i-1}, where the robot decided (2,)."""
    target_xy: np.ndarray
    """q_i, the chosen step's end (2,)."""
    points: np.ndarray
    """The scan points p_j seen from the robot's pose now, at most MAX_DRAWN_POINTS (N, 2)."""
    candidate_rects: list[np.ndarray] = field(default_factory=list)
    """R_X of every candidate x_i(k): four corners (4, 2) each."""
    step_rect: np.ndarray | None = None
    """R_X of the chosen step at q_i (4, 2), or None (no footprint, or no move)."""
    memory: list[tuple[np.ndarray, str]] = field(default_factory=list)
    """The memory targets P_mi: position (2,) and label."""
    caption: str = ""
    """Decision, Fig. 3 state, configuration (and its change), reason."""


def caption(rec, paused: bool = False) -> str:
    """The text above the robot: decision, Fig. 3 state, configuration, reason."""
    state = STATE_LABELS.get(rec.state, rec.state)
    text = f"#{rec.index} {state} | {rec.configuration}"
    if rec.decided_configuration and rec.decided_configuration != rec.configuration:
        text += f" -> {rec.decided_configuration}"
    if rec.reason:
        text += f" | {rec.reason}"
    if paused:
        text += " | paused"
    return text


def scan_points(sim) -> np.ndarray:
    """The planar points p_j a scan from the robot's current pose sees, (N, 2) m; none in
    an engine without a scanner (planar)."""
    if sim.scanner is None:
        return np.zeros((0, 2))
    scan = sim.scanner.scan(time_s=sim.current_time())
    return np.asarray(scan.planar_points, float).reshape(-1, 2)


def explain(sim, rec, paused: bool = False) -> Explanation:
    """Extract what to draw for decision ``rec`` of ``sim`` (just stepped)."""
    pts = scan_points(sim)
    if len(pts):
        pts = pts[::max(1, math.ceil(len(pts) / MAX_DRAWN_POINTS))]
    q = np.asarray(rec.pose[:2], float)
    target = np.asarray(rec.target_xy, float)
    fp_catalogue = sim.planner.catalogue
    shape = rec.decided_configuration or rec.configuration
    fp = fp_catalogue[shape] if shape in fp_catalogue else None
    ex = Explanation(robot_xy=q, target_xy=target, points=pts, caption=caption(rec, paused))
    if rec.candidates is not None and fp is not None:
        for c in np.asarray(rec.candidates, float):
            heading = math.atan2(c[1] - q[1], c[0] - q[0])
            ex.candidate_rects.append(_corners(c, heading, fp))
    if fp is not None and math.dist(target, q) > 1e-6:
        heading = math.atan2(target[1] - q[1], target[0] - q[0])
        ex.step_rect = _corners(target, heading, fp)
    memory = getattr(sim.planner, "memory", None)
    for i, row in enumerate(memory.as_rows() if memory is not None else []):
        ex.memory.append((np.asarray(row["P_mi"], float),
                          f"P_m{i + 1} {row['configuration']} eta={row['eta_mi']}"))
    return ex


def draw_explanation(ax, ex: Explanation) -> None:
    """Draw ``ex`` on a matplotlib top-down axes (the explained GIF's panel)."""
    from matplotlib.patches import Polygon

    if len(ex.points):
        ax.plot(ex.points[:, 0], ex.points[:, 1], ".", color=POINT_RGB, ms=2.5, zorder=6)
    for rect in ex.candidate_rects:
        ax.add_patch(Polygon(rect, closed=True, fill=False, edgecolor=CANDIDATE_RGB, lw=1.0,
                             zorder=7))
    ax.plot(*np.column_stack([ex.robot_xy, ex.target_xy]), color=STEP_RGB, lw=2.5, zorder=8)
    if ex.step_rect is not None:
        ax.add_patch(Polygon(ex.step_rect, closed=True, fill=False, edgecolor=STEP_RGB,
                             lw=2.0, zorder=8))
    for xy, label in ex.memory:
        ax.plot(*xy, "P", color=MEMORY_RGB, ms=8, zorder=9)
        ax.annotate(label, xy, xytext=(4, 4), textcoords="offset points", fontsize=6,
                    color=MEMORY_RGB, zorder=9)
    ax.text(0.01, 0.99, ex.caption, transform=ax.transAxes, ha="left", va="top", fontsize=7.5,
            zorder=10, bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1.5})


def record_explained_gif(sim, path, max_decisions: int | None = None,
                         size: tuple[int, int] = GIF_SIZE, fps: float = GIF_FPS) -> Path:
    """Run ``sim`` headless to its end (or ``max_decisions``) and write the classroom's
    drawing of every decision into the GIF ``path``; returns the path."""
    from amoeba_bullet.animation import GifRecorder

    recorder = GifRecorder(sim, every_s=None, size=size)
    while sim.status is None and (max_decisions is None or len(sim.decisions) < max_decisions):
        ex = explain(sim, sim.step())
        recorder.capture(overlay=lambda ax, ex=ex: draw_explanation(ax, ex))
    return recorder.write(Path(path), fps=fps)


class Classroom:
    """Explain a Simulation in its PyBullet window and let the keyboard drive it.

    Args:
        make_sim: a callable returning a new :class:`Simulation` (engine "bullet", usually
            ``gui=True``); called once now and again on every restart.
        paused: start paused (``n`` then steps one decision at a time).
        render_while_moving: keep the window rendering while the robot drives and changes
            shape (True: the class sees the motion); False turns rendering off during each
            decision's physics, which runs several times faster on a software-rendered
            display such as Xvfb, and shows the result.
    """

    def __init__(self, make_sim: Callable, paused: bool = False,
                 render_while_moving: bool = True) -> None:
        self._make_sim = make_sim
        self.paused = paused
        self.render_while_moving = render_while_moving
        self.quit = False
        self.restarts = 0
        self._items: list[int] = []
        self.sim = make_sim()

    # --- the keyboard --------------------------------------------------------------------
    def handle_keys(self, events: dict) -> list[str]:
        """Act on one ``p.getKeyboardEvents()`` dict ({key code: state bits}); returns the
        actions taken ("pause", "resume", "step", "restart", "quit")."""
        import pybullet as p

        done = []
        for code, state in events.items():
            if not state & p.KEY_WAS_TRIGGERED:
                continue
            action = KEYS.get(chr(code)) if 0 <= code < 0x110000 else None
            if action == "pause":
                self.paused = not self.paused
                done.append("pause" if self.paused else "resume")
            elif action == "step":
                if self.sim.status is None:
                    self.step()
                done.append("step")
            elif action == "restart":
                self.restart()
                done.append("restart")
            elif action == "quit":
                self.quit = True
                done.append("quit")
        return done

    # --- running -------------------------------------------------------------------------
    def step(self):
        """One decision of the simulation, then the drawing of it; returns the StepRecord."""
        import pybullet as p

        cid = self.sim.world.client
        if not self.render_while_moving:
            p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 0, physicsClientId=cid)
        try:
            rec = self.sim.step()
        finally:
            if not self.render_while_moving:
                p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 1, physicsClientId=cid)
        self.draw(rec)
        return rec

    def restart(self) -> None:
        """Close the simulation and start the same run anew."""
        self.clear()
        self.sim.close()
        self.sim = self._make_sim()
        self.restarts += 1

    def run(self, max_decisions: int | None = None) -> None:
        """The loop: poll the keys; step while not paused; idle once the run has ended until
        ``q`` (or the window closes). ``max_decisions`` ends it after that many steps."""
        import pybullet as p

        steps = 0
        while not self.quit:
            cid = self.sim.world.client
            if not p.isConnected(physicsClientId=cid):
                return
            self.handle_keys(p.getKeyboardEvents(physicsClientId=cid))
            if max_decisions is not None and steps >= max_decisions:
                return
            if not self.paused and self.sim.status is None and not self.quit:
                self.step()
                steps += 1
            else:
                time.sleep(POLL_S)

    # --- drawing -------------------------------------------------------------------------
    def clear(self) -> None:
        """Remove the items drawn for the last decision."""
        import pybullet as p

        cid = self.sim.world.client
        for item in self._items:
            p.removeUserDebugItem(item, physicsClientId=cid)
        self._items = []

    def _line(self, a, b, rgb, width=1.0) -> None:
        import pybullet as p

        self._items.append(p.addUserDebugLine(
            [float(a[0]), float(a[1]), DRAW_Z_M], [float(b[0]), float(b[1]), DRAW_Z_M],
            rgb, width, physicsClientId=self.sim.world.client))

    def _rectangle(self, corners, rgb, width=1.0) -> None:
        for i in range(4):
            self._line(corners[i], corners[(i + 1) % 4], rgb, width)

    def scan_points(self) -> np.ndarray:
        """The planar points p_j a scan from the robot's current pose sees, (N, 2) m."""
        return scan_points(self.sim)

    def draw(self, rec) -> None:
        """Draw one decision: points, candidates and R_X, the step, the state, the memory."""
        import pybullet as p

        self.clear()
        cid = self.sim.world.client
        ex = explain(self.sim, rec, self.paused)
        if len(ex.points):
            xyz = np.column_stack([ex.points, np.full(len(ex.points), DRAW_Z_M)])
            self._items.append(p.addUserDebugPoints(xyz.tolist(), [list(POINT_RGB)] * len(xyz),
                                                    4, physicsClientId=cid))
        for rect in ex.candidate_rects:
            self._rectangle(rect, CANDIDATE_RGB, 1.0)
        self._line(ex.robot_xy, ex.target_xy, STEP_RGB, 4.0)
        if ex.step_rect is not None:
            self._rectangle(ex.step_rect, STEP_RGB, 3.0)
        for (x, y), label in ex.memory:
            self._items.append(p.addUserDebugLine([x, y, 0.0], [x, y, 1.2], MEMORY_RGB,
                                                  4, physicsClientId=cid))
            self._items.append(p.addUserDebugText(label, [x, y, 1.3], MEMORY_RGB, 1.1,
                                                  physicsClientId=cid))
        q = ex.robot_xy
        self._items.append(p.addUserDebugText(
            ex.caption, [q[0], q[1], 1.4], [0, 0, 0], 1.3, physicsClientId=cid))
        self._items.append(p.addUserDebugText(
            KEYS_HINT, [q[0], q[1], 1.15], [0.3, 0.3, 0.3], 1.0, physicsClientId=cid))

    def caption(self, rec) -> str:
        """The text above the robot: decision, Fig. 3 state, configuration, reason."""
        return caption(rec, self.paused)
