"""Every value a user can get wrong on the command line ends in one line naming it, exit 2."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

import planner
from amoeba_bullet import cli
from amoeba_bullet.cli import main
from amoeba_bullet.commands.params import parse_params
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.simulation import Simulation
from planner.params import CLEARANCE_METRICS, FOLLOW_SIDES

RUN = ["run", "--scene", "narrow-passage", "--engine", "planar", "--out", "{tmp}/run"]
COMPARE = ["compare", "--scene", "narrow-passage", "--engine", "planar", "--out", "{tmp}/cmp"]
SCAN = ["scan", "--scene", "narrow-passage", "--pose", "2,4,0"]
DEMO = ["demo", "--engine", "planar", "--out", "{tmp}/demo"]
GENERATE = ["scene", "generate", "--seed", "1", "--no-png", "--out", "{tmp}/gen"]

BAD = [
    # negative scanner noise, both engines and both run-like commands
    (RUN + ["--noise", "-1"], ["--noise", "'-1'"]),
    (COMPARE + ["--planners", "fixed", "--noise", "-1"], ["--noise", "'-1'"]),
    (RUN + ["--engine", "bullet", "--noise", "nan"], ["--noise", "'nan'"]),
    # cloud files that cannot be written, empty scans, impossible sensor heights
    (SCAN + ["--out", "/proc/x/c.pcd"], ["--out", "/proc/x"]),
    (SCAN + ["--out", "/proc/c.pcd"], ["--out", "/proc/c.pcd"]),
    (SCAN + ["--out", "{tmp}/folder.pcd"], ["--out", "folder.pcd", "folder"]),
    (SCAN + ["--out", "{tmp}/file.txt/c.pcd"], ["--out", "file.txt", "not a folder"]),
    (SCAN + ["--range-max", "0.2", "--out", "{tmp}/e.pcd"], ["no points", "0.2", "2,4,0"]),
    (SCAN + ["--sensor-height", "-1", "--out", "{tmp}/e.pcd"], ["--sensor-height", "'-1'"]),
    (SCAN + ["--sensor-height", "0"], ["--sensor-height", "'0'"]),
    # seeds
    (SCAN + ["--seed", "-1", "--noise", "0.01"], ["--seed", "'-1'"]),
    (RUN + ["--seed", "-1"], ["--seed", "'-1'"]),
    (COMPARE + ["--planners", "fixed", "--seed", "-1"], ["--seed", "'-1'"]),
    (DEMO + ["--seed", "-1"], ["--seed", "'-1'"]),
    (DEMO + ["--building-seed", "-1"], ["--building-seed", "'-1'"]),
    (GENERATE[:2] + ["--seed", "-1", "--out", "{tmp}/gen"], ["--seed", "'-1'"]),
    (RUN + ["--seed", "1.5"], ["--seed", "'1.5'"]),
    # planner parameters: numbers, whole numbers, booleans, text choices
    (RUN + ["--param", "c3=1e400"], ["c3=1e400", "whole number"]),
    (RUN + ["--param", "c3=2.5"], ["c3=2.5", "whole number"]),
    (RUN + ["--param", "d_s=1e400"], ["d_s=1e400", "finite"]),
    (RUN + ["--param", "K=inf"], ["K=inf", "finite"]),
    (RUN + ["--param", "gap_probes=2"], ["gap_probes=2", "true or false"]),
    (RUN + ["--param", "follow_one_boundary=maybe"], ["follow_one_boundary", "'maybe'"]),
    (RUN + ["--param", "follow_side=up"], ["follow_side", "'up'", "left"]),
    (RUN + ["--param", "clearance_metric=laser"], ["clearance_metric", "'laser'", "ray"]),
    (RUN + ["--param", "c3=8", "--param", "c3=12"], ["c3", "twice"]),
    (RUN + ["--param", "warp=1"], ["--param", "'warp'"]),
    # budgets
    (RUN + ["--max-time", "-5"], ["--max-time", "'-5'"]),
    (RUN + ["--max-time", "0"], ["--max-time", "'0'"]),
    (RUN + ["--max-decisions", "-5"], ["--max-decisions", "'-5'"]),
    (RUN + ["--max-decisions", "0"], ["--max-decisions", "'0'"]),
    (DEMO + ["--max-time", "0"], ["--max-time", "'0'"]),
    (COMPARE + ["--planners", "fixed", "--seeds", "0"], ["--seeds", "'0'"]),
    # voxel sizes
    (SCAN + ["--voxel", "-1"], ["--voxel", "'-1'"]),
    (
        ["export-cloud", "--run", "{tmp}", "--out", "{tmp}/c.ply", "--voxel", "-1"],
        ["--voxel", "'-1'"],
    ),
    # planner lists, and options spelt in full only
    (COMPARE + ["--planners", ""], ["--planners", "''"]),
    (COMPARE + ["--planners", " , "], ["--planners", "' , '"]),
    (COMPARE + ["--planners", "fixed,fixed"], ["--planners", "'fixed'", "twice"]),
    (COMPARE + ["--planners", "fixed", "--seedz", "2"], ["compare", "--seedz"]),
    (RUN + ["--max-dec", "5"], ["run", "--max-dec"]),
    (GENERATE + ["--rubble", "0.1"], ["scene generate", "--rubble"]),
    # output folders that are files
    (RUN[:-1] + ["{tmp}/file.txt"], ["--out", "file.txt", "existing file, not a folder"]),
    (RUN[:-1] + ["{tmp}/file.txt/run"], ["--out", "file.txt", "is a file, not a folder"]),
    (GENERATE[:-1] + ["{tmp}/file.txt"], ["--out", "file.txt", "existing file"]),
    # a pose starting with a minus sign
    (["scan", "--scene", "narrow-passage", "--pose", "-2,4,0"], ["--pose", "--pose=VALUE"]),
    # scene generator options
    (GENERATE + ["--d-gaps", "-1"], ["--d-gaps", "'-1'"]),
    (GENERATE + ["--rubble-density", "-0.5"], ["--rubble-density", "'-0.5'"]),
    (GENERATE + ["--extent", "nan,3"], ["--extent", "'nan,3'"]),
]


@pytest.mark.parametrize("argv, needles", BAD, ids=[" ".join(a[:1] + a[-2:]) for a, _ in BAD])
def test_bad_input_is_one_line_naming_it(tmp_path, capsys, argv, needles):
    (tmp_path / "folder.pcd").mkdir()
    (tmp_path / "file.txt").write_text("not a folder\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("amoeba-bullet"), err
    for needle in needles:
        assert needle in lines[0], (needle, err)
    assert "Traceback" not in err


def test_nothing_is_left_behind_by_a_refused_run(tmp_path, capsys):
    """A bad value leaves no output folder or cloud file behind."""
    assert main([a.replace("{tmp}", str(tmp_path)) for a in RUN] + ["--param", "c3=0"]) == 2
    assert main(SCAN + ["--range-max", "0.2", "--out", str(tmp_path / "e.pcd")]) == 2
    assert list(tmp_path.iterdir()) == []


def test_text_and_boolean_params_take_the_declared_types():
    params = parse_params(
        [
            "follow_side=left",
            "gap_probes=false",
            "clearance_metric=ray",
            "follow_one_boundary=YES",
            "c3=12",
            "d_s=0.12",
            "phi=90",
        ]
    )
    assert params == {
        "follow_side": "left",
        "gap_probes": False,
        "clearance_metric": "ray",
        "follow_one_boundary": True,
        "c3": 12,
        "d_s": 0.12,
        "phi": 90.0,
    }
    assert type(params["gap_probes"]) is bool and type(params["c3"]) is int
    assert type(params["phi"]) is float
    for word, value in (("true", True), ("1", True), ("no", False), ("0", False)):
        assert parse_params([f"gap_probes={word}"]) == {"gap_probes": value}


def test_text_params_reach_the_planner(tmp_path, capsys):
    out = tmp_path / "run"
    argv = [a.replace("{tmp}", str(tmp_path)) for a in RUN]
    assert (
        main(
            argv
            + ["--max-decisions", "2", "--param", "follow_side=left", "--param", "gap_probes=false"]
        )
        == 0
    )
    import json

    params = json.loads((out / "result.json").read_text())["params"]
    assert params["follow_side"] == "left" and params["gap_probes"] is False


def test_simulation_checks_the_planar_engine_like_the_bullet_one():
    for kwargs, needle in (
        ({"noise_std_m": -1.0}, "noise_std_m"),
        ({"seed": -1}, "seed"),
        ({"max_time_s": 0}, "max_time_s"),
        ({"max_decisions": 0}, "max_decisions"),
    ):
        with pytest.raises(UserInputError, match=needle):
            Simulation("narrow-passage", engine="planar", **kwargs)


def test_compare_seed_is_the_first_seed(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = [a.replace("{tmp}", str(tmp_path)) for a in COMPARE]
    assert (
        main(argv + ["--planners", "fixed", "--seed", "3", "--seeds", "2", "--max-decisions", "2"])
        == 0
    )
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["fixed-seed3", "fixed-seed4"]


def test_scan_without_out_says_nothing_was_written(capsys):
    assert main(SCAN + ["--range-max", "0.2"]) == 0
    line = capsys.readouterr().out
    assert "not written" in line and "no return within 0.2 m" in line


def test_file_system_errors_are_one_line(monkeypatch, capsys):
    from amoeba_bullet.commands import configs_cmd

    def full(args):
        raise OSError(28, "No space left on device", "out/result.json")

    monkeypatch.setattr(configs_cmd, "run", full)
    assert main(["configs"]) == 2
    err = capsys.readouterr().err
    assert err == "amoeba-bullet configs: error: 'out/result.json': No space left on device\n"


def test_other_errors_are_not_hidden(monkeypatch):
    from amoeba_bullet.commands import configs_cmd

    def bug(args):
        raise RuntimeError("a bug")

    monkeypatch.setattr(configs_cmd, "run", bug)
    with pytest.raises(RuntimeError, match="a bug"):
        main(["configs"])


def test_closed_stdout_ends_quietly():
    """``amoeba-bullet configs --json | head -1``: no traceback when the reader goes away."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "amoeba_bullet.cli", "configs", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # the reader leaves before anything is written
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == cli.EXIT_BROKEN_PIPE
    assert "Traceback" not in err and "Error" not in err, err


