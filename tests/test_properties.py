"""Property-based tests (hypothesis) of scene files, the command line's answer to broken
ones, and the building generator.

- Random valid scene files load, and a scan of the loaded PyBullet world hits only what the
  file describes.
- Random corruptions of a valid file (a required key removed, a number made a string, NaN,
  a huge value, a negative size, a mesh file that does not exist) are refused by
  ``amoeba-bullet scan`` with one line and exit code 2: no traceback, no crash in PyBullet.
- A file with a Python object tag (scene or sweep) is refused without running it.
- Random generator seeds give a building whose start and goal the oracle connects.
"""

from __future__ import annotations

import contextlib
import copy
import io
import itertools
import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
import shapely
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from amoeba_bullet.cli import main
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene import Scene, load_into_bullet


def _settings(examples: int) -> settings:
    """Few examples, no deadline (PyBullet and the first import are slow), no example
    database left in the working folder."""
    return settings(max_examples=examples, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow])

_COUNTER = itertools.count()

#: The sensor's height above the floor in these scans (m): level beams at this height.
SENSOR_Z = 0.42


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """A folder holding a unit-cube mesh (box.obj) that the scenes place."""
    import trimesh

    path = tmp_path_factory.mktemp("props")
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(path / "box.obj")
    return path


def _write(folder: Path, data) -> Path:
    path = folder / f"scene-{next(_COUNTER)}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _dist_to_segment(pt, a, b) -> float:
    pa, ba = np.subtract(pt, a), np.subtract(b, a)
    t = float(np.clip(pa @ ba / max(ba @ ba, 1e-12), 0.0, 1.0))
    return float(np.hypot(*(pa - t * ba)))


# -- strategies -----------------------------------------------------------------------------
def _f(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).map(lambda v: round(v, 3))


@st.composite
def scene_dicts(draw) -> dict:
    """A valid scene file's mapping: floor, optional boundary, start and goal, and boxes,
    walls and a mesh kept clear of the start and goal points."""
    w, h = draw(_f(4.0, 16.0)), draw(_f(4.0, 16.0))
    data: dict = {"name": f"prop-{draw(st.integers(0, 999))}", "size": [w, h]}
    margin = 0.3
    if draw(st.booleans()):
        data["boundary"] = {"height": draw(_f(0.5, 2.0)), "thickness": draw(_f(0.05, 0.4))}
        margin += data["boundary"]["thickness"]
    points = []
    for key in ("start", "goal"):
        xy = [draw(_f(margin, w - margin)), draw(_f(margin, h - margin))]
        data[key] = {"xy": xy, "yaw_deg": draw(_f(-180.0, 180.0))}
        points.append(xy)

    def clear(reach: float, dist) -> bool:
        return all(dist(q) > reach + 0.05 for q in points)

    boxes = []
    for _ in range(draw(st.integers(0, 5))):
        size = [draw(_f(0.05, 2.0)) for _ in range(3)]
        center = [draw(_f(0.0, w)), draw(_f(0.0, h)), draw(_f(0.0, 1.0))]
        box = {"center": center, "size": size, "yaw_deg": draw(_f(-180.0, 180.0))}
        if draw(st.booleans()):
            box.update(roll_deg=draw(_f(-40.0, 40.0)), pitch_deg=draw(_f(-40.0, 40.0)))
        if clear(0.5 * math.hypot(*size), lambda q, c=center: math.dist(q, c[:2])):
            boxes.append(box)
    walls = []
    for _ in range(draw(st.integers(0, 3))):
        pts = [[draw(_f(0.0, w)), draw(_f(0.0, h))] for _ in range(draw(st.integers(2, 3)))]
        wall = {"points": pts, "thickness": draw(_f(0.05, 0.4)), "height": draw(_f(0.2, 2.0))}
        # Corners are extended by half a thickness: keep a thickness clear of the points.
        if clear(wall["thickness"], lambda q, pts=pts: min(
                _dist_to_segment(q, a, b) for a, b in itertools.pairwise(pts))):
            walls.append(wall)
    data["boxes"], data["walls"] = boxes, walls
    if draw(st.booleans()):
        scale = draw(_f(0.2, 1.5))
        pos = [draw(_f(0.0, w)), draw(_f(0.0, h)), round(scale / 2, 3)]
        if clear(scale * math.sqrt(3) / 2, lambda q: math.dist(q, pos[:2])):
            data["meshes"] = [{"file": "box.obj", "position": pos, "scale": scale,
                               "yaw_deg": draw(_f(-180.0, 180.0))}]
    return data


