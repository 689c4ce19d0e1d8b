"""A mapping planner's run folder keeps its map: map.npz and a ROS map (PGM + YAML)."""

import json

import numpy as np
import pytest

from amoeba_bullet.ros_map import (
    FREE_THRESH,
    OCCUPIED_THRESH,
    PGM_FREE,
    PGM_OCCUPIED,
    PGM_UNKNOWN,
    read_pgm,
    write_map,
)

YAML_KEYS = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}


def read_yaml(path) -> dict:
    """The flat ``key: value`` lines of map_server's YAML (no YAML library needed)."""
    out = {}
    for line in path.read_text().splitlines():
        key, _, value = line.partition(":")
        value = value.strip()
        if value.startswith("["):
            out[key.strip()] = [float(v) for v in value.strip("[]").split(",")]
        else:
            try:
                out[key.strip()] = float(value)
            except ValueError:
                out[key.strip()] = value
    return out


def test_ros_map_pixels_rows_and_yaml(tmp_path):
    log_odds = np.zeros((3, 4), dtype=np.float32)
    log_odds[0, 0] = 3.0    # bottom-left cell occupied
    log_odds[2, 3] = -3.0   # top-right cell free
    files = write_map(tmp_path, log_odds, (-1.5, 2.0), 0.05)
    assert files == {"map": "map.npz", "map_pgm": "map.pgm", "map_yaml": "map.yaml"}
    img = read_pgm(tmp_path / "map.pgm")
    assert img.shape == (3, 4)
    assert img[2, 0] == PGM_OCCUPIED      # the image's last row is the grid's first
    assert img[0, 3] == PGM_FREE
    assert (img == PGM_UNKNOWN).sum() == 10
    meta = read_yaml(tmp_path / "map.yaml")
    assert YAML_KEYS <= set(meta)
    assert meta["image"] == "map.pgm" and meta["resolution"] == 0.05
    assert meta["origin"] == [-1.5, 2.0, 0.0] and meta["negate"] == 0
    assert meta["occupied_thresh"] == OCCUPIED_THRESH and meta["free_thresh"] == FREE_THRESH
    with np.load(tmp_path / "map.npz") as z:
        assert np.array_equal(z["log_odds"], log_odds)
        assert tuple(z["origin"]) == (-1.5, 2.0) and float(z["resolution"]) == 0.05


def test_pgm_reader_refuses_other_files(tmp_path):
    (tmp_path / "x.pgm").write_bytes(b"P2\n1 1\n255\n0\n")
    with pytest.raises(ValueError, match="8-bit binary PGM"):
        read_pgm(tmp_path / "x.pgm")


@pytest.mark.slow
def test_run_folder_keeps_the_planners_map(tmp_path):
    from amoeba_bullet.run_output import write_run
    from amoeba_bullet.simulation import Simulation

    with Simulation("narrow-passage", planner="shape-shifting-map", engine="planar",
                    max_decisions=300) as sim:
        sim.run()
        result = write_run(sim, tmp_path)
        log_odds, origin, res = sim.planner.occupancy()
    assert result["status"] == "reached"
    assert result["min_clearance_m"] > result["params"]["safe_distance_m"]
    for key in ("map", "map_pgm", "map_yaml", "path"):
        assert (tmp_path / result["files"][key]).stat().st_size > 0
    img = read_pgm(tmp_path / "map.pgm")
    assert img.shape == log_odds.shape
    # the map knows the walls it saw and the floor it drove over, and nothing is left gray
    # where the robot drove
    assert (img == PGM_OCCUPIED).sum() > 100 and (img == PGM_FREE).sum() > 1000
    x, y = sim.start[:2]
    j, i = int((y - origin[1]) / res), int((x - origin[0]) / res)
    assert img[img.shape[0] - 1 - j, i] == PGM_FREE
    meta = read_yaml(tmp_path / "map.yaml")
    assert YAML_KEYS <= set(meta) and meta["resolution"] == res
    assert json.loads((tmp_path / "result.json").read_text())["files"]["map_yaml"] == "map.yaml"
    # a later run of another planner in the same folder leaves no stale map behind
    with Simulation("narrow-passage", planner="fixed", engine="planar", max_decisions=3) as sim:
        sim.run()
        write_run(sim, tmp_path, figures=False)
    assert not (tmp_path / "map.pgm").exists()


