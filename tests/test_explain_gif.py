"""The classroom's drawing, headless: ``amoeba-bullet demo --gif`` (teach.record_explained_gif).

Each decision is one GIF frame whose top-down panel carries what the PyBullet window draws
(teach.explain extracts it for both): the frames' pixels must show the candidates' teal
rectangles R_X and the orange chosen step, which a plain GifRecorder frame of the same run
does not have.
"""

import math

import imageio.v2 as imageio
import numpy as np
import pytest

from amoeba_bullet.animation import GifRecorder
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.simulation import Simulation
from amoeba_bullet.teach import (
    CANDIDATE_RGB,
    GIF_SIZE,
    POINT_RGB,
    STATE_LABELS,
    STEP_RGB,
    Classroom,
    explain,
    record_explained_gif,
)

COLOUR_TOLERANCE = 12
"""Largest per-channel difference (0..255) of a GIF pixel from a drawn colour (the GIF's
palette quantises the colours)."""
DRAWN_PIXELS_MIN = 40
"""Pixels of a colour a frame must show for that drawing to count as present."""


def _pixels_of(frame: np.ndarray, rgb) -> int:
    target = np.asarray(rgb) * 255
    return int((np.abs(frame[:, :, :3].astype(int) - target).max(axis=2)
                <= COLOUR_TOLERANCE).sum())


def _sim(engine: str, decisions: int = 30) -> Simulation:
    return Simulation("narrow-passage", planner="shape-shifting", engine=engine, seed=0,
                      max_decisions=decisions)


@pytest.fixture(scope="module")
def planar_run(tmp_path_factory):
    """Three decisions in the planar engine recorded as the explained GIF, and the same
    view without the explanation (one Simulation: building one takes seconds)."""
    tmp = tmp_path_factory.mktemp("gif")
    with _sim("planar") as sim:
        path = record_explained_gif(sim, tmp / "x.gif", max_decisions=3)
        plain = GifRecorder(sim, every_s=None, size=GIF_SIZE)
        plain.capture()
        plain_path = plain.write(tmp / "plain.gif")
        yield sim, path, plain_path


def test_explanation_holds_what_the_window_draws(planar_run):
    sim, _, _ = planar_run
    rec = sim.decisions[-1]
    ex = explain(sim, rec)
    assert len(ex.candidate_rects) == len(rec.candidates) > 0
    for rect, c in zip(ex.candidate_rects, rec.candidates, strict=True):
        assert rect.shape == (4, 2)
        assert math.dist(rect.mean(axis=0), c) < 0.6  # R_X around its candidate
    assert np.allclose(ex.target_xy, rec.target_xy) and np.allclose(ex.robot_xy, rec.pose[:2])
    assert ex.step_rect is not None
    assert ex.caption.startswith(f"#{rec.index} {STATE_LABELS[rec.state]}")
    room = Classroom.__new__(Classroom)  # the window's caption is the same text
    room.paused = False
    assert room.caption(rec) == ex.caption
    assert ex.points.shape == (0, 2)  # the planar engine has no scanner


def test_planar_gif_frames_show_the_candidates_and_the_step(planar_run):
    _, path, plain_path = planar_run
    frames = imageio.mimread(path)
    assert len(frames) == 3
    for frame in frames:
        assert _pixels_of(frame, CANDIDATE_RGB) >= DRAWN_PIXELS_MIN
        assert _pixels_of(frame, STEP_RGB) >= DRAWN_PIXELS_MIN
    # the same view without the overlay has none of the candidates' colour
    assert _pixels_of(imageio.mimread(plain_path)[0], CANDIDATE_RGB) == 0


@pytest.mark.slow
def test_bullet_gif_has_the_render_beside_the_explained_view(tmp_path):
    with _sim("bullet") as sim:
        path = record_explained_gif(sim, tmp_path / "x.gif", max_decisions=2)
        scanned = len(explain(sim, sim.decisions[-1]).points)
    frames = imageio.mimread(path)
    assert len(frames) == 2
    w, h = GIF_SIZE
    for frame in frames:
        render, top = frame[:h, :w, :3], frame[:h, w:, :3]
        assert render.std() > 5.0, "the chase-camera render is empty"
        assert _pixels_of(top, CANDIDATE_RGB) >= DRAWN_PIXELS_MIN
        assert _pixels_of(render, CANDIDATE_RGB) < DRAWN_PIXELS_MIN  # drawn only on the map
    assert scanned > 50, "the scan points are not extracted in physics"
    assert _pixels_of(frames[-1][:h, w:], POINT_RGB) >= DRAWN_PIXELS_MIN  # the p_j


@pytest.mark.slow
def test_demo_gif_writes_the_classroom_gif(tmp_path):
    from amoeba_bullet.cli import main

    out = tmp_path / "demo"
    rc = main(["demo", "--gif", "--engine", "planar", "--scene", "narrow-passage",
               "--out", str(out)])
    assert rc == 0
    frames = imageio.mimread(out / "classroom.gif")
    assert len(frames) > 3
    assert [p.name for p in out.iterdir() if not p.name.startswith(".")] == ["classroom.gif"]


def test_demo_refuses_gui_with_gif():
    from amoeba_bullet.commands import demo_cmd

    args = type("Args", (), {"gui": True, "gif": True, "engine": "bullet"})()
    with pytest.raises(UserInputError, match="not both"):
        demo_cmd.run(args)
