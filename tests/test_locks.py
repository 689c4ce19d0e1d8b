"""One writer per folder: real processes racing for a batch or run folder, and a lock left
behind by a killed process."""

import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from amoeba_bullet import locks
from amoeba_bullet.batch import check_spec, read_done, run_batch

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}

#: A process that takes FOLDER's lock, says whether it got it, and holds it until its
#: stdin is closed (so the test decides when it ends: no timing involved).
HOLDER = """
import sys
from amoeba_bullet import locks
try:
    locks.take(sys.argv[1])
except locks.FolderBusyError as exc:
    print("busy", exc, flush=True)
    sys.exit(2)
print("held", flush=True)
sys.stdin.read()
"""

SPEC = {"scenes": ["narrow-passage"], "planners": ["fixed"], "seeds": 2, "engine": "planar",
        "max_decisions": 20}


def _holder(folder: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", HOLDER, str(folder)], env=ENV, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "amoeba_bullet.cli", *args], env=ENV,
                          capture_output=True, text=True, timeout=300)


def _release(proc: subprocess.Popen) -> None:
    proc.stdin.close()
    assert proc.wait(timeout=30) == 0


def test_racing_processes_get_the_folder_once(tmp_path):
    procs = [_holder(tmp_path) for _ in range(4)]
    lines = [p.stdout.readline().split() for p in procs]
    winners = [p for p, line in zip(procs, lines, strict=True) if line[0] == "held"]
    assert len(winners) == 1, lines
    for p, line in zip(procs, lines, strict=True):
        if p is not winners[0]:
            assert p.wait(timeout=30) == 2
            assert line[0] == "busy" and f"pid {winners[0].pid}" in " ".join(line)
    record = json.loads((tmp_path / locks.LOCK_NAME).read_text())
    assert record["pid"] == winners[0].pid and record["host"] == socket.gethostname()
    _release(winners[0])
    assert not (tmp_path / locks.LOCK_NAME).exists(), "a released folder keeps no lock file"


@pytest.mark.slow  # a CLI process or a batch: the robot catalogue takes seconds to build
def test_second_batch_on_a_folder_is_refused_naming_the_holder(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(yaml.safe_dump(SPEC), encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    holder = _holder(out)
    assert holder.stdout.readline().strip() == "held"
    refused = _cli("batch", str(spec), "--out", str(out), "--workers", "1")
    assert refused.returncode == 2
    lines = refused.stderr.strip().splitlines()
    assert len(lines) == 1, refused.stderr
    assert lines[0].startswith("amoeba-bullet batch: error: --out")
    for needle in (f"pid {holder.pid}", f"host {socket.gethostname()}", "since 20"):
        assert needle in lines[0], lines[0]
    assert not (out / "results.jsonl").exists(), "the refused batch ran nothing"
    _release(holder)
    done = _cli("batch", str(spec), "--out", str(out), "--workers", "1")
    assert done.returncode == 0, done.stderr
    assert len(read_done(out / "results.jsonl")) == 2


@pytest.mark.slow  # a CLI process or a batch: the robot catalogue takes seconds to build
def test_second_run_on_a_run_folder_is_refused(tmp_path):
    holder = _holder(tmp_path)
    assert holder.stdout.readline().strip() == "held"
    refused = _cli("run", "--scene", "narrow-passage", "--planner", "fixed", "--engine",
                   "planar", "--max-decisions", "3", "--out", str(tmp_path))
    assert refused.returncode == 2
    (line,) = refused.stderr.strip().splitlines()
    assert line.startswith("amoeba-bullet run: error: --out") and f"pid {holder.pid}" in line
    assert not (tmp_path / "result.json").exists()
    _release(holder)


@pytest.mark.slow  # a CLI process or a batch: the robot catalogue takes seconds to build
def test_a_killed_holders_lock_is_taken_over_with_a_note(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(yaml.safe_dump(SPEC), encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    holder = _holder(out)
    assert holder.stdout.readline().strip() == "held"
    holder.send_signal(signal.SIGKILL)
    holder.wait(timeout=30)
    assert (out / locks.LOCK_NAME).exists(), "a killed process leaves its record"
    done = _cli("batch", str(spec), "--out", str(out), "--workers", "1")
    assert done.returncode == 0, done.stderr
    notes = [x for x in done.stderr.splitlines() if "stale lock" in x]
    assert len(notes) == 1, done.stderr
    assert f"pid {holder.pid}" in notes[0] and "that process is gone" in notes[0]
    assert not (out / locks.LOCK_NAME).exists()


def test_a_record_from_another_host_is_refused(tmp_path):
    (tmp_path / locks.LOCK_NAME).write_text(json.dumps(
        {"pid": 1, "host": "elsewhere.invalid", "started": "2026-01-01T00:00:00Z"}))
    with pytest.raises(locks.FolderBusyError, match="elsewhere.invalid.*another host"):
        locks.FolderLock(tmp_path).acquire()


@pytest.mark.slow  # a CLI process or a batch: the robot catalogue takes seconds to build
def test_one_process_may_take_a_folder_twice_and_a_batch_releases_it(tmp_path):
    out = tmp_path / "out"
    spec = check_spec({**SPEC, "seeds": 1})
    run_batch(spec, out, workers=1, progress=False)
    assert not locks.is_taken(out) and not (out / locks.LOCK_NAME).exists()
    with locks.held(out):
        with locks.held(out):  # nested: counted, not refused
            assert locks.is_taken(out)
        assert locks.is_taken(out)
        info = run_batch(spec, out, workers=1, progress=False)  # the same process: allowed
        assert info["skipped"] == 1
    assert not locks.is_taken(out)


def test_a_process_holds_only_the_folder_it_prepared_last(tmp_path):
    from amoeba_bullet.run_output import prepare_out_dir

    first, second = tmp_path / "a", tmp_path / "b"
    prepare_out_dir(first)
    assert locks.is_taken(first) and (first / locks.LOCK_NAME).exists()
    prepare_out_dir(first)  # again: still one hold
    prepare_out_dir(second)
    assert locks.is_taken(second) and not locks.is_taken(first)
    assert not (first / locks.LOCK_NAME).exists()
    holder = _holder(first)  # another process may now take the first folder
    assert holder.stdout.readline().strip() == "held"
    _release(holder)
    prepare_out_dir(tmp_path / "c", lock=False)
    assert locks.is_taken(second), "an unlocked prepare leaves the held folder alone"
    locks.release_all()
    assert not (second / locks.LOCK_NAME).exists()
