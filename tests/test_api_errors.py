"""Library API: every value a caller can get wrong is a one-line UserInputError naming it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.pointcloud import Cloud, read_cloud, voxel_downsample, write_cloud
from amoeba_bullet.robot import Robot
from amoeba_bullet.scanner import EXCLUSION_BITS, LaserScanner, ScannerParams
from amoeba_bullet.scene.model import Scene
from amoeba_bullet.world import World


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


# ---------------------------------------------------------------------------- point clouds
Z3 = np.zeros((1, 3))
BAD_CLOUDS = [
    (
        (np.zeros((6, 2)), np.zeros(4), np.zeros(4)),
        r"points: expected an \(N, 3\) array \(got shape \(6, 2\)\)",
    ),
    ((np.zeros(3), [0], [0.0]), r"points: expected an \(N, 3\) array \(got shape \(3,\)\)"),
    ((np.zeros((2, 3, 1)), [0, 0], [0, 0]), r"points: expected .* \(got shape \(2, 3, 1\)\)"),
    (
        (np.zeros((4, 3)), np.zeros(3), np.zeros(4)),
        r"scan_index: expected shape \(4,\), one value per point \(got shape \(3,\)\)",
    ),
    ((Z3, [0], np.zeros((1, 1))), r"time_s: expected shape \(1,\).* \(got shape \(1, 1\)\)"),
    (
        ([[0, 0, 0], [NAN, 1, 2]], [0, 0], [0, 0]),
        r"points: expected finite values \(got \[nan, 1.0, 2.0\] at index 1\)",
    ),
    ((Z3, [0], [INF]), r"time_s: expected finite values \(got inf at index 0\)"),
    ((Z3, [0.5], [0]), r"scan_index: expected integers \(got 0.5 at index 0\)"),
    ((Z3, [2**40], [0]), r"scan_index: expected integers in \[-2147483648, 2147483647\]"),
    ((Z3, ["a"], [0]), r"scan_index: expected an array of numbers \(got \['a'\]\)"),
    ((Z3, [True], [0]), r"scan_index: expected an array of numbers \(got \[True\]\)"),
    (([[0, 0, 0], [1, 2]], [0, 0], [0, 0]), r"points: expected an array of numbers"),
    ((None, [], []), r"points: expected an array of numbers \(got None\)"),
]


@pytest.mark.parametrize("args, message", BAD_CLOUDS, ids=[m[:40] for _, m in BAD_CLOUDS])
def test_bad_cloud_arrays(args, message):
    with pytest.raises(UserInputError, match="^Cloud " + message):
        Cloud(*args)


def test_valid_clouds_still_accepted():
    assert len(Cloud([], [], [])) == 0 and Cloud([], [], []).points.shape == (0, 3)
    c = Cloud([[0, 0, 0], [1, 2, 3]], np.array([0.0, 4.0]), np.array([0, 1]))
    assert c.scan_index.dtype == np.int32 and c.scan_index.tolist() == [0, 4]
    assert c.time_s.dtype == np.float64 and c.points.dtype == np.float64


CLOUD = Cloud([[0.01, 0.01, 0.01], [0.02, 0.03, 0.04], [0.5, 0.5, 0.5]], [0, 3, 1], [0, 0.3, 0.1])
BAD_VOXELS = [
    (NAN, r"voxel size: expected a finite length > 0 m \(got nan\)"),
    (INF, r"voxel size: expected a finite length > 0 m \(got inf\)"),
    ("0.1", r"voxel size: expected a finite length > 0 m \(got '0.1'\)"),
    (True, r"voxel size: expected a finite length > 0 m \(got True\)"),
    (-0.1, r"voxel size: expected a finite length > 0 m \(got -0.1\)"),
    (0.0, r"voxel size: expected a finite length > 0 m \(got 0.0\)"),
    (1e-300, r"voxel size: expected a length of at least 1.08e-19 m for this cloud \(got 1e-300\)"),
]


@pytest.mark.parametrize("voxel, message", BAD_VOXELS, ids=[repr(v) for v, _ in BAD_VOXELS])
def test_bad_voxel_sizes(voxel, message):
    with pytest.raises(UserInputError, match="^" + message):
        voxel_downsample(CLOUD, voxel)


def test_voxel_downsample_of_something_else():
    with pytest.raises(UserInputError, match=r"^voxel_downsample: expected a Cloud \(got array"):
        voxel_downsample(np.zeros((3, 3)), 0.1)
    with pytest.raises(UserInputError, match=r"^write_cloud: expected a Cloud \(got \[\]\)"):
        write_cloud([], "c.ply")
    assert len(voxel_downsample(CLOUD, np.float32(0.1))) == 2
    assert len(voxel_downsample(CLOUD, 1)) == 1


@pytest.fixture(scope="module")
def good_files(tmp_path_factory):
    """A binary and an ascii file of each format, each of 50 points."""
    folder = tmp_path_factory.mktemp("clouds")
    rng = np.random.default_rng(1)
    cloud = Cloud(rng.uniform(-5, 5, (50, 3)), np.repeat(np.arange(5), 10), np.zeros(50))
    files = {}
    for ext in (".ply", ".pcd"):
        for binary in (True, False):
            name = f"{'bin' if binary else 'ascii'}{ext}"
            files[name] = write_cloud(cloud, folder / name, binary=binary).read_bytes()
    return cloud, files


def _cut_header(data: bytes) -> bytes:
    return data[: data.index(b"\n", 20)]  # the first line or two


def _header_only(data: bytes) -> bytes:
    last = b"end_header" if data.startswith(b"ply") else b"DATA"
    return data[: data.index(b"\n", data.index(last)) + 1]


CORRUPTIONS = {
    "not a cloud": (lambda d: b"this is not a cloud\n", r"expected a (PLY|PCD) point cloud header"),
    "empty file": (lambda d: b"", r"expected a point cloud \(got an empty file, 0 bytes\)"),
    "header cut": (_cut_header, r"expected a (PLY|PCD) point cloud header \(no"),
    "no data": (
        _header_only,
        r"expected \d+ (values|data bytes) for the 50 points its header .* \(got 0; .*cut short\)",
    ),
    "data cut": (
        lambda d: d[:-7],
        r"expected \d+ (values|data bytes) for the 50 points its header .* \(got \d+; .*cut short",
    ),
}


@pytest.mark.parametrize("name", ["bin.ply", "ascii.ply", "bin.pcd", "ascii.pcd"])
@pytest.mark.parametrize("corruption", list(CORRUPTIONS))
def test_corrupt_cloud_files(tmp_path, good_files, name, corruption):
    cut, message = CORRUPTIONS[corruption]
    path = tmp_path / name
    path.write_bytes(cut(good_files[1][name]))
    with pytest.raises(UserInputError, match=rf"^cloud file '.*{name}': {message}"):
        read_cloud(path)


@pytest.mark.parametrize("name", ["bin.ply", "ascii.ply", "bin.pcd", "ascii.pcd"])
def test_good_cloud_files_still_read(tmp_path, good_files, name):
    cloud, files = good_files
    path = tmp_path / name
    path.write_bytes(files[name])
    back = read_cloud(path)
    assert np.allclose(back.points, cloud.points, atol=1e-5)
    assert np.array_equal(back.scan_index, cloud.scan_index)


def test_a_cloud_file_without_coordinates(tmp_path):
    path = tmp_path / "c.ply"
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float intensity\nend_header\n1\n"
    )
    with pytest.raises(
        UserInputError, match=r"c.ply': expected x, y and z fields \(got intensity\)"
    ):
        read_cloud(path)


EMPTY_FILES = {
    "empty.ply": "ply\nformat ascii 1.0\ncomment no points\nelement vertex 0\n"
    "property double x\nproperty double y\nproperty double z\nend_header\n",
    "empty-bin.ply": "ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
    "property float x\nproperty float y\nproperty float z\nproperty int scan_index\nend_header\n",
    "empty.pcd": "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA binary\n",
}


@pytest.mark.parametrize("name", list(EMPTY_FILES))
def test_a_valid_file_of_no_points_reads_as_an_empty_cloud(tmp_path, name):
    path = tmp_path / name
    path.write_text(EMPTY_FILES[name])
    cloud = read_cloud(path)
    assert len(cloud) == 0 and cloud.points.shape == (0, 3)
    # an empty cloud is not written (open3d would write no points): a clear error instead
    with pytest.raises(UserInputError, match="the cloud has no points, nothing to write"):
        write_cloud(cloud, tmp_path / f"again-{name}")


def test_a_cloud_file_open3d_cannot_decode(tmp_path):
    """Header and size check out, the (compressed) data does not: open3d only warns."""
    path = tmp_path / "c.pcd"
    path.write_bytes(
        b"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        b"WIDTH 50\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 50\nDATA binary_compressed\n"
        + (4).to_bytes(4, "little")
        + (600).to_bytes(4, "little")
        + b"junk"
    )
    with pytest.raises(
        UserInputError, match=r"c.pcd': expected the 50 points its header declares \(open3d read 0"
    ):
        read_cloud(path)
    path.write_bytes(path.read_bytes()[:-2])
    with pytest.raises(UserInputError, match=r"c.pcd': expected 12 data bytes .* \(got 10;"):
        read_cloud(path)


# ----------------------------------------------------------------------------------- robot
@pytest.fixture(scope="module")
def world():
    w = World()
    yield w
    w.close()


BAD_STARTS = [
    (
        {"start_xy": (5,)},
        r"start_xy: expected two finite numbers \(x, y\) in metres \(got \(5,\)\)",
    ),
    ({"start_xy": (1, 2, 3)}, r"start_xy: expected two finite numbers .* \(got \(1, 2, 3\)\)"),
    ({"start_xy": (NAN, 1.0)}, r"start_xy: expected two finite numbers .* \(got \(nan, 1.0\)\)"),
    ({"start_xy": ("1", 2)}, r"start_xy: expected two finite numbers .* \(got \('1', 2\)\)"),
    ({"start_xy": 5.0}, r"start_xy: expected two finite numbers .* \(got 5.0\)"),
    ({"start_xy": (True, 0)}, r"start_xy: expected two finite numbers .* \(got \(True, 0\)\)"),
    ({"start_yaw": "T"}, r"start_yaw: expected a finite angle in radians \(got 'T'\)"),
    ({"start_yaw": INF}, r"start_yaw: expected a finite angle in radians \(got inf\)"),
    ({"start_yaw": None}, r"start_yaw: expected a finite angle in radians \(got None\)"),
]


@pytest.mark.parametrize("kw, message", BAD_STARTS, ids=[str(kw) for kw, _ in BAD_STARTS])
def test_bad_robot_start(world, kw, message):
    bodies = p.getNumBodies(physicsClientId=world.client)
    with pytest.raises(UserInputError, match="^robot " + message):
        Robot(world, **kw)
    assert p.getNumBodies(physicsClientId=world.client) == bodies  # nothing was loaded


def test_the_reported_robot_call():
    w = World()
    try:
        with pytest.raises(UserInputError, match=r"^robot start_xy: .*\(got \(5,\)\)"):
            Robot(w, (5,), 0.0, "T")
    finally:
        w.close()


def test_robot_start_as_numpy_values(world):
    robot = Robot(world, np.array([1.0, 2.0]), np.float64(0.5), "T")
    pos, quat = p.getBasePositionAndOrientation(robot.body, physicsClientId=world.client)
    assert pos[:2] == pytest.approx((1.0, 2.0))
    assert p.getEulerFromQuaternion(quat)[2] == pytest.approx(0.5)
    p.removeBody(robot.body, physicsClientId=world.client)


# ----------------------------------------------------------------------------------- scene
BAD_GENERATORS = [
    ({"rooms": "x"}, r"generator.rooms: expected a list of 2 integers \(got 'x'\)"),
    ({"rooms": [2, "2"]}, r"generator.rooms: expected a list of 2 integers \(got \[2, '2'\]\)"),
    ({"rooms": [2, 1.5]}, r"generator.rooms: expected a list of 2 integers \(got \[2, 1.5\]\)"),
    ({"rooms": [2, 2, 2]}, r"generator.rooms: expected a list of 2 integers"),
    ({"rooms": [1, 1]}, r"generator.rooms: expected \[cols, rows\] with at least 2 rooms"),
    ({"extent": [NAN, 6]}, r"generator.extent\[0\]: expected a finite number \(got nan\)"),
    ({"extent": 10}, r"generator.extent: expected a list of 2 numbers \(got 10\)"),
    ({"n_slabs": "3"}, r"generator.n_slabs: expected an integer \(got '3'\)"),
    ({"n_slabs": 1.5}, r"generator.n_slabs: expected an integer \(got 1.5\)"),
    ({"n_slabs": True}, r"generator.n_slabs: expected an integer \(got True\)"),
    ({"wall_height": "tall"}, r"generator.wall_height: expected a finite number \(got 'tall'\)"),
    ({"rubble_density": INF}, r"generator.rubble_density: expected a finite number \(got inf\)"),
    ({"rubble_density": -1}, r"generator.rubble_density: expected .* >= 0 \(got -1\)"),
    ({"start_goal": 3}, r"generator.start_goal: expected a string \(got 3\)"),
    ({"footprint_d_m": [2.56]}, r"generator.footprint_d_m: expected a list of 2 numbers"),
    ({"footprint_d_m": [2.56, 1.5]}, r"generator: footprints: no d-only gap width exists"),
    ({"seed": "7"}, r"generator.seed: expected an integer >= 0 \(got '7'\)"),
    ({"kind": "castle"}, r"generator.kind: expected 'collapsed_building' \(got 'castle'\)"),
]


@pytest.mark.parametrize("gen, message", BAD_GENERATORS, ids=[str(g) for g, _ in BAD_GENERATORS])
def test_bad_generator_parameters(gen, message):
    data = {"name": "s", "size": [10, 6], "generator": {"seed": 7, **gen}}
    with pytest.raises(UserInputError, match="^" + message):
        Scene.from_dict(data, Path("."))


def test_the_reported_generator_call():
    data = dict(name="s", size=[10, 6], generator={"seed": 7, "rooms": "x"})
    with pytest.raises(UserInputError, match=r"^generator.rooms: .*\(got 'x'\)$"):
        Scene.from_dict(data, Path("."))


def test_valid_generator_parameters_still_accepted():
    gen = {"seed": 7, "rooms": [2, 1], "wall_height": 2, "n_slabs": 1, "start_goal": "rooms"}
    scene = Scene.from_dict({"name": "s", "size": [10, 6], "generator": gen}, Path("."))
    assert scene.generated is not None and scene.start is not None and scene.goal is not None
    assert scene.generator == gen  # kept as given, for saving


def test_read_cloud_drops_the_nan_points_of_a_non_dense_cloud(tmp_path):
    path = tmp_path / "nan.pcd"
    path.write_text("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                    "COUNT 1 1 1\nWIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\n"
                    "DATA ascii\n0 0 0\nnan nan nan\n1 2 3\n4 5 6\n")
    cloud = read_cloud(path)
    assert len(cloud) == 3 and np.isfinite(cloud.points).all()


def test_a_ply_comment_mentioning_end_header_is_a_comment(tmp_path):
    path = tmp_path / "c.ply"
    path.write_text("ply\nformat ascii 1.0\ncomment written before end_header marker\n"
                    "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                    "end_header\n0 0 0\n1 1 1\n")
    assert len(read_cloud(path)) == 2


def test_the_installed_data_copy_comes_first(tmp_path, monkeypatch):
    from amoeba_bullet import paths

    pkg = tmp_path / "site" / "amoeba_bullet"
    (pkg / "_data" / "urdf").mkdir(parents=True)
    (tmp_path / "site" / "urdf").mkdir()  # an unrelated folder beside the package
    monkeypatch.setattr(paths, "PACKAGE_DIR", pkg)
    assert paths.data_dir("urdf") == pkg / "_data" / "urdf"
    assert paths.data_dir("assets") == tmp_path / "site" / "assets"  # no copy: the tree's
