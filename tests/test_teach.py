"""The classroom demo (amoeba_bullet.teach) in a real PyBullet window on a virtual display.

The GUI part runs in a child process under ``xvfb-run`` (or on the display the tests have):
the window opens, one decision is drawn, a getCameraImage screenshot is not empty, and
the keys act (key events are handed to the handler as the dict p.getKeyboardEvents
returns). Without a display and without xvfb-run it is skipped, saying so.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from amoeba_bullet.errors import UserInputError

ROOT = Path(__file__).resolve().parents[1]
XVFB_RUN = shutil.which("xvfb-run")
HAS_DISPLAY = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))

CHILD = r"""
import json, sys
import numpy as np
import pybullet as p
from amoeba_bullet.simulation import Simulation
from amoeba_bullet.teach import Classroom

def make():
    return Simulation("narrow-passage", planner="shape-shifting", engine="bullet", seed=0,
                      max_decisions=20, gui=True)

room = Classroom(make, paused=True, render_while_moving=False)
out = {"gui": room.sim.world.gui}
cid = room.sim.world.client
trig = p.KEY_WAS_TRIGGERED
out["resume"] = room.handle_keys({ord("p"): trig})
out["paused_after_p"] = room.paused
out["pause"] = room.handle_keys({ord("p"): trig})
out["held_key_ignored"] = room.handle_keys({ord("n"): p.KEY_IS_DOWN}) == []
out["step"] = room.handle_keys({ord("n"): trig})  # one decision, drawn
out["stepped"] = len(room.sim.decisions)
out["items"] = len(room._items)
out["caption"] = room.caption(room.sim.decisions[-1])
w, h, rgb, _, _ = p.getCameraImage(320, 240, renderer=p.ER_BULLET_HARDWARE_OPENGL,
                                   physicsClientId=cid)
img = np.reshape(np.asarray(rgb, dtype=np.uint8), (h, w, 4))[:, :, :3]
out["image_std"] = float(img.std())
out["image_colours"] = int(len(np.unique(img.reshape(-1, 3), axis=0)))
out["restart"] = room.handle_keys({ord("r"): trig})
out["decisions_after_restart"] = len(room.sim.decisions)
out["restarts"] = room.restarts
out["gui_after_restart"] = room.sim.world.gui
out["quit"] = room.handle_keys({ord("q"): trig})
room.run()  # returns at once: quit was pressed
room.sim.close()
print("RESULT " + json.dumps(out))
"""


def _child_cmd():
    if HAS_DISPLAY:
        return [sys.executable, "-c", CHILD]
    return [XVFB_RUN, "-a", "-s", "-screen 0 1024x768x24", sys.executable, "-c", CHILD]


@pytest.mark.slow
@pytest.mark.skipif(not HAS_DISPLAY and XVFB_RUN is None,
                    reason="no display and no xvfb-run (scripts/system-deps.sh installs xvfb)")
def test_classroom_window_draws_and_keys_act():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(_child_cmd(), capture_output=True, text=True, timeout=300, env=env,
                          cwd=ROOT)
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, f"the GUI child failed (rc {done.returncode}):\n{done.stderr[-3000:]}"
    out = json.loads(lines[-1][len("RESULT "):])
    assert out["gui"], "the PyBullet window did not open"
    assert out["items"] > 10, "almost nothing was drawn for the decision"
    assert out["caption"].startswith("#0 ") and "|" in out["caption"]
    assert out["image_std"] > 5.0 and out["image_colours"] > 20, "the screenshot is empty"
    assert out["resume"] == ["resume"] and out["paused_after_p"] is False
    assert out["pause"] == ["pause"]
    assert out["step"] == ["step"] and out["stepped"] == 1
    assert out["held_key_ignored"]
    assert out["restart"] == ["restart"] and out["restarts"] == 1
    assert out["decisions_after_restart"] == 0 and out["gui_after_restart"]
    assert out["quit"] == ["quit"]


def test_demo_gui_without_display_says_so(monkeypatch):
    from amoeba_bullet.commands import demo_cmd

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    args = type("Args", (), {"gui": True, "engine": "bullet", "scene": "narrow-passage",
                             "seed": 0, "max_time": 60.0, "paused": False,
                             "building_seed": 9})()
    with pytest.raises(UserInputError, match="needs a display"):
        demo_cmd.run(args)


def test_demo_gui_refuses_the_planar_engine():
    from amoeba_bullet.commands import demo_cmd

    args = type("Args", (), {"gui": True, "engine": "planar"})()
    with pytest.raises(UserInputError, match="--engine planar"):
        demo_cmd.run(args)


def test_caption_names_the_fig3_state():
    from amoeba_bullet.teach import STATE_LABELS, Classroom

    rec = type("Rec", (), {"index": 3, "state": "narrow_space", "configuration": "T",
                           "decided_configuration": "d", "reason": "EV"})()
    room = Classroom.__new__(Classroom)
    room.paused = True
    text = room.caption(rec)
    assert STATE_LABELS["narrow_space"] in text and "T -> d" in text and "EV" in text
    assert text.endswith("paused")


def test_rectangle_corners_follow_the_heading():
    import math

    import numpy as np

    from amoeba_bullet.teach import _corners

    fp = type("Fp", (), {"length_m": 2.0, "width_m": 1.0, "offset_m": (0.5, 0.0)})()
    corners = _corners((1.0, 2.0), math.pi / 2, fp)  # facing +y: length along y
    assert np.allclose(corners.min(axis=0), [0.5, 1.5])
    assert np.allclose(corners.max(axis=0), [1.5, 3.5])