@pytest.mark.slow
def test_the_mapping_planner_runs_in_physics():
    from amoeba_bullet.simulation import Simulation

    with Simulation("narrow-passage", planner="shape-shifting-map", engine="bullet",
                    max_decisions=4) as sim:
        result = sim.run()
        grid, origin, res = sim.planner.occupancy()
    assert result["decisions"] >= 1 and result["path_length_m"] > 0.3
    assert result["contacts_with_scene"] == 0
    assert np.isfinite(grid).all() and (grid > 0).any() and (grid < 0).any()  # seen: both


def fake_run(tmp_path, with_map=True):
    """A run folder with a scans.npz of two scans and (optionally) a planner's map."""
    run = tmp_path / "run"
    run.mkdir()
    pts = np.array([[1.02, 0.51, 0.3], [1.04, 0.53, 0.3], [2.0, 1.0, 0.32]])
    np.savez_compressed(run / "scans.npz", points=pts,
                        scan_index=np.array([0, 0, 1], np.int32), time_s=np.array([0.0, 2.5]),
                        origins=np.zeros((2, 3)))
    if with_map:
        log_odds = np.full((20, 40), -2.0, dtype=np.float32)
        log_odds[10, 20] = log_odds[10, 21] = 3.0   # occupied
        log_odds[5, 5] = 0.2                         # P = 0.55: not occupied in the ROS map
        log_odds[0, 0] = 0.0                         # unknown
        write_map(run, log_odds, (0.0, 0.0), 0.05)
    return run


def test_cloud_export_can_include_the_map(tmp_path):
    from amoeba_bullet.commands.export_cloud_cmd import MAP_SCAN_INDEX, export_run_cloud
    from amoeba_bullet.pointcloud import read_cloud

    run = fake_run(tmp_path)
    plain = export_run_cloud(run, tmp_path / "scans.ply", 0.05)
    assert "map_points" not in plain and plain["points"] == 2  # the two close hits merge
    both = export_run_cloud(run, tmp_path / "both.ply", 0.05, with_map=True,
                            map_out=tmp_path / "map.pcd")
    assert both["map_points"] == 2 and both["points"] == plain["points"] + 2
    cloud = read_cloud(tmp_path / "both.ply")
    grid = cloud.scan_index == MAP_SCAN_INDEX
    assert grid.sum() == 2 and (cloud.scan_index[~grid] >= 0).all()
    # the occupied cells' centres, at the scans' median height, the last scan's time
    expect = np.array([[20.5 * 0.05, 10.5 * 0.05, 0.3], [21.5 * 0.05, 10.5 * 0.05, 0.3]])
    assert np.allclose(np.sort(cloud.points[grid], axis=0), expect)
    assert np.allclose(cloud.time_s[grid], 2.5)
    alone = read_cloud(tmp_path / "map.pcd")
    assert np.allclose(np.sort(alone.points, axis=0), expect)


def test_cloud_export_with_map_needs_a_map(tmp_path, capsys):
    from amoeba_bullet.cli import main

    run = fake_run(tmp_path, with_map=False)
    base = ["export-cloud", "--run", str(run), "--out", str(tmp_path / "c.ply")]
    for extra, needle in ((["--with-map"], "has no map.npz"),
                          (["--map-out", str(tmp_path / "m.txt")], "has no map.npz")):
        assert main(base + extra) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and needle in err and str(run) in err
    write_map(run, np.zeros((2, 2), np.float32), (0.0, 0.0), 0.05)
    assert main(base + ["--map-out", str(tmp_path / "m.txt")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--map-out" in err and "m.txt" in err
    (run / "map.npz").write_bytes(b"not a zip")
    assert main(base + ["--with-map"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not a map.npz" in err
    assert not (tmp_path / "c.ply").exists()
