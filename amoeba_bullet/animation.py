"""Animations of runs: TinyRenderer frames of the robot beside the top-down view."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

#: The chase camera shows only what lies within this distance (m) of the robot in front of
#: it: nearer things (the walls and roofs of a building between the camera and the robot)
#: are cut away by the camera's near clipping plane.
CUTAWAY_M = 2.0


def render_frame(client: int, target_xyz, yaw_deg: float, width: int = 320, height: int = 240,
                 distance: float = 4.5, pitch_deg: float = -35.0,
                 cutaway_m: float | None = None) -> np.ndarray:
    """An RGB image (height, width, 3) uint8 from a camera looking at ``target_xyz`` (m),
    rendered with PyBullet's TinyRenderer (works without a display or GPU). ``cutaway_m``:
    leave out everything nearer the camera than ``distance - cutaway_m`` (so walls between
    the camera and the target are not drawn); None draws everything."""
    import pybullet as p

    near = 0.05 if cutaway_m is None else max(0.05, distance - cutaway_m)
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(target_xyz), distance=distance, yaw=yaw_deg,
        pitch=pitch_deg, roll=0, upAxisIndex=2, physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(fov=60, aspect=width / height, nearVal=near,
                                        farVal=40.0, physicsClientId=client)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


class GifRecorder:
    """Collects a frame every ``every_s`` simulated seconds of a Simulation (bullet engine:
    a chase-camera render with what stands between camera and robot cut away, so it sees
    the robot inside a building; either engine: the top-down view so far) and writes a
    GIF. ``every_s=None`` takes no frames by itself: the caller takes them with
    :meth:`capture` (e.g. one per decision), each with an optional ``overlay(ax)`` that draws
    on that frame's top-down view (the classroom's explanation, :mod:`amoeba_bullet.teach`)."""

    def __init__(self, sim, every_s: float | None = 1.5,
                 size: tuple[int, int] = (320, 240)) -> None:
        self.sim = sim
        self.every_s = every_s
        self.size = size
        self.frames: list[tuple[np.ndarray | None, int, Callable | None]] = []
        self._next_t = 0.0
        if sim.engine_name == "bullet" and every_s is not None:
            sim.robot.on_control.append(self._on_control)

    def _on_control(self, robot) -> None:
        t = self.sim.current_time()
        if t < self._next_t:
            return
        self._next_t = t + self.every_s
        self.capture()

    def capture(self, overlay: Callable | None = None) -> None:
        """Take a frame now: the chase-camera render (bullet engine; none in planar) and the
        trajectory so far, with ``overlay(ax)`` drawn on the top-down view when given."""
        img = None
        if self.sim.engine_name == "bullet":
            x, y, yaw = self.sim.current_pose()
            img = render_frame(self.sim.world.client, (x, y, 0.2), math.degrees(yaw) - 90,
                               *self.size, cutaway_m=CUTAWAY_M)
        self.frames.append((img, len(self.sim.trajectory), overlay))

    def write(self, path: Path, fps: float = 8.0) -> Path:
        import imageio.v2 as imageio

        from amoeba_bullet.figures import STATE_COLOURS, _figure, draw_scene

        frames = self.frames or [(None, i, None) for i in
                                 range(1, len(self.sim.trajectory) + 1,
                                       max(1, len(self.sim.trajectory) // 60))]
        traj = self.sim.trajectory
        w, h = self.size
        images = []
        fig = _figure((w / 80, h / 80))
        fig.set_dpi(80)
        ax = fig.add_subplot()
        for img, upto, overlay in frames:
            ax.clear()
            draw_scene(ax, self.sim.scene)
            xy = np.array([[r["x"], r["y"]] for r in traj[:max(upto, 1)]])
            colour = STATE_COLOURS.get(traj[max(upto, 1) - 1]["state"], "k")
            ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.5)
            ax.plot(xy[-1, 0], xy[-1, 1], "o", color=colour, ms=4)
            if overlay is not None:
                overlay(ax)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_xlabel("")
            ax.set_ylabel("")
            fig.subplots_adjust(0, 0, 1, 1)
            fig.canvas.draw()
            top = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
            top = _fit(top, h)
            panel = top if img is None else np.concatenate([img, top], axis=1)
            images.append(panel)
        widest = max(i.shape[1] for i in images)
        images = [np.pad(i, ((0, 0), (0, widest - i.shape[1]), (0, 0)), constant_values=255)
                  for i in images]
        imageio.mimsave(path, images, duration=1.0 / fps, loop=0)
        return Path(path)


def _fit(img: np.ndarray, height: int) -> np.ndarray:
    """Nearest-neighbour resize of ``img`` to ``height`` rows, keeping the aspect ratio."""
    scale = height / img.shape[0]
    width = max(1, int(round(img.shape[1] * scale)))
    rows = np.minimum((np.arange(height) / scale).astype(int), img.shape[0] - 1)
    cols = np.minimum((np.arange(width) / scale).astype(int), img.shape[1] - 1)
    return img[rows][:, cols]
