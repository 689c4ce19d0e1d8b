"""Point clouds: accumulation along a trajectory, voxel downsampling, PLY/PCD round trips."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import numpy as np
import pybullet as p
import pytest

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.pointcloud import (
    Cloud,
    CloudAccumulator,
    accumulate_scans,
    import_open3d,
    read_cloud,
    voxel_downsample,
    write_cloud,
)
from amoeba_bullet.scanner import LaserScanner, ScannerParams
from amoeba_bullet.scene import load_into_bullet, load_scene_file, resolve_scene


@pytest.fixture(scope="module")
def scans():
    cid = p.connect(p.DIRECT)
    try:
        load_into_bullet(cid, load_scene_file(resolve_scene("narrow-passage")))
        scanner = LaserScanner(cid, ScannerParams(beams=180, layers=8, vertical_fov_deg=(-20, 10)))
        return [scanner.scan(pose=(1.5 + 0.5 * k, 4.0, 0.0), time_s=0.1 * k) for k in range(4)]
    finally:
        p.disconnect(cid)


def test_accumulate_keeps_scan_index_and_time(scans):
    cloud = accumulate_scans(scans)
    assert len(cloud) == sum(s.n_points for s in scans)
    assert np.array_equal(np.unique(cloud.scan_index), np.arange(4))
    assert np.allclose(np.unique(cloud.time_s), [0.0, 0.1, 0.2, 0.3])
    acc = CloudAccumulator()
    for s in scans:
        acc.add(s)
    assert np.array_equal(acc.cloud().points, cloud.points) and acc.n_scans == 4


def test_voxel_downsample():
    pts = np.array([[0.01, 0.01, 0.01], [0.02, 0.03, 0.04], [0.5, 0.5, 0.5]])
    cloud = Cloud(pts, [0, 3, 1], [0.0, 0.3, 0.1])
    down = voxel_downsample(cloud, 0.1)
    assert len(down) == 2
    assert np.allclose(down.points[0], [0.015, 0.02, 0.025])
    assert down.scan_index.tolist() == [3, 1] and down.time_s.tolist() == [0.3, 0.1]
    with pytest.raises(UserInputError, match="voxel"):
        voxel_downsample(cloud, 0.0)


@pytest.mark.parametrize("ext", [".ply", ".pcd"])
def test_write_read_round_trip(tmp_path, scans, ext):
    cloud = voxel_downsample(accumulate_scans(scans), 0.05)
    path = write_cloud(cloud, tmp_path / f"cloud{ext}")
    back = read_cloud(path)
    assert len(back) == len(cloud)
    tol = 0 if ext == ".ply" else 1e-5
    assert np.allclose(back.points, cloud.points, atol=tol, rtol=tol)
    assert np.array_equal(back.scan_index, cloud.scan_index)
    assert np.array_equal(back.time_s, cloud.time_s)
    o3d = import_open3d()  # the legacy reader, too
    assert len(o3d.io.read_point_cloud(str(path)).points) == len(cloud)


@pytest.mark.skipif(
    shutil.which("pcl_pcd2ply") is None or shutil.which("pcl_ply2pcd") is None,
    reason="PCL's command line tools (Debian package pcl-tools) are not installed",
)
def test_pcl_reads_the_files(tmp_path, scans):
    cloud = accumulate_scans(scans)
    for ext, tool, other in ((".pcd", "pcl_pcd2ply", ".ply"), (".ply", "pcl_ply2pcd", ".pcd")):
        path = write_cloud(cloud, tmp_path / f"c{ext}")
        out = subprocess.run(
            [tool, str(path), str(tmp_path / f"conv{ext}{other}")],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        counts = [int(n) for n in re.findall(r": (\d+) points", out)]
        assert counts and all(n == len(cloud) for n in counts), out
        assert "scan_index" in out


@pytest.mark.skipif(
    shutil.which("CloudCompare") is None,
    reason="CloudCompare (Debian package cloudcompare) is not installed",
)
def test_cloudcompare_reads_the_ply(tmp_path, scans):
    cloud = accumulate_scans(scans)
    path = write_cloud(cloud, tmp_path / "c.ply")
    # headless: Qt's offscreen platform; CloudCompare writes "c_<date>.asc" beside the input
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen"}
    run = subprocess.run(
        ["CloudCompare", "-SILENT", "-O", str(path), "-C_EXPORT_FMT", "ASC", "-SAVE_CLOUDS"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=tmp_path,
    )
    assert f"Found one cloud with {len(cloud)} points" in run.stdout, run.stdout + run.stderr
    (exported,) = tmp_path.glob("c_*.asc")
    xyz = np.loadtxt(exported)
    assert xyz.shape == (len(cloud), 3)
    assert np.allclose(xyz, cloud.points, atol=1e-5)  # same points, same order


def test_bad_names(tmp_path):
    with pytest.raises(UserInputError, match=".xyz"):
        write_cloud(Cloud.empty(), tmp_path / "c.xyz")
    with pytest.raises(UserInputError, match="does not exist"):
        read_cloud(tmp_path / "none.pcd")
