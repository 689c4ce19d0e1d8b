"""Batch sweeps: expansion, resumption after SIGKILL, local processes and a Dask cluster."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from amoeba_bullet.batch import check_spec, expand, load_spec, read_done, run_batch
from amoeba_bullet.errors import UserInputError

SPEC = {
    "scenes": ["narrow-passage"],
    "planners": ["shape-shifting", "fixed"],
    "seeds": 2,
    "engine": "planar",
    "params": {"c3": [12, 16]},
    "max_decisions": 120,
}


def _write_spec(tmp_path: Path, spec: dict) -> Path:
    import yaml

    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return path


def _comparable(rows):
    drop = {"wall_time_s", "worker_pid"}
    return {r["run_key"]: {k: v for k, v in r.items() if k not in drop} for r in rows}


def test_expand_covers_the_grid_with_unique_keys():
    runs = expand(check_spec(dict(SPEC)))
    assert len(runs) == 1 * 2 * 2 * 2
    assert len({r["run_key"] for r in runs}) == len(runs)
    assert {r["grid"]["c3"] for r in runs} == {12, 16}


@pytest.mark.parametrize("change, match", [
    ({"planners": ["nope"]}, "unknown planner 'nope'"),
    ({"seeds": 0}, "seeds"),
    ({"engine": "gazebo"}, "engine 'gazebo'"),
    ({"scenes": ["no-such-preset"]}, "no-such-preset"),
    ({"params": {"c3": [0]}}, "c3"),
])
def test_bad_sweep_is_a_clear_error(change, match):
    with pytest.raises(UserInputError, match=match):
        check_spec({**SPEC, **change})


def test_unknown_sweep_key(tmp_path):
    path = _write_spec(tmp_path, {**SPEC, "sedes": 3})
    with pytest.raises(UserInputError, match="unknown key 'sedes'"):
        load_spec(path)


def test_local_batch_writes_lines_and_resumes(tmp_path):
    spec = check_spec(dict(SPEC))
    info = run_batch(spec, tmp_path / "out", workers=1, progress=False)
    assert info["ran"] == 8 and info["skipped"] == 0
    rows = read_done(tmp_path / "out" / "results.jsonl")
    assert len(rows) == 8
    for row in rows.values():
        assert {"scene", "planner", "seed", "engine", "grid", "status"} <= set(row)
    again = run_batch(spec, tmp_path / "out", workers=1, progress=False)
    assert again["ran"] == 0 and again["skipped"] == 8
    assert (tmp_path / "out" / "summary.md").read_text().count("|") > 10


@pytest.mark.slow
def test_batch_killed_halfway_completes_each_run_once(tmp_path):
    spec = _write_spec(tmp_path, {**SPEC, "seeds": 3})
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "amoeba_bullet.cli", "batch", str(spec), "--out", str(out),
           "--workers", "2"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    results = out / "results.jsonl"
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        if results.exists() and len(results.read_text().splitlines()) >= 3:
            break
        if proc.poll() is not None:
            break
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    n_before = len(read_done(results))
    assert 0 < n_before < 12, "the batch should have been killed halfway"
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = [json.loads(x) for x in results.read_text().splitlines() if x.strip()]
    keys = [r["run_key"] for r in lines]
    assert len(keys) == 12 and len(set(keys)) == 12
    assert json.loads(done.stdout.strip().splitlines()[-1])["skipped"] == n_before


@pytest.mark.slow
def test_dask_cluster_gives_the_local_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = check_spec({**SPEC, "seeds": 1})
    local = run_batch(spec, tmp_path / "local", workers=1, progress=False)
    assert local["ran"] == 4
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        remote = run_batch(spec, tmp_path / "dask", scheduler=cluster.scheduler_address,
                           progress=False)
    assert remote["ran"] == 4
    a = _comparable(read_done(tmp_path / "local" / "results.jsonl").values())
    b = _comparable(read_done(tmp_path / "dask" / "results.jsonl").values())
    assert a == b


def test_unreachable_scheduler_is_a_clear_error(tmp_path):
    spec = check_spec({**SPEC, "seeds": 1, "planners": ["fixed"], "params": {}})
    with pytest.raises(UserInputError, match="--scheduler"):
        run_batch(spec, tmp_path / "x", scheduler="tcp://127.0.0.1:1", progress=False,
                  connect_timeout_s=2)


@pytest.mark.parametrize("change, match", [
    ({"max_decisions": "abc"}, "max_decisions 'abc': expected an integer > 0"),
    ({"max_decisions": 0}, "max_decisions 0"),
    ({"max_time_s": [1]}, r"max_time_s \[1\]: expected a number > 0"),
    ({"max_time_s": -5}, "max_time_s -5"),
    ({"workers": 0}, "workers 0"),
    ({"configuration": "Q"}, "configuration 'Q'"),
    ({"planners": ["fixed", "fixed"]}, "planners lists 'fixed' twice"),
    ({"seeds": [0, 0]}, "seeds lists 0 twice"),
    ({"params": {"c3": [12, 12]}}, "params 'c3' lists 12 twice"),
    ({"scenes": ["narrow-passage", "narrow-passage"]}, "lists 'narrow-passage' twice"),
    ({"generator_seeds": [-1]}, "generator_seeds entry -1"),
])
def test_bad_budgets_and_duplicates_are_clear_errors(change, match):
    with pytest.raises(UserInputError, match=match):
        check_spec({**SPEC, **change})


def test_a_bad_scene_entry_names_the_sweep_entry(tmp_path):
    path = _write_spec(tmp_path, {**SPEC, "scenes": ["nope.yaml"]})
    with pytest.raises(UserInputError, match="sweep file: scenes entry 'nope.yaml'") as exc:
        load_spec(path)
    assert "--scene" not in str(exc.value)


def _two_scene_files(tmp_path: Path) -> list[str]:
    """Two small scene files of the same name in two folders, with different goals."""
    import yaml

    paths = []
    for folder, gx in (("a", 5.0), ("b", 4.5)):
        (tmp_path / folder).mkdir()
        scene = {"name": "s", "size": [6.0, 4.0], "boundary": {"height": 1.0, "thickness": 0.2},
                 "start": {"xy": [1.0, 2.0], "yaw_deg": 0}, "goal": {"xy": [gx, 2.0]},
                 "boxes": [{"center": [3.0, 0.8, 0.3], "size": [0.4, 0.4, 0.6]}]}
        (tmp_path / folder / "s.yaml").write_text(yaml.safe_dump(scene))
        paths.append(f"{folder}/s.yaml")
    return paths


def test_scene_files_of_the_same_name_are_two_scenes(tmp_path):
    spec = {**SPEC, "scenes": _two_scene_files(tmp_path), "planners": ["fixed"], "seeds": 1,
            "params": {}, "max_decisions": 5}
    info = run_batch(load_spec(_write_spec(tmp_path, spec)), tmp_path / "out", workers=1,
                     progress=False)
    assert info["runs"] == 2 and info["ran"] == 2
    assert len(read_done(tmp_path / "out" / "results.jsonl")) == 2
    assert sorted(r["scene"] for r in info["summary"]) == ["a/s.yaml", "b/s.yaml"]
    table = (tmp_path / "out" / "summary.md").read_text()
    assert "a/s.yaml" in table and "b/s.yaml" in table


def test_identical_scene_files_are_refused(tmp_path):
    a, b = _two_scene_files(tmp_path)
    (tmp_path / b).write_text((tmp_path / a).read_text())
    spec = {**SPEC, "scenes": [a, b]}
    with pytest.raises(UserInputError, match="'a/s.yaml' and 'b/s.yaml' are identical"):
        expand(load_spec(_write_spec(tmp_path, spec)))


def test_changed_budget_or_scene_runs_again(tmp_path):
    spec = {**SPEC, "scenes": _two_scene_files(tmp_path)[:1], "planners": ["fixed"],
            "seeds": 1, "params": {}, "max_decisions": 5}
    out = tmp_path / "out"
    assert run_batch(load_spec(_write_spec(tmp_path, spec)), out, workers=1,
                     progress=False)["ran"] == 1
    again = run_batch(load_spec(_write_spec(tmp_path, {**spec, "max_decisions": 6})), out,
                      workers=1, progress=False)
    assert again["ran"] == 1 and again["skipped"] == 0
    scene = tmp_path / "a" / "s.yaml"
    scene.write_text(scene.read_text() + "# edited\n")
    edited = run_batch(load_spec(_write_spec(tmp_path, spec)), out, workers=1, progress=False)
    assert edited["ran"] == 1
    assert len(read_done(out / "results.jsonl")) == 3  # nothing written before is lost


def test_summary_has_a_row_per_grid_point(tmp_path):
    spec = check_spec({**SPEC, "planners": ["fixed"], "seeds": 1, "max_decisions": 5})
    info = run_batch(spec, tmp_path / "out", workers=1, progress=False)
    assert sorted(r["params"] for r in info["summary"]) == ["c3=12", "c3=16"]
    assert all(r["runs"] == 1 for r in info["summary"])
    header = (tmp_path / "out" / "summary.csv").read_text().splitlines()[0]
    assert header.startswith("scene,params,planner,runs")


def test_malformed_scheduler_address_is_a_clear_error(tmp_path):
    spec = check_spec({**SPEC, "seeds": 1, "planners": ["fixed"], "params": {}})
    with pytest.raises(UserInputError, match="--scheduler 'foo'"):
        run_batch(spec, tmp_path / "x", scheduler="foo", progress=False, connect_timeout_s=2)


def test_sweep_workers_key_is_used(tmp_path, monkeypatch):
    import amoeba_bullet.batch as batch
    from amoeba_bullet.cli import main

    seen = {}

    def fake_run_batch(spec, out, workers, scheduler):
        seen["workers"] = workers
        return {"summary": [], "runs": 0, "other_lines": 0}

    monkeypatch.setattr(batch, "run_batch", fake_run_batch)
    path = _write_spec(tmp_path, {**SPEC, "workers": 3})
    assert main(["batch", str(path), "--out", str(tmp_path / "o")]) == 0
    assert seen["workers"] == 3
    assert main(["batch", str(path), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    assert seen["workers"] == 1


def test_check_spec_refuses_unknown_keys_too():
    with pytest.raises(UserInputError, match="unknown key 'colour'"):
        check_spec({**SPEC, "colour": 1})


def test_lines_of_no_run_of_this_sweep_are_kept_and_reported(tmp_path):
    spec = check_spec({**SPEC, "planners": ["fixed"], "seeds": 1, "params": {},
                       "max_decisions": 5})
    out = tmp_path / "out"
    out.mkdir()
    old = {"run_key": '{"old": "format"}', "status": "reached", "planner": "fixed"}
    (out / "results.jsonl").write_text(json.dumps(old) + "\n")
    info = run_batch(spec, out, workers=1, progress=False)
    assert info["ran"] == 1 and info["other_lines"] == 1
    assert old["run_key"] in read_done(out / "results.jsonl")


def test_a_failing_run_does_not_stop_the_others_and_runs_again_on_resume(tmp_path):
    import yaml

    from amoeba_bullet.cli import main

    good, bad = _two_scene_files(tmp_path)
    scene = yaml.safe_load((tmp_path / bad).read_text())
    scene["start"]["xy"] = [0.45, 2.0]  # the point is free, but "T" reaches into the wall
    (tmp_path / bad).write_text(yaml.safe_dump(scene))
    spec = _write_spec(tmp_path, {**SPEC, "scenes": [good, bad], "planners": ["fixed"],
                                  "seeds": 2, "params": {}, "max_decisions": 5})
    out = tmp_path / "out"
    assert main(["batch", str(spec), "--out", str(out), "--workers", "1"]) == 1
    assert len(read_done(out / "results.jsonl")) == 2  # the good scene's two seeds
    failed = [json.loads(x) for x in (out / "failed.jsonl").read_text().splitlines()]
    assert len(failed) == 2 and all("overlaps an obstacle" in f["error"] for f in failed)
    assert {f["scene_label"] for f in failed} == {bad}
    info = run_batch(load_spec(spec), out, workers=2, progress=False)  # resumed: retried
    assert info["skipped"] == 2 and info["failed"] == 2 and info["ran"] == 0
