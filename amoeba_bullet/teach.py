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
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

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


def _corners(xy, heading: float, fp) -> np.ndarray:
    """The four corners (4, 2) of footprint ``fp`` placed at ``xy`` facing ``heading``."""
    c, s = math.cos(heading), math.sin(heading)
    off = getattr(fp, "offset_m", (0.0, 0.0))
    hx, hy = fp.length_m / 2, fp.width_m / 2
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]) + np.asarray(off, float)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(xy, float)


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
        scan = self.sim.scanner.scan(time_s=self.sim.world.sim_time_s)
        return np.asarray(scan.planar_points, float).reshape(-1, 2)

    def draw(self, rec) -> None:
        """Draw one decision: points, candidates and R_X, the step, the state, the memory."""
        import pybullet as p

        self.clear()
        cid = self.sim.world.client
        pts = self.scan_points()
        if len(pts):
            pts = pts[::max(1, math.ceil(len(pts) / MAX_DRAWN_POINTS))]
            xyz = np.column_stack([pts, np.full(len(pts), DRAW_Z_M)])
            self._items.append(p.addUserDebugPoints(xyz.tolist(), [[0.1, 0.3, 1.0]] * len(xyz),
                                                    4, physicsClientId=cid))
        q = np.asarray(rec.pose[:2], float)
        fp_catalogue = self.sim.planner.catalogue
        shape = rec.decided_configuration or rec.configuration
        fp = fp_catalogue[shape] if shape in fp_catalogue else None
        if rec.candidates is not None and fp is not None:
            for c in np.asarray(rec.candidates, float):
                heading = math.atan2(c[1] - q[1], c[0] - q[0])
                self._rectangle(_corners(c, heading, fp), [0.2, 0.6, 0.6], 1.0)
        target = np.asarray(rec.target_xy, float)
        self._line(q, target, [1.0, 0.55, 0.0], 4.0)
        if fp is not None and math.dist(target, q) > 1e-6:
            heading = math.atan2(target[1] - q[1], target[0] - q[0])
            self._rectangle(_corners(target, heading, fp), [1.0, 0.55, 0.0], 3.0)
        memory = getattr(self.sim.planner, "memory", None)
        rows = memory.as_rows() if memory is not None else []
        for i, row in enumerate(rows):
            x, y = row["P_mi"]
            self._items.append(p.addUserDebugLine([x, y, 0.0], [x, y, 1.2], [0.6, 0.1, 0.7],
                                                  4, physicsClientId=cid))
            self._items.append(p.addUserDebugText(
                f"P_m{i + 1} {row['configuration']} eta={row['eta_mi']}", [x, y, 1.3],
                [0.6, 0.1, 0.7], 1.1, physicsClientId=cid))
        self._items.append(p.addUserDebugText(
            self.caption(rec), [q[0], q[1], 1.4], [0, 0, 0], 1.3, physicsClientId=cid))
        self._items.append(p.addUserDebugText(
            "keys: p pause  n step  r restart  q quit", [q[0], q[1], 1.15], [0.3, 0.3, 0.3],
            1.0, physicsClientId=cid))

    def caption(self, rec) -> str:
        """The text above the robot: decision, Fig. 3 state, configuration, reason."""
        state = STATE_LABELS.get(rec.state, rec.state)
        text = f"#{rec.index} {state} | {rec.configuration}"
        if rec.decided_configuration and rec.decided_configuration != rec.configuration:
            text += f" -> {rec.decided_configuration}"
        if rec.reason:
            text += f" | {rec.reason}"
        if self.paused:
            text += " | paused"
        return text
