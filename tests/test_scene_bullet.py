"""Loading scenes into PyBullet: bodies, mesh collision modes, chunking, rays vs polygons."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scanner import LaserScanner, ScannerParams
from amoeba_bullet.scene import bullet as scene_bullet
from amoeba_bullet.scene import load_into_bullet, load_scene_file, resolve_scene


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


@pytest.mark.parametrize("mode", ["convex", "concave"])
def test_planar_scan_hits_lie_on_obstacle_outlines(client, mode):
    scene = load_scene_file(resolve_scene("narrow-passage"))
    handle = load_into_bullet(client, scene, collision=mode)
    assert handle.collision == mode and handle.floor_id not in handle.body_ids
    scan = LaserScanner(client, ScannerParams(beams=720, range_max_m=20)).scan(pose=(2.0, 4.0, 0.0))
    assert scan.hit.all()  # closed boundary
    grid, _, res = scene.occupancy_grid(0.05)
    # every in-band hit is within one cell of an occupied cell
    ij = np.floor(scan.planar_points / res).astype(int)
    pad = np.pad(grid, 1)
    near = np.zeros(len(ij), dtype=bool)
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            near |= pad[ij[:, 1] + 1 + dj, ij[:, 0] + 1 + di]
    assert near.all()
    # the beam straight ahead passes the 0.7 m gap and stops at the far boundary wall
    forward = int(np.argmin(np.abs(scan.azimuth_deg)))
    assert scan.ranges[0, forward] == pytest.approx(14.0 - 0.2 - 2.0, abs=0.01)


def test_concave_meshes_are_chunked(client, monkeypatch):
    scene = load_scene_file(resolve_scene("building-small"))
    n_mesh = sum(1 for s in scene.solids() if s.kind == "mesh")
    monkeypatch.setattr(scene_bullet, "FACES_PER_CHUNK", 50)
    handle = load_into_bullet(client, scene, collision="concave")
    n_faces = 20 * n_mesh
    n_boxes = sum(1 for s in scene.solids() if s.kind == "box")
    assert len(handle.body_ids) == n_boxes + -(-n_faces // 50)
    convex = load_into_bullet(client, scene, collision="convex")
    assert len(convex.body_ids) == n_boxes + n_mesh


def test_bad_collision_mode(client):
    scene = load_scene_file(resolve_scene("narrow-passage"))
    with pytest.raises(UserInputError, match="collision"):
        load_into_bullet(client, scene, collision="hull")