def _subparsers(parser: argparse.ArgumentParser) -> dict:
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def test_help_texts():
    commands = _subparsers(cli.build_parser())
    demo = commands["demo"].format_help()
    assert "``" not in demo
    engine = next(a for a in commands["demo"]._actions if "--engine" in a.option_strings)
    assert engine.help
    run = commands["run"].format_help()
    assert "(default shape-shifting)" in " ".join(run.split())
    for text in (run, commands["compare"].format_help()):
        flat = " ".join(text.split())
        assert all(name in flat for name in planner.PLANNER_NAMES)
        assert all(c in flat for c in FOLLOW_SIDES + CLEARANCE_METRICS)
    assert "--pose=-2,4,0" in " ".join(commands["scan"].format_help().split())
    for parser in [*commands.values(), *_subparsers(commands["scene"]).values()]:
        assert parser.allow_abbrev is False, parser.prog


def test_a_whole_valued_count_is_a_count():
    from amoeba_bullet.commands.params import parse_params

    assert parse_params(["c3=12.0"]) == {"c3": 12}
    with pytest.raises(Exception, match="whole number"):
        parse_params(["c3=12.5"])


def test_export_cloud_of_mismatched_scans_is_one_line(tmp_path, capsys):
    import numpy as np

    run = tmp_path / "run"
    run.mkdir()
    np.savez(run / "scans.npz", points=np.zeros((2, 3)), scan_index=np.array([0, 5]),
             time_s=np.zeros(1), origins=np.zeros((1, 3)))
    assert main(["export-cloud", "--run", str(run), "--out", str(tmp_path / "c.ply")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scans.npz is not a recorded run's scans" in err[0]


def test_an_out_file_whose_folder_is_a_file_names_the_file(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text("x")
    target = tmp_path / "a.yaml" / "x.ply"
    code = main(["scan", "--scene", "narrow-passage", "--pose", "2,2,0", "--out", str(target)])
    assert code == 2
    assert str(target) in capsys.readouterr().err


@pytest.mark.parametrize("args, needle", [
    (["--d-gaps", "0"], "--d-gaps: 0 is fewer than --d-only-rooms 1"),
    (["--rooms", "1,1"], "--rooms: expected [cols, rows]"),
    (["--start-goal", "across_d_gap", "--d-gaps", "0", "--d-only-rooms", "0"],
     "--start-goal: 'across_d_gap' needs --d-gaps >= 1"),
])
def test_generator_errors_name_the_options(tmp_path, capsys, args, needle):
    assert main(["scene", "generate", "--seed", "1", *args, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
