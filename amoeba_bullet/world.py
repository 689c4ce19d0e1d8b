"""One place that opens a PyBullet client (DIRECT or GUI) and sets up the physics.

Every PyBullet call in the project passes the client id it gets from here. GUI mode needs a
display; without one :func:`connect` says so on stderr and falls back to DIRECT.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass

import pybullet as p
import pybullet_data


@dataclass(frozen=True)
class PhysicsParams:
    """Physics settings shared by every world."""

    #: 120 Hz: the cost of a step hardly depends on its length (0.2 ms at rest either
    #: way), so twice the step is nearly twice the speed; the 60 Hz track and arm control
    #: runs every second step.
    time_step_s: float = 1.0 / 120.0
    gravity_m_s2: float = 9.81
    #: Sequential-impulse iterations per step. 10 kept the tracked drive and all nine
    #: reconfigurations within the tests' tolerances but slowed the in-line "d" shape's
    #: turn on the spot (90 deg in 15.5 s against 11.0 s at 240 Hz and 50 iterations), and
    #: the demo's shape-shifting run then no longer reached its goal; 20 reach it as at
    #: 240 Hz (7.7 m against 7.9 m) at about 2.8 times the old speed (20 against 7 simulated
    #: s per CPU s).
    solver_iterations: int = 20
    floor_friction: float = 1.0
    #: Distance (m) within which Bullet keeps a contact point and merges a new one into it.
    #: Bullet's own 0.02 m lets a rolling road wheel collect up to four points at 120 Hz
    #: (72 floor points for 18 wheels instead of 18), each another constraint for the
    #: solver: driving cost twice as much. Bullet holds it per process, not per client.
    contact_breaking_threshold_m: float = 0.04


def display_available() -> bool:
    """Whether a GUI window could open (an X11 or Wayland display is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class World:
    """A PyBullet client with gravity, a fixed time step and a floor plane.

    ``gui=True`` opens the PyBullet window when a display exists and falls back to headless
    DIRECT mode (with a message on stderr) when it does not. ``world.gui`` tells which.
    """

    def __init__(self, gui: bool = False, params: PhysicsParams | None = None,
                 floor: bool = True) -> None:
        self.params = params or PhysicsParams()
        self.gui = False
        if gui and not display_available():
            print("amoeba-bullet: no display found (DISPLAY is not set); running headless",
                  file=sys.stderr)
        if gui and display_available():
            try:
                self.client = p.connect(p.GUI)
                self.gui = self.client >= 0
            except p.error:
                self.client = -1
            if not self.gui:
                print("amoeba-bullet: could not open the PyBullet GUI; running headless",
                      file=sys.stderr)
        if not self.gui:
            self.client = p.connect(p.DIRECT)
        if self.client < 0:
            raise RuntimeError("could not connect to PyBullet")
        cid = self.client
        p.resetSimulation(physicsClientId=cid)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.params.time_step_s,
            numSolverIterations=self.params.solver_iterations,
            deterministicOverlappingPairs=1,
            contactBreakingThreshold=self.params.contact_breaking_threshold_m,
            physicsClientId=cid,
        )
        p.setGravity(0, 0, -self.params.gravity_m_s2, physicsClientId=cid)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        if self.gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=cid)
        self.floor_id = -1
        self.floor_ids: frozenset[int] = frozenset()  # every floor body (a mesh floor: many)
        if floor:
            self.floor_id = p.loadURDF("plane.urdf", physicsClientId=cid)
            self.floor_ids = frozenset((self.floor_id,))
            p.changeDynamics(self.floor_id, -1, lateralFriction=self.params.floor_friction,
                             physicsClientId=cid)
        self.sim_time_s = 0.0
        #: Wall-clock and CPU seconds spent inside ``stepSimulation`` and the number of
        #: steps taken, counted by :meth:`step` (``amoeba-bullet bench`` divides the loop's
        #: time by them).
        self.step_wall_s = 0.0
        self.step_cpu_s = 0.0
        self.steps = 0

    @property
    def dt(self) -> float:
        return self.params.time_step_s

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` fixed time steps."""
        cid, step = self.client, p.stepSimulation
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(n):
            step(physicsClientId=cid)
        self.step_wall_s += time.perf_counter() - t0
        self.step_cpu_s += time.process_time() - c0
        self.steps += n
        self.sim_time_s += n * self.params.time_step_s

    def close(self) -> None:
        if self.client >= 0:
            try:
                p.disconnect(physicsClientId=self.client)
            except p.error:
                pass
            self.client = -1

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
