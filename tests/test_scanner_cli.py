"""The ``scan`` and ``scene generate`` commands."""

from __future__ import annotations

import json

import pytest

from amoeba_bullet.cli import main
from amoeba_bullet.pointcloud import read_cloud


def test_scan_command_writes_cloud_and_json(tmp_path, capsys):
    out = tmp_path / "scan.pcd"
    code = main(
        [
            "scan",
            "--scene",
            "narrow-passage",
            "--pose",
            "2,4,0",
            "--layers",
            "4",
            "--out",
            str(out),
            "--json",
        ]
    )
    assert code == 0
    info = json.loads(capsys.readouterr().out)
    assert info["points"] == len(read_cloud(out)) > 0
    assert info["sensor_origin_world"] == [2.0, 4.0, 0.42]
    assert len(info["sector_min_range_m"]) == 8
    obstacle = info["sector_min_obstacle_range_m"]  # floor and high returns left out
    assert len(obstacle) == 8 and any(r is not None for r in obstacle)
    every = info["sector_min_range_m"]
    assert all(o is None or o >= r for o, r in zip(obstacle, every, strict=True))


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["scan", "--scene", "nope", "--pose", "1,1,0"], "narrow-passage"),
        (["scan", "--scene", "narrow-passage", "--pose", "1,1"], "--pose"),
        (["scan", "--scene", "narrow-passage", "--pose", "50,1,0"], "outside the floor"),
        (["scan", "--scene", "narrow-passage", "--pose", "7,2,0"], "inside an obstacle"),
        (["scan", "--scene", "narrow-passage", "--pose", "1,1,0", "--out", "x.txt"], "--out"),
        (["scan", "--scene", "narrow-passage", "--pose", "1,1,0", "--beams", "0"], "beams"),
        (["scene", "generate", "--seed", "1", "--rooms", "1,1", "--out", "x"], "rooms"),
        (["scene", "generate", "--seed", "1", "--extent", "12", "--out", "x"], "--extent"),
    ],
)
def test_user_errors_are_one_line_exit_2(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err


def test_scene_generate_command(tmp_path, capsys):
    code = main(
        [
            "scene",
            "generate",
            "--seed",
            "5",
            "--extent",
            "12,9",
            "--rooms",
            "2,2",
            "--no-png",
            "--json",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    info = json.loads(capsys.readouterr().out)
    assert (tmp_path / "collapsed-building-5.yaml").is_file()
    assert info["reachable_by"] and any(g["fits"] == ["d"] for g in info["gaps"])
    code = main(
        [
            "scan",
            "--scene",
            info["scene"],
            "--pose",
            "{},{},0".format(*info["start"]["xy"]),
            "--json",
        ]
    )
    assert code == 0