def _number_paths(data, path=()):
    """Paths (tuples of keys and indices) to every number in ``data``."""
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = enumerate(data)
    else:
        return [path] if isinstance(data, (int, float)) and not isinstance(data, bool) else []
    return [q for k, v in items for q in _number_paths(v, (*path, k))]


def _required_paths(data) -> list[tuple]:
    """Keys a scene file must have (removing one is an error)."""
    out = [("name",), ("size",), ("start",), ("goal",), ("start", "xy"), ("goal", "xy")]
    out += [("boxes", i, k) for i in range(len(data["boxes"])) for k in ("center", "size")]
    out += [("walls", i, "points") for i in range(len(data["walls"]))]
    out += [("meshes", 0, "file")] if data.get("meshes") else []
    return out


def _get(data, path):
    for k in path:
        data = data[k]
    return data


#: Numbers that must be > 0: corrupted to a negative value, they are an error.
SIZE_KEYS = ("size", "thickness", "height", "scale")


@st.composite
def corrupted(draw) -> tuple[dict, str, tuple, list]:
    """A valid scene mapping with one corruption; returns (data, kind, path, the valid
    file's start point)."""
    data = copy.deepcopy(draw(scene_dicts()))
    start = list(data["start"]["xy"])
    kinds = ["remove", "string", "nan", "huge", "missing_mesh"]
    sizes = [q for q in _number_paths(data) if any(k in SIZE_KEYS for k in q if
                                                   isinstance(k, str))]
    if sizes:
        kinds.append("negative")
    kind = draw(st.sampled_from(kinds))
    if kind == "remove":
        path = draw(st.sampled_from(_required_paths(data)))
        del _get(data, path[:-1])[path[-1]]
    elif kind == "missing_mesh":
        path = ("meshes", 0, "file")
        data["meshes"] = [{"file": "../no-such-folder/rubble.obj", "position": [1, 1, 0]}]
    else:
        path = draw(st.sampled_from(sizes if kind == "negative" else _number_paths(data)))
        parent, key = _get(data, path[:-1]), path[-1]
        parent[key] = {"string": str(parent[key]), "nan": math.nan,
                       "huge": draw(st.sampled_from([1e12, -1e15, 1e300])),
                       "negative": -abs(parent[key]) - 0.5}[kind]
    return data, kind, path, start


