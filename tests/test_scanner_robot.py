"""The simulation's scanner on the AMOEBA-I robot: the rays skip the robot's links before
any shape test, the scan and the physics stay what they are without that skip."""

from __future__ import annotations

import time
from contextlib import nullcontext

import numpy as np
import pybullet as p
import pytest

from amoeba_bullet.engines import BulletContext, scanner_params
from amoeba_bullet.scanner import LaserScanner
from amoeba_bullet.simulation import load_scene


@pytest.fixture(scope="module")
def context():
    ctx = BulletContext(load_scene("narrow-passage"))
    yield ctx
    ctx.close()


def _scanner(ctx) -> LaserScanner:
    return LaserScanner(ctx.world.client, scanner_params(),
                        mount=(ctx.robot.body, ctx.robot.laser_link))


def _drive(ctx, scanner=None):
    """Drive 0.6 m and turn, scanning at every control update when a scanner is given;
    the base pose and arm angles at the end."""
    ctx.reset()
    robot = ctx.robot
    if scanner is not None:
        robot.on_control.append(lambda _: scanner.scan())
    x, y, _ = robot.pose()
    robot.drive_segment((x + 0.6, y + 0.1), timeout_s=6.0)
    robot.turn_to(0.8, timeout_s=4.0)
    robot.on_control.clear()
    pos, orn = p.getBasePositionAndOrientation(robot.body, physicsClientId=ctx.world.client)
    return pos, orn, robot.arm_angles().tolist(), ctx.world.sim_time_s


def test_scans_do_not_change_the_physics(context):
    """The skip changes collision masks only of links that touch nothing: the same drive
    with a scan at every control update ends in the same pose, bit for bit."""
    plain = _drive(context)
    scanned = _drive(context, _scanner(context))
    assert plain == scanned


def test_the_skip_gives_the_same_scan(context, monkeypatch):
    context.reset()
    context.world.step(30)
    scanner = _scanner(context)
    fast = scanner.scan()
    monkeypatch.setattr(scanner, "skipping_excluded", nullcontext)
    slow = scanner.scan()
    assert np.array_equal(fast.ranges, slow.ranges)
    assert np.array_equal(fast.points_world, slow.points_world)
    assert len(fast.planar_points) > 100  # the walls are seen


def test_the_skip_makes_the_scan_cheaper(context, monkeypatch):
    """The rays start among the robot's links; skipped before their shapes are tested,
    they cost far less (CPU time, interleaved, a physics step before each scan: a link
    put back by a skip is cheap for rays until the next step; best of five each)."""
    context.reset()
    context.world.step(30)
    scanner = _scanner(context)
    skip, keep = [], []
    for _ in range(5):
        context.world.step(1)
        c = time.process_time()
        scanner.scan()
        skip.append(time.process_time() - c)
        context.world.step(1)
        with monkeypatch.context() as m:
            m.setattr(scanner, "skipping_excluded", nullcontext)
            c = time.process_time()
            scanner.scan()
            keep.append(time.process_time() - c)
    assert min(skip) < 0.6 * min(keep)


def test_masks_are_restored_after_a_scan(context):
    """After scans the robot collides with a dynamic body (Bullet's default group, the
    rays' own) as before: a box dropped on the centre module rests on it."""
    context.reset()
    cid = context.world.client
    scanner = _scanner(context)
    for _ in range(3):
        scanner.scan()
    x, y, _ = context.robot.pose()
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.05, 0.05, 0.05], physicsClientId=cid)
    box = p.createMultiBody(0.5, col, basePosition=[x + 0.15, y, 0.6], physicsClientId=cid)
    try:
        context.world.step(120)
        z = p.getBasePositionAndOrientation(box, physicsClientId=cid)[0][2]
        assert z > 0.2  # on the robot (its top is 0.25 m), not through it to the floor
    finally:
        p.removeBody(box, physicsClientId=cid)


def test_a_level_scan_leaves_the_masks_alone(context, monkeypatch):
    """A level scan from the top of the robot crosses none of its links: by default it
    does not pay for changing their masks; asked to, it does."""
    from amoeba_bullet.scanner import ScannerParams

    context.reset()
    cid, robot = context.world.client, context.robot
    calls = []
    real = p.setCollisionFilterGroupMask
    level = LaserScanner(cid, ScannerParams(beams=360), mount=(robot.body, robot.laser_link))
    forced = LaserScanner(cid, ScannerParams(beams=360), mount=(robot.body, robot.laser_link),
                          prune_excluded=True)
    monkeypatch.setattr(p, "setCollisionFilterGroupMask",
                        lambda *a, **k: calls.append(a) or real(*a, **k))
    a = level.scan()
    assert calls == []
    b = forced.scan()
    assert calls and np.array_equal(a.ranges, b.ranges)


def test_prune_excluded_must_be_a_bool_or_none(context):
    from amoeba_bullet.errors import UserInputError

    with pytest.raises(UserInputError, match=r"prune_excluded: expected True, False or None"):
        LaserScanner(context.world.client, scanner_params(), prune_excluded="yes")
