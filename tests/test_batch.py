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