def _cli(argv) -> tuple[int, str]:
    """Run the command line in this process; returns (exit code, stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    return code, err.getvalue()


def _assert_one_line_error(code: int, err: str, command: str) -> str:
    assert code == 2, err
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"amoeba-bullet {command}: error: "), err
    return lines[0]


# -- properties -----------------------------------------------------------------------------
@_settings(25)
@given(data=scene_dicts())
def test_random_valid_scenes_load_and_scan_what_they_describe(folder, data):
    from amoeba_bullet.scanner import LaserScanner, ScannerParams

    scene = Scene.load(_write(folder, data))
    assert scene.size == tuple(data["size"])
    assert len(scene.boxes) == len(data["boxes"]) and len(scene.walls) == len(data["walls"])
    x, y = data["start"]["xy"]
    assert not scene.point_blocked((x, y))
    cid = p.connect(p.DIRECT)
    try:
        load_into_bullet(cid, scene)
        scan = LaserScanner(cid, ScannerParams(beams=180, sensor_height_m=SENSOR_Z)).scan(
            pose=(x, y, data["start"]["yaw_deg"]))
    finally:
        p.disconnect(cid)
    # Every hit on the floor lies on a solid of the file: its slice at the beam height (the
    # obstacle map covers the floor; a mesh may reach beyond it, where no robot goes).
    slices = scene.obstacle_polygons(z_band=(SENSOR_Z - 0.01, SENSOR_Z + 0.01))
    hits = scan.points_world
    sx, sy = scene.size
    on_floor = (hits[:, 0] >= 0) & (hits[:, 0] <= sx) & (hits[:, 1] >= 0) & (hits[:, 1] <= sy)
    hits = hits[on_floor]
    if len(hits):
        assert slices, "a hit where the file has nothing at the sensor's height"
        union = shapely.union_all([shapely.Polygon(q) for q in slices])
        gap = shapely.distance(shapely.points(hits[:, :2]), union)
        assert float(np.max(gap)) < 2e-3, hits[np.argmax(gap)]
        assert np.allclose(hits[:, 2], SENSOR_Z, atol=1e-6)
    if "boundary" in data and data["boundary"]["height"] > SENSOR_Z:
        assert len(hits) > 0, "the boundary is within range of every pose of a floor <= 16 m"


@_settings(60)
@given(case=corrupted())
def test_corrupted_scene_files_are_one_line_and_exit_2(folder, case):
    data, kind, path, (x, y) = case
    file = _write(folder, data)
    code, err = _cli(["scan", "--scene", str(file), "--pose", f"{x},{y},0"])
    line = _assert_one_line_error(code, err, "scan")
    assert file.name in line or "no-such-folder" in line, line
    named = [str(k) for k in path if isinstance(k, str)]
    assert named[-1] in line, (kind, path, line)  # the message names the bad key
    with pytest.raises(UserInputError) as info:
        Scene.load(file)
    assert "\n" not in str(info.value)


def test_a_python_object_tag_in_a_scene_file_is_refused(tmp_path):
    marker = tmp_path / "ran"
    file = tmp_path / "evil.yaml"
    file.write_text(f"name: !!python/object/apply:os.system ['touch {marker}']\n"
                    "size: [8, 8]\nstart: {xy: [2, 2]}\ngoal: {xy: [6, 6]}\n")
    code, err = _cli(["scan", "--scene", str(file), "--pose", "2,2,0"])
    line = _assert_one_line_error(code, err, "scan")
    assert "evil.yaml" in line and "not valid YAML" in line
    assert not marker.exists(), "the tag was run"


def test_a_python_object_tag_in_a_sweep_file_is_refused(tmp_path):
    marker = tmp_path / "ran"
    spec = tmp_path / "sweep.yaml"
    spec.write_text(f"scenes: [narrow-passage]\nplanners: [fixed]\n"
                    f"seeds: !!python/object/apply:os.system ['touch {marker}']\n")
    code, err = _cli(["batch", str(spec), "--out", str(tmp_path / "out")])
    line = _assert_one_line_error(code, err, "batch")
    assert "sweep.yaml" in line and "python/object/apply:os.system" in line
    assert not marker.exists(), "the tag was run"


@pytest.fixture(scope="module")
def oracle_parts():
    """The planner's footprint catalogue as a run builds it, and its safe distance."""
    from amoeba_bullet.configurations import default_catalogue
    from amoeba_bullet.simulation import TURNS_IN_PLACE, planner_catalogue
    from planner.params import PlannerParams

    cat = default_catalogue()
    shapes = tuple(n for n in cat.names if n in TURNS_IN_PLACE or n == "T")
    return planner_catalogue(cat, shapes, "T"), PlannerParams().safe_distance_m


def _oracle_joins(oracle_parts, seed):
    """The generator checks start and goal with the lattice oracle at the planner's d_s; an
    oracle built here from the scene's own map agrees, to the same length."""
    from amoeba_bullet.scene import generate_building
    from planner.oracle import Oracle

    fp, safe = oracle_parts
    scene, meta = generate_building(seed)
    start, goal = tuple(scene.start.xy), tuple(scene.goal.xy)
    assert not scene.point_blocked(start) and not scene.point_blocked(goal)
    assert "any" in meta.reachable_by and meta.oracle_length_m
    grid, origin, res = scene.occupancy_grid(0.1)
    path = Oracle(grid, origin, res, fp, safe).plan((*start, 0.0), goal, "T")
    assert path is not None, f"seed {seed}: the oracle finds no way from {start} to {goal}"
    assert path.length_m == pytest.approx(meta.oracle_length_m, abs=1e-3)
    assert path.length_m >= math.dist(start, goal) - 0.5  # ends within the goal tolerance


@pytest.mark.slow
@_settings(3)
@given(seed=st.integers(0, 100_000))
def test_generated_buildings_have_a_start_and_goal_the_oracle_connects(oracle_parts, seed):
    _oracle_joins(oracle_parts, seed)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [12, 171])  # no way at d_s before the generator's oracle check
def test_generated_buildings_reachable_with_the_planners_safe_distance(oracle_parts, seed):
    _oracle_joins(oracle_parts, seed)
