"""Where a batch makes its runs: physics runs in worker processes replaced every few runs
(with one worker too), planar runs of a one-worker batch in the batch's own process."""

import os

import pytest

import amoeba_bullet.batch as batch
from amoeba_bullet.batch import check_spec, read_done, run_batch


def _pid_of(run: int, die_on: int = -1) -> int:
    """A task for the worker processes: the pid that made ``run``; dies on ``die_on``."""
    if run == die_on:
        os._exit(3)
    return os.getpid()


def test_recycled_workers_make_every_run_and_at_most_the_limit_each(monkeypatch):
    monkeypatch.setattr(batch, "BULLET_RUNS_PER_WORKER", 2)
    got = {run: fut.result() for run, fut in batch.run_locally(list(range(5)), 1, True,
                                                                _pid_of)}
    assert sorted(got) == list(range(5))  # every run once, none waiting forever
    pids = [got[run] for run in range(5)]
    assert os.getpid() not in pids
    assert pids[0] == pids[1] != pids[2] == pids[3] != pids[4]  # a new process every 2


def test_a_worker_that_dies_fails_its_run_only_and_is_replaced():
    from concurrent.futures.process import BrokenProcessPool

    got = dict(batch.run_locally(list(range(3)), 1, True, _pid_of, 1))
    assert sorted(got) == [0, 1, 2]
    with pytest.raises(BrokenProcessPool):
        got[1].result()
    assert got[0].result() != got[2].result()  # the run after it, in a new process


def _spec(engine: str, seeds: int) -> dict:
    return check_spec({"scenes": ["narrow-passage"], "planners": ["fixed"], "seeds": seeds,
                       "engine": engine, "max_decisions": 1})


def test_one_worker_planar_batch_runs_in_this_process(tmp_path):
    info = run_batch(_spec("planar", 2), tmp_path / "out", workers=1, progress=False)
    assert info["ran"] == 2
    rows = read_done(tmp_path / "out" / "results.jsonl").values()
    assert {r["worker_pid"] for r in rows} == {os.getpid()}


@pytest.mark.slow
def test_one_worker_physics_batch_runs_in_recycled_processes(tmp_path, monkeypatch):
    monkeypatch.setattr(batch, "BULLET_RUNS_PER_WORKER", 2)
    out = tmp_path / "out"
    info = run_batch(_spec("bullet", 3), out, workers=1, progress=False)
    assert (info["ran"], info["failed"]) == (3, 0)
    lines = (out / "results.jsonl").read_text(encoding="utf-8").splitlines()
    rows = list(read_done(out / "results.jsonl").values())
    assert len(lines) == len(rows) == 3  # every run written, each once
    pids = [r["worker_pid"] for r in rows]
    assert os.getpid() not in pids  # never in the batch's own process
    assert len(set(pids)) == 2  # 3 runs, a new process after every 2
    assert max(pids.count(p) for p in set(pids)) == 2
    again = run_batch(_spec("bullet", 3), out, workers=1, progress=False)
    assert (again["ran"], again["skipped"]) == (0, 3)  # resumed: nothing runs twice
