"""Library API: every value a caller can get wrong is a one-line UserInputError naming it."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scanner import EXCLUSION_BITS, LaserScanner, ScannerParams


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def two_link_body(cid):
    """A fixed box with two box links in front of and behind it, 0.3 m above the floor."""
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1], physicsClientId=cid)
    return p.createMultiBody(
        baseMass=0,
        baseCollisionShapeIndex=col,
        basePosition=[0, 0, 0.3],
        linkMasses=[0, 0],
        linkCollisionShapeIndices=[col, col],
        linkVisualShapeIndices=[-1, -1],
        linkPositions=[[0.3, 0, 0], [-0.3, 0, 0]],
        linkOrientations=[[0, 0, 0, 1]] * 2,
        linkInertialFramePositions=[[0, 0, 0]] * 2,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2,
        linkParentIndices=[0, 0],
        linkJointTypes=[p.JOINT_FIXED] * 2,
        linkJointAxis=[[0, 0, 1]] * 2,
        physicsClientId=cid,
    )


def ring_of_walls(cid, half=2.0):
    """Four walls around the origin, ``half`` metres away."""
    for center, ext in (
        ([half, 0, 0.5], [0.05, half, 0.5]),
        ([-half, 0, 0.5], [0.05, half, 0.5]),
        ([0, half, 0.5], [half, 0.05, 0.5]),
        ([0, -half, 0.5], [half, 0.05, 0.5]),
    ):
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=ext, physicsClientId=cid)
        p.createMultiBody(0, col, basePosition=center, physicsClientId=cid)


# ------------------------------------------------------------------------------- scanner
NAN, INF = math.nan, math.inf
BAD_PARAMS = [
    ({"beams": 0}, r"beams: expected an integer >= 1 \(got 0\)"),
    ({"beams": 2.0}, r"beams: expected an integer >= 1 \(got 2.0\)"),
    ({"layers": True}, r"layers: expected an integer >= 1 \(got True\)"),
    ({"fov_deg": NAN}, r"fov_deg: expected .* \(got nan\)"),
    ({"fov_deg": "90"}, r"fov_deg: expected .* \(got '90'\)"),
    ({"vertical_fov_deg": (1, 2, 3)}, r"vertical_fov_deg: expected .* \(got \(1, 2, 3\)\)"),
    ({"vertical_fov_deg": (NAN, 1)}, r"vertical_fov_deg: expected .* \(got \(nan, 1\)\)"),
    ({"vertical_fov_deg": (10, -10)}, r"vertical_fov_deg: expected \(lowest, highest\)"),
    ({"vertical_fov_deg": 15}, r"vertical_fov_deg: expected .* \(got 15\)"),
    ({"range_min_m": NAN}, r"range_min_m: expected a finite distance >= 0 m \(got nan\)"),
    ({"range_min_m": -0.1}, r"range_min_m: expected a finite distance >= 0 m \(got -0.1\)"),
    ({"range_max_m": INF}, r"range_max_m: expected a finite distance > range_min_m .*\(got inf\)"),
    ({"range_max_m": NAN}, r"range_max_m: expected .* \(got nan\)"),
    ({"range_max_m": 0.01}, r"range_max_m: expected .* \(got 0.01\)"),
    ({"rate_hz": NAN}, r"rate_hz: expected a finite rate > 0 Hz \(got nan\)"),
    ({"rate_hz": "10"}, r"rate_hz: expected a finite rate > 0 Hz \(got '10'\)"),
    ({"rate_hz": 0}, r"rate_hz: expected a finite rate > 0 Hz \(got 0\)"),
    ({"noise_std_m": NAN}, r"noise_std_m: expected a finite standard deviation >= 0 m \(got nan\)"),
    ({"noise_std_m": -1.0}, r"noise_std_m: expected .* \(got -1.0\)"),
    ({"threads": 1.5}, r"threads: expected an integer >= 0 \(0 = all cores\) \(got 1.5\)"),
    ({"threads": -1}, r"threads: expected an integer >= 0 .*\(got -1\)"),
    ({"z_band_m": (NAN, 1)}, r"z_band_m: expected .* \(got \(nan, 1\)\)"),
    ({"z_band_m": (0.5, 0.1)}, r"z_band_m: expected \(low, high\) .* \(got \(0.5, 0.1\)\)"),
    ({"z_band_m": (0.1,)}, r"z_band_m: expected .* \(got \(0.1,\)\)"),
    ({"sensor_height_m": NAN}, r"sensor_height_m: expected a finite height > 0 m \(got nan\)"),
    ({"sensor_height_m": 0.0}, r"sensor_height_m: expected a finite height > 0 m \(got 0.0\)"),
    ({"max_self_passes": -1}, r"max_self_passes: expected an integer >= 0 \(got -1\)"),
    ({"max_self_passes": 2.5}, r"max_self_passes: expected an integer >= 0 \(got 2.5\)"),
    ({"hit_bodies": 1}, r"hit_bodies: expected True or False \(got 1\)"),
]


@pytest.mark.parametrize("kw, message", BAD_PARAMS, ids=[str(kw) for kw, _ in BAD_PARAMS])
def test_bad_scanner_params(kw, message):
    with pytest.raises(UserInputError, match="^scanner " + message):
        ScannerParams(**kw)


def test_valid_scanner_params_still_accepted():
    ScannerParams()
    prm = ScannerParams(
        beams=np.int64(90),
        fov_deg=np.float64(180.0),
        vertical_fov_deg=[-10, 10.0],
        range_min_m=0,
        range_max_m=np.float32(5.0),
        z_band_m=np.array([0.0, 0.5]),
        max_self_passes=0,
        threads=2,
    )
    assert len(prm.directions()) == 90


def test_scanner_on_a_missing_client():
    with pytest.raises(
        UserInputError, match=r"^scanner client_id: expected .*connected .*\(got 77\)"
    ):
        LaserScanner(77)
    with pytest.raises(UserInputError, match=r"^scanner client_id: .*\(got '0'\)"):
        LaserScanner("0")


def test_scanner_on_a_closed_client():
    cid = p.connect(p.DIRECT)
    p.disconnect(cid)
    with pytest.raises(UserInputError, match=rf"^scanner client_id: .*\(got {cid}\)"):
        LaserScanner(cid)


BAD_MOUNTS = [
    ("mount", (999, -1), r": expected the id of a body in physics client \d+ \(got \(999, -1\)"),
    ("mount", ("{body}", 999), r": expected link_index -1 \(base\) or 0\.\.1 of body \d+ \(got"),
    ("mount", ("{body}", -2), r": expected link_index -1 \(base\) or 0\.\.1 .*, -2\)\)"),
    ("mount", ("{body}", 0.5), r": expected link_index .*, 0\.5\)\)"),
    ("mount", ("{body}",), r": expected a pair \(body_id, link_index\)"),
    ("mount", "{body}", r": expected a pair \(body_id, link_index\) \(got \d+\)"),
    ("exclude_bodies", [999], r"\[0\]: expected the id of a body .*\(got 999, no such body\)"),
    ("exclude_bodies", ["{body}", -1], r"\[1\]: expected the id of a body .*\(got -1,"),
    ("exclude_bodies", [("{body}", 2)], r"\[0\]: expected link_index -1 \(base\) or 0\.\.1"),
    ("exclude_bodies", [(999, 0)], r"\[0\]: expected the id of a body .*\(got \(999, 0\)"),
    ("exclude_bodies", ["1"], r"\[0\]: expected the id of a body .*\(got '1'\)$"),
    ("exclude_bodies", 5, r": expected a list of body ids .*\(got 5\)"),
    ("exclude_mount_body", "no", r": expected True or False \(got 'no'\)"),
    ("filter_excluded", 0, r": expected True or False \(got 0\)"),
    ("params", {"beams": 8}, r": expected a ScannerParams \(got \{'beams': 8\}\)"),
]


def _fill(value, body):
    if value == "{body}":
        return body
    if isinstance(value, (tuple, list)):
        return type(value)(_fill(v, body) for v in value)
    return value


@pytest.mark.parametrize("name, value, message", BAD_MOUNTS, ids=[str(c[:2]) for c in BAD_MOUNTS])
def test_bad_scanner_mount_and_exclusions(client, name, value, message):
    body = two_link_body(client)
    kw = {name: _fill(value, body)}
    if name == "exclude_mount_body":
        kw["mount"] = (body, 0)
    with pytest.raises(UserInputError, match=rf"^scanner {name}{message}"):
        LaserScanner(client, **kw)
    # refused before any collision filter group was set: rays that skip the bodies scanners
    # look through still hit the link
    skip = ~sum(EXCLUSION_BITS)
    res = p.rayTestBatch(
        [[0.3, 0, 2]], [[0.3, 0, 0]], collisionFilterMask=skip, physicsClientId=client
    )
    assert res[0][0] == body


def test_scanner_on_a_removed_body(client):
    body = two_link_body(client)
    p.removeBody(body, physicsClientId=client)
    with pytest.raises(UserInputError, match=rf"^scanner mount: .*\(got \({body}, -1\), no such"):
        LaserScanner(client, mount=(body, -1))


@pytest.mark.parametrize("link", [-1, 0, 1])
def test_mounted_scanner_on_a_real_body_and_link_scans(client, link):
    ring_of_walls(client)
    body = two_link_body(client)
    other = two_link_body(client)
    p.resetBasePositionAndOrientation(other, [0, 1.2, 0.3], [0, 0, 0, 1], physicsClientId=client)
    scanner = LaserScanner(
        client,
        ScannerParams(beams=72, hit_bodies=True),
        mount=(body, link),
        exclude_bodies=[(other, 0), np.int64(other)],
    )
    scan = scanner.scan()
    assert scan.n_points == 72  # every beam hits a wall, none the excluded bodies
    assert not np.isin(scan.hit_body, [body, other]).any()
    assert scan.origin_world[2] == pytest.approx(0.3)
    planar = LaserScanner(client, ScannerParams(beams=36)).scan(pose=(0.0, -1.0, 90.0))
    assert planar.n_points == 36
