"""Laser scanner: range accuracy, chunking under the batch limit, self-hits, noise, band."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pybullet as p
import pytest

import amoeba_bullet.scanner as scanner_module
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scanner import (
    MAX_RAYS_PER_BATCH,
    LaserScanner,
    ScannerParams,
    cast_rays,
    frame_matrix,
)


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def add_box(cid, center, half, yaw_deg=0.0):
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
    quat = p.getQuaternionFromEuler([0, 0, math.radians(yaw_deg)])
    return p.createMultiBody(0, col, basePosition=center, baseOrientation=quat, physicsClientId=cid)


def add_floor(cid):
    return add_box(cid, [0, 0, -0.05], [20, 20, 0.05])


def box_robot(cid, position):
    """A three-module box robot: centre base, front and rear links, a sensor link on top."""
    shapes = [
        p.createCollisionShape(p.GEOM_BOX, halfExtents=h, physicsClientId=cid)
        for h in ([0.3, 0.5, 0.15], [0.3, 0.5, 0.15], [0.05, 0.05, 0.05])
    ]
    return p.createMultiBody(
        baseMass=5.0,
        baseCollisionShapeIndex=shapes[0],
        basePosition=position,
        linkMasses=[2.0, 2.0, 0.1],
        linkCollisionShapeIndices=shapes,
        linkVisualShapeIndices=[-1, -1, -1],
        linkPositions=[[0.65, 0, 0.1], [-0.65, 0, 0.1], [0, 0, 0.3]],
        linkOrientations=[[0, 0, 0, 1]] * 3,
        linkInertialFramePositions=[[0, 0, 0]] * 3,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3,
        linkParentIndices=[0, 0, 0],
        linkJointTypes=[p.JOINT_FIXED] * 3,
        linkJointAxis=[[0, 0, 1]] * 3,
        physicsClientId=cid,
    )


def test_range_accuracy_against_known_box(client):
    # a wall 0.2 m thick, centred at (3.1, 0), rotated 20 deg about z
    add_box(client, [3.1, 0.0, 0.5], [0.1, 4.0, 1.0], yaw_deg=20)
    scanner = LaserScanner(client, ScannerParams(beams=360, fov_deg=360.0, range_max_m=8.0))
    scan = scanner.scan(pose=(0.0, 0.0, 0.0))
    normal = np.array([math.cos(math.radians(20)), math.sin(math.radians(20))])
    plane_d = np.dot(normal, [3.1, 0.0]) - 0.1  # near face: n . x = plane_d
    checked = 0
    for b, az in enumerate(scan.azimuth_deg):
        d = np.array([math.cos(math.radians(az)), math.sin(math.radians(az))])
        if abs(az) > 40:
            continue
        true_range = plane_d / np.dot(normal, d)
        assert scan.hit[0, b]
        assert abs(scan.ranges[0, b] - true_range) < 0.01
        checked += 1
    assert checked >= 60
    assert not scan.hit[0, np.abs(scan.azimuth_deg) > 170].any()
    assert np.all(np.isinf(scan.ranges[~scan.hit]))


def test_points_frames_agree(client):
    add_box(client, [2.0, 1.0, 0.5], [0.3, 0.3, 0.5])
    scanner = LaserScanner(client, ScannerParams(beams=90, layers=4, vertical_fov_deg=(-10, 10)))
    scan = scanner.scan(pose=(0.5, 0.5, 30.0))
    assert scan.n_points > 0
    assert np.allclose(
        scan.points_world, scan.points_sensor @ scan.rotation_world.T + scan.origin_world
    )
    assert np.allclose(np.linalg.norm(scan.points_sensor, axis=1), scan.ranges[scan.hit])
    assert np.allclose(scan.origin_world, [0.5, 0.5, 0.42])


@pytest.mark.parametrize(
    "n", [MAX_RAYS_PER_BATCH, MAX_RAYS_PER_BATCH + 1, 2 * MAX_RAYS_PER_BATCH + 5]
)
def test_cast_rays_chunks_at_batch_limit(client, n):
    add_box(client, [5.0, 0.0, 0.0], [0.5, 50.0, 50.0])
    start = np.zeros((n, 3))
    end = np.tile([10.0, 0.0, 0.0], (n, 1))
    end[:, 1] = np.linspace(-5, 5, n)
    bodies, links, frac = cast_rays(client, start, end, threads=0)
    assert len(bodies) == n and np.all(bodies >= 0)
    assert np.allclose(frac * np.linalg.norm(end, axis=1), 4.5 * np.linalg.norm(end, axis=1) / 10.0)


def test_exact_batch_size_scan_gets_every_ray(client):
    add_floor(client)  # every downward ray hits the floor
    params = ScannerParams(beams=1024, layers=16, vertical_fov_deg=(-60, -20))
    assert params.beams * params.layers == 16384
    scan = LaserScanner(client, params).scan(pose=(0.0, 0.0, 0.0))
    assert scan.hit.all()


@pytest.mark.parametrize("filter_excluded", [True, False])
def test_self_hits_excluded(client, monkeypatch, filter_excluded):
    add_floor(client)
    robot = box_robot(client, [0, 0, 0.2])
    wall = add_box(client, [4.0, 0.0, 0.5], [0.1, 5.0, 0.5])
    p.performCollisionDetection(physicsClientId=client)
    params = ScannerParams(beams=180, layers=8, vertical_fov_deg=(-30, 5), hit_bodies=True)
    mounted = LaserScanner(client, params, mount=(robot, 2), filter_excluded=filter_excluded)
    casts = []
    real = p.rayTestBatch
    monkeypatch.setattr(p, "rayTestBatch", lambda *a, **k: casts.append(len(a[0])) or real(*a, **k))
    scan = mounted.scan()
    monkeypatch.setattr(p, "rayTestBatch", real)
    # the filter skips the robot in one cast; without it, rays that hit it are cast again
    assert (len(casts) == 1) == filter_excluded and casts[0] == 180 * 8
    assert np.allclose(scan.origin_world, [0, 0, 0.5], atol=1e-6)
    assert not np.isin(scan.hit_body, [robot]).any()
    # the same rays with the robot gone see what the robot hid: same world
    bare = LaserScanner(client, params).scan(pose=(scan.origin_world, (0, 0, 0, 1)))
    assert np.isin(bare.hit_body, [robot]).any()  # the robot really is in the way
    p.removeBody(robot, physicsClientId=client)
    after = LaserScanner(client, params).scan(pose=(scan.origin_world, (0, 0, 0, 1)))
    assert np.array_equal(after.hit, scan.hit)
    assert np.allclose(after.ranges[after.hit], scan.ranges[scan.hit], atol=2e-3)
    assert (scan.hit_body == wall).any()


def test_hit_mask_without_body_ids_matches_the_body_ids(client):
    floor = add_floor(client)
    wall = add_box(client, [3.0, 0.0, 0.5], [0.1, 2.0, 0.5])
    params = ScannerParams(beams=360, layers=4, vertical_fov_deg=(-10, 10))
    pose = ([0.0, 0.0, 0.4], (0, 0, 0, 1))
    plain = LaserScanner(client, params).scan(pose=pose)
    full = LaserScanner(client, replace(params, hit_bodies=True)).scan(pose=pose)
    assert plain.hit_body is None  # body ids only when asked for
    # the mask read from the fractions alone is the one the body ids give
    assert 0 < plain.hit.sum() < plain.hit.size
    assert np.array_equal(plain.hit, full.hit_body >= 0)
    assert set(np.unique(full.hit_body[full.hit])) <= {floor, wall}
    assert np.array_equal(plain.ranges, full.ranges)
    assert np.array_equal(plain.points_world, full.points_world)


SCAN_FIELDS = ("ranges", "hit", "hit_body", "points_sensor", "points_world", "planar_points")
# without the C module the next test fails, naming it; these compare it with numpy
needs_c = pytest.mark.skipif(scanner_module._raycast is None,
                             reason="amoeba_bullet._raycast is not built")


def test_compiled_scan_steps_are_built():
    # setup.py builds them wherever a C compiler is (the README's install): a failed build
    # would leave every scan on the numpy steps without a word
    assert scanner_module._raycast is not None, (
        "amoeba_bullet._raycast is not built: reinstall with a C compiler (pip install -e .)"
    )


@needs_c
@pytest.mark.parametrize(
    "params, pose, seed",
    [
        (ScannerParams(beams=360), (0.3, -0.2, 20.0), None),  # planar, misses behind
        (ScannerParams(beams=360, noise_std_m=0.03), (0.3, -0.2, 20.0), 5),
        (ScannerParams(beams=240, layers=16, vertical_fov_deg=(-30, 15), hit_bodies=True),
         (0.0, 0.0, -35.0), None),  # floor, slab and block: the band picks some
        (ScannerParams(beams=200, layers=8, noise_std_m=0.01, range_max_m=2.5),
         ([0.1, 0.2, 0.35], p.getQuaternionFromEuler([0.2, -0.15, 1.0])), 9),  # tilted
    ],
)
def test_compiled_and_numpy_steps_give_the_same_scan(client, params, pose, seed):
    add_floor(client)
    add_box(client, [2.0, 0.0, 0.6], [0.5, 0.5, 0.05])
    add_box(client, [-2.0, 0.5, 0.2], [0.1, 0.5, 0.2], yaw_deg=25)
    add_box(client, [0.5, 2.2, 0.5], [1.5, 0.1, 0.5])
    scanner = LaserScanner(client, params)
    rng = None if seed is None else np.random.default_rng(seed)
    fast = scanner.scan(rng=rng, pose=pose)
    scanner._compiled = False
    rng = None if seed is None else np.random.default_rng(seed)
    slow = scanner.scan(rng=rng, pose=pose)
    assert 0 < fast.hit.sum() < fast.hit.size
    assert 0 < len(fast.planar_points) <= fast.n_points
    for name in SCAN_FIELDS:
        a, b = getattr(fast, name), getattr(slow, name)
        if b is None:
            assert a is None, name
            continue
        # the same bits: a run does not depend on whether the C steps were built
        assert a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b), name
    assert np.array_equal(fast.origin_world, slow.origin_world)
    assert np.array_equal(fast.rotation_world, slow.rotation_world)


@needs_c
def test_compiled_steps_check_their_inputs():
    rc = scanner_module._raycast
    result = [(3, -1, 0.5, (0, 0, 0), (0, 0, 1)), (-1, -1, 1.0, (0, 0, 0), (0, 0, 0))]
    dist, hit = np.empty(2), np.empty(2, dtype=bool)
    assert rc.read(result, dist, hit, None, 10.0, 0.1) == 1
    assert np.array_equal(dist, [5.1, 10.1]) and np.array_equal(hit, [True, False])
    with pytest.raises(RuntimeError, match="returned 2 results for 3 rays"):
        rc.read(result, np.empty(3), np.empty(3, dtype=bool), None, 1.0, 0.0)
    with pytest.raises(RuntimeError, match="result 1 is not a"):
        rc.read([result[0], 0.5], dist, hit, None, 1.0, 0.0)
    with pytest.raises(RuntimeError, match="result 0: the hit fraction is not a float"):
        rc.read([(3, -1, 1, (0, 0, 0), (0, 0, 1))] * 2, dist, hit, None, 1.0, 0.0)
    with pytest.raises(RuntimeError, match="result 1: the body id is not an int"):
        rc.read([result[0], (None, -1, 1.0, 0, 0)], dist, hit, np.empty(2, np.int64), 1.0, 0.0)
    with pytest.raises(ValueError, match="read: hit"):
        rc.read(result, dist, np.empty(2), None, 1.0, 0.0)
    assert rc.read(result, dist, hit, None, 10.0, 0.1) == 1  # the failed calls wrote on
    frame = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]])
    dirs = np.array([[1.0, 0, 0], [0, 1, 0]])
    out = [np.empty(2), np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 2))]
    assert rc.points(dist, hit, dirs, frame, None, 0.1, 10.1, -1.0, 1.0, *out) == 1
    assert np.array_equal(out[0], [5.1, np.inf]) and np.array_equal(out[2], [[5.1, 0, 0]])
    with pytest.raises(ValueError, match="1 hits in the hit mask, 2 expected"):
        rc.points(dist, hit, dirs, frame, None, 0.1, 10.1, -1.0, 1.0, np.empty(2),
                  np.empty((2, 3)), np.empty((2, 3)), np.empty((2, 2)))
    with pytest.raises(ValueError, match="points: frame"):
        rc.points(dist, hit, dirs, frame[:3], None, 0.1, 10.1, -1.0, 1.0, *out)
    # the ray ends in the world: the same bits as the numpy sum, for any frame
    rng = np.random.default_rng(4)
    pts = rng.normal(size=(50, 3)) * 7.0
    tilted = frame_matrix(rng.normal(size=3), p.getQuaternionFromEuler(rng.normal(size=3)))
    ends = np.empty((50, 3))
    rc.ends(pts, tilted, ends)
    assert np.array_equal(ends, scanner_module.to_world(pts, tilted))
    assert np.allclose(ends, pts @ tilted[:3] + tilted[3], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="ends: out"):
        rc.ends(pts, tilted, np.empty((49, 3)))
    # types, layouts and writability are checked, not only sizes
    with pytest.raises(ValueError, match="ends: points: expected float64 items, got .*'l'"):
        rc.ends(np.ones((2, 3), np.int64), tilted, np.empty((2, 3)))
    with pytest.raises(ValueError, match="read: dist: expected float64 items, got .*'f'"):
        rc.read(result, np.empty(2, np.float32), hit, None, 1.0, 0.0)
    with pytest.raises(ValueError, match="read: bodies: expected int64 items"):
        rc.read(result, dist, hit, np.empty(2), 1.0, 0.0)
    with pytest.raises(ValueError, match="ends: out: expected a C-contiguous, writable array"):
        rc.ends(pts, tilted, np.empty((3, 50)).T)
    frozen = np.empty((50, 3))
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="ends: out: expected a C-contiguous, writable array"):
        rc.ends(pts, tilted, frozen)


def test_exclude_link_pairs_only(client):
    add_floor(client)
    robot = box_robot(client, [0, 0, 0.2])
    p.performCollisionDetection(physicsClientId=client)
    params = ScannerParams(beams=180, layers=8, vertical_fov_deg=(-30, 5), hit_bodies=True)
    only_front = LaserScanner(client, params, exclude_bodies=[(robot, 0)])
    scan = only_front.scan(pose=([0, 0, 0.5], (0, 0, 0, 1)))
    assert (scan.hit_body == robot).any()  # base and rear still seen
    front = scan.azimuth_deg[np.abs(scan.azimuth_deg) < 20]
    assert len(front)


def test_mount_follows_the_link(client):
    robot = box_robot(client, [1.0, 2.0, 0.2])
    quat = p.getQuaternionFromEuler([0, 0, math.radians(90)])
    p.resetBasePositionAndOrientation(robot, [1.0, 2.0, 0.2], quat, physicsClientId=client)
    scan = LaserScanner(client, ScannerParams(beams=8), mount=(robot, 2)).scan()
    assert np.allclose(scan.origin_world, [1.0, 2.0, 0.5], atol=1e-6)
    assert np.allclose(scan.rotation_world[:, 0], [0, 1, 0], atol=1e-6)  # x forward now +y


def test_noise_only_through_generator(client):
    add_box(client, [3.0, 0.0, 0.5], [0.1, 5.0, 1.0])
    params = ScannerParams(beams=90, fov_deg=90, noise_std_m=0.02)
    scanner = LaserScanner(client, params)
    clean1, clean2 = scanner.scan(pose=(0, 0, 0)), scanner.scan(pose=(0, 0, 0))
    assert np.array_equal(clean1.ranges, clean2.ranges)
    a = scanner.scan(rng=np.random.default_rng(1), pose=(0, 0, 0))
    b = scanner.scan(rng=np.random.default_rng(1), pose=(0, 0, 0))
    c = scanner.scan(rng=np.random.default_rng(2), pose=(0, 0, 0))
    assert np.array_equal(a.ranges, b.ranges) and not np.array_equal(a.ranges, c.ranges)
    err = a.ranges[a.hit] - clean1.ranges[clean1.hit]
    assert 0.01 < err.std() < 0.03


@pytest.mark.parametrize("enclosed", [True, False])
def test_noisy_points_lie_on_their_noisy_ranges(client, enclosed):
    # four walls all round (every beam returns) or one wall ahead (some beams see nothing)
    add_box(client, [3.0, 0.0, 0.5], [0.1, 5.0, 1.0])
    if enclosed:
        add_box(client, [-3.0, 0.0, 0.5], [0.1, 5.0, 1.0])
        add_box(client, [0.0, 3.0, 0.5], [5.0, 0.1, 1.0])
        add_box(client, [0.0, -3.0, 0.5], [5.0, 0.1, 1.0])
    params = ScannerParams(beams=120, noise_std_m=0.05)
    scan = LaserScanner(client, params).scan(rng=np.random.default_rng(3), pose=(0.2, 0.1, 15))
    clean = LaserScanner(client, params).scan(pose=(0.2, 0.1, 15))
    assert scan.hit.all() == enclosed and np.array_equal(scan.hit, clean.hit)
    r = scan.ranges[scan.hit]
    assert np.all((r >= params.range_min_m) & (r <= params.range_max_m))
    assert 0.02 < np.std(r - clean.ranges[clean.hit]) < 0.08
    assert np.allclose(np.linalg.norm(scan.points_sensor, axis=1), r)
    assert np.allclose(
        scan.points_world, scan.points_sensor @ scan.rotation_world.T + scan.origin_world
    )
    assert len(scan.planar_points) == scan.n_points  # walls span the whole height band


def test_planar_points_use_the_height_band(client):
    add_floor(client)
    add_box(client, [2.0, 0.0, 0.6], [0.5, 0.5, 0.05])  # slab, underside 0.55 m: not an obstacle
    add_box(client, [-2.0, 0.0, 0.2], [0.1, 0.5, 0.2])  # low block, top 0.4 m: obstacle
    params = ScannerParams(beams=360, layers=16, vertical_fov_deg=(-30, 15))
    scan = LaserScanner(client, params).scan(pose=(0, 0, 0))
    z = scan.points_world[:, 2]
    assert (z > 0.5).any() and (np.abs(z) < 1e-3).any()  # slab and floor were seen
    pts = scan.planar_points
    assert len(pts) and np.all(pts[:, 0] < -1.8)  # only the low block
    assert scan.sector_min_ranges(4)[0] < 2.0  # sector [-180, -90) ... block behind
    # each planar point's height is its own hit's z, in the same order
    h = scan.planar_heights_m
    assert h.shape == (len(pts),) and ((h >= 0.03) & (h <= 0.45)).all()
    hits = {tuple(q) for q in scan.points_world.round(9)}
    assert all((x, y, z) in hits for (x, y), z in zip(pts.round(9), h.round(9), strict=True))
    assert len(np.unique(h.round(6))) > 1  # several layers hit the block


def test_noisy_floor_returns_are_no_obstacles(client):
    # the bullet engine's layers: the -45 deg one meets the floor 0.42 m away, and with 2 cm
    # range noise its floor returns rise into the body band unless they are told apart
    add_floor(client)
    add_box(client, [-2.0, 0.0, 0.1], [0.1, 0.5, 0.1])  # a 0.2 m block
    params = ScannerParams(beams=360, layers=10, vertical_fov_deg=(-45.0, 0.0),
                           noise_std_m=0.02)
    scanner = LaserScanner(client, params)
    rng = np.random.default_rng(3)
    phantoms = 0
    for _ in range(20):
        scan = scanner.scan(rng=rng, pose=(0, 0, 0))
        z = scan.points_world[:, 2]
        band = (z >= 0.03) & (z <= 0.45)
        assert (band & (np.hypot(*scan.points_world[:, :2].T) < 1.5)).any()  # floor, raised
        pts = scan.planar_points
        phantoms += int(np.count_nonzero(pts[:, 0] > -1.7))
        assert np.count_nonzero(pts[:, 0] < -1.8) > 20  # the block is still there
        assert scan.planar_heights_m.shape == (len(pts),)
        assert scan.noise_std_m == 0.02
    assert phantoms == 0
    # without noise no hit is tested against the floor: the same points as the band
    clean = scanner.scan(pose=(0, 0, 0))
    z = clean.points_world[:, 2]
    assert clean.noise_std_m == 0.0
    assert len(clean.planar_points) == np.count_nonzero((z >= 0.03) & (z <= 0.45))


def test_params_validation():
    with pytest.raises(UserInputError, match="beams"):
        ScannerParams(beams=0)
    with pytest.raises(UserInputError, match="range_max_m"):
        ScannerParams(range_min_m=5.0, range_max_m=1.0)
    with pytest.raises(UserInputError, match="noise_std_m"):
        ScannerParams(noise_std_m=-1.0)
    with pytest.raises(UserInputError, match=r"hit_bodies: expected True or False \(got 'yes'\)"):
        ScannerParams(hit_bodies="yes")
    assert ScannerParams(rate_hz=20).period_s == 0.05
    assert len(ScannerParams(beams=10, layers=3).directions()) == 30


def test_frame_matrix_matches_bullet():
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        t = rng.uniform(-3, 3, size=3)
        rot = np.array(p.getMatrixFromQuaternion(q.tolist())).reshape(3, 3)
        pts = rng.uniform(-1, 1, size=(7, 3))
        frame = frame_matrix(t, q)
        assert np.allclose(np.c_[pts, np.ones(7)] @ frame, pts @ rot.T + t)


def test_readme_table_lists_every_scanner_field_with_its_default():
    import ast
    import dataclasses
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    rows = {}
    table = text.split("| `ScannerParams` field |", 1)[1].split("\n\n", 1)[0]
    for line in table.splitlines():
        m = re.match(r"\| (`[a-z_]+`(?:, `[a-z_]+`)*) \| ([^|]+) \|", line)
        if m:
            names = re.findall(r"`([a-z_]+)`", m.group(1))
            values = [v.strip() for v in re.split(r",\s*(?![^()]*\))", m.group(2))]
            rows.update(zip(names, values, strict=True))
    for f in dataclasses.fields(ScannerParams):
        assert f.name in rows, f"README scanner table lacks {f.name}"
        documented = ast.literal_eval(rows[f.name])
        assert documented == f.default, f"README: {f.name} = {documented}, code {f.default}"


def test_filtered_robot_still_collides(client):
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    add_floor(client)
    robot = box_robot(client, [0, 0, 0.2])
    LaserScanner(client, ScannerParams(beams=36), mount=(robot, 2))  # sets the robot's group
    for _ in range(240):
        p.stepSimulation(physicsClientId=client)
    z = p.getBasePositionAndOrientation(robot, physicsClientId=client)[0][2]
    assert z == pytest.approx(0.15, abs=0.01)  # resting on the floor, not through it
