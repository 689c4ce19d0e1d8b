"""The amoeba-bullet command line: outputs, files written, and one-line errors."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from amoeba_bullet.cli import build_parser
from amoeba_bullet.scene import preset_names

CLI = [sys.executable, "-m", "amoeba_bullet.cli"]


def cli(*args, timeout=600):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=timeout)


def test_every_command_has_help_with_examples():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert {"demo", "configs", "scene", "scan", "run", "compare", "batch",
            "export-cloud"} <= set(sub.choices)
    for name, p in sub.choices.items():
        assert "example" in (p.epilog or ""), name


def test_examples_name_only_existing_presets_and_options():
    """Every ``--scene NAME`` in the help examples and the README's command block is a preset
    (or a YAML path), and every option an example uses is one its command accepts."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    readme = (Path(__file__).parent.parent / "README.md").read_text()
    block = readme.split("## Commands", 1)[1].split("```", 2)[1]
    texts = [p.epilog or "" for p in sub.choices.values()] + [block]
    for text in texts:
        for line in text.replace("\\\n", " ").splitlines():
            m = re.search(r"amoeba-bullet (\S+)(.*)", line.split("#")[0])
            if not m or m.group(1) not in sub.choices:
                continue
            command = sub.choices[m.group(1)]
            if m.group(1) == "scene":  # the scene command's own subcommand
                scene_sub = next(a for a in command._actions if a.dest == "scene_command")
                command = scene_sub.choices[m.group(2).split()[0]]
            known = {o for a in command._actions for o in a.option_strings}
            for opt in re.findall(r"(?<!\S)(--[a-z][a-z-]*)", m.group(2)):
                assert opt in known, f"{line.strip()}: {opt} is not an option"
            for scene in re.findall(r"--scene (\S+)", line):
                assert scene.endswith((".yaml", ".yml")) or scene in preset_names(), line


def test_configs_json_lists_nine_with_footprints():
    out = cli("configs", "--json")
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)
    assert [r["name"] for r in rows][:2] == ["T", "d"]
    assert len(rows) == 9
    for r in rows:
        assert {"name", "code", "joints", "footprint"} <= set(r)
        assert {"length_m", "width_m"} <= set(r["footprint"])


@pytest.mark.slow
def test_configs_actuate_json():
    out = cli("configs", "--actuate", "--json")
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)
    assert all(r["reached"] and r["max_joint_error_rad"] < 0.02 for r in rows)
    for r in rows:
        for k in ("length_m", "width_m"):
            assert abs(r["measured_footprint"][k] - r["footprint"][k]) < 0.03


def test_planar_run_writes_results_and_figures(tmp_path):
    out = tmp_path / "run"
    res = cli("run", "--scene", "narrow-passage", "--planner", "shape-shifting",
              "--engine", "planar", "--param", "c3=16", "--out", str(out))
    assert res.returncode == 0, res.stderr
    for name in ("result.json", "trajectory.csv", "path.png", "distance.png"):
        assert (out / name).stat().st_size > 0, name
    result = json.loads((out / "result.json").read_text())
    assert result["engine"] == "planar" and result["params"]["candidate_count"] == 16
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert header.startswith("time_s,x,y,yaw,configuration,state")


@pytest.mark.parametrize("args, needle", [
    (["run", "--scene", "narrow-passage", "--planner", "astar", "--out", "{tmp}/a"],
     "unknown planner 'astar'"),
    (["run", "--scene", "narrow-passage", "--config", "Q", "--out", "{tmp}/a"],
     "unknown configuration 'Q'"),
    (["run", "--scene", "narrow-passage", "--param", "c3", "--out", "{tmp}/a"],
     "--param 'c3'"),
    (["run", "--scene", "{tmp}/missing.yaml", "--out", "{tmp}/a"], "missing.yaml"),
    (["run", "--scene", "narrow-passage", "--out", "/proc/forbidden"], "--out"),
    (["compare", "--scene", "narrow-passage", "--planners", "fixed,zz", "--out", "{tmp}/c"],
     "unknown planner 'zz'"),
    (["export-cloud", "--run", "{tmp}", "--out", "{tmp}/c.ply"], "scans.npz"),
])
def test_bad_input_one_line_exit_2(tmp_path, args, needle):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    res = cli(*args, "--engine", "planar") if args[0] == "run" else cli(*args)
    assert res.returncode == 2, res.stderr
    err = [line for line in res.stderr.splitlines() if not line.startswith("pybullet build")]
    assert len(err) == 1, res.stderr
    assert needle in err[0]
    assert "Traceback" not in res.stderr


def test_nothing_written_is_lost_on_a_bad_second_command(tmp_path):
    out = tmp_path / "run"
    ok = cli("run", "--scene", "narrow-passage", "--engine", "planar", "--max-decisions", "20",
             "--out", str(out))
    assert ok.returncode == 0, ok.stderr
    before = (out / "result.json").read_bytes()
    bad = cli("run", "--scene", "narrow-passage", "--engine", "planar", "--param", "c3=-1",
              "--out", str(out))
    assert bad.returncode == 2
    assert (out / "result.json").read_bytes() == before


def test_a_new_run_removes_an_earlier_runs_optional_files(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "result.json").write_text("{}")  # an earlier bullet run with --gif
    for name in ("scans.npz", "run.gif"):
        (out / name).write_bytes(b"old")
    ok = cli("run", "--scene", "narrow-passage", "--engine", "planar", "--max-decisions", "5",
             "--out", str(out))
    assert ok.returncode == 0, ok.stderr
    assert not (out / "scans.npz").exists() and not (out / "run.gif").exists()
    assert (out / "path.png").exists()
    stale = cli("export-cloud", "--run", str(out), "--out", str(tmp_path / "c.ply"))
    assert stale.returncode == 2 and "has no scans.npz" in stale.stderr
    other = tmp_path / "mine"  # a folder that never held a run keeps its files
    other.mkdir()
    (other / "run.gif").write_bytes(b"mine")
    assert cli("run", "--scene", "narrow-passage", "--engine", "planar", "--max-decisions",
               "5", "--out", str(other)).returncode == 0
    assert (other / "run.gif").read_bytes() == b"mine"


@pytest.mark.slow
def test_bullet_run_then_export_cloud(tmp_path):
    out = tmp_path / "run"
    res = cli("run", "--scene", "narrow-passage", "--planner", "shape-shifting",
              "--max-decisions", "6", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert (out / "scans.npz").exists()
    for ext in ("ply", "pcd"):
        exp = cli("export-cloud", "--run", str(out), "--out", str(tmp_path / f"c.{ext}"))
        assert exp.returncode == 0, exp.stderr
        info = json.loads(exp.stdout)
        assert info["points"] > 100 and info["scans"] >= 6
        assert os.path.getsize(tmp_path / f"c.{ext}") > 0
