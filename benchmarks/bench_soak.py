"""Soak: many runs in one worker process, as a batch worker does them, watching its memory
and open file descriptors. Not a test: prints the growth per 100 runs and writes JSON.

    python benchmarks/bench_soak.py                  # 500 planar runs, then 50 bullet runs
    python benchmarks/bench_soak.py --planar 100 --bullet 10 --json out/soak.json
    python benchmarks/bench_soak.py --quick          # 40 planar, 6 bullet

Every run goes through :func:`amoeba_bullet.batch.execute_run`, the function a batch worker
calls, in the process a one-worker batch (``--workers 1``) makes it in: planar runs in the
soak's own process, physics runs in a worker process of
:func:`amoeba_bullet.batch.run_locally`, replaced every ``BULLET_RUNS_PER_WORKER`` runs.
``--in-process`` makes every run in the soak's own process instead (how a one-worker batch
made physics runs before, and what grows). Planners and seeds cycle, the scene changes
every few runs (so a bullet worker closes its PyBullet world and loads the next one, as a
sweep over scenes makes it do). After each run the resident memory (``VmRSS`` of
/proc/<pid>/status, after a garbage collection) and the open descriptors (/proc/<pid>/fd)
of the process that made the run are sampled, by that process itself (``pids`` in the
JSON tell which). Growth is the slope of a least-squares line through the samples after a
warm-up (caches fill in the first runs), scaled to 100 runs; with few runs a single step
(the worker loading the next scene) weighs heavily, so read it with the samples
(``rss_mb``) and, for recycled workers, each worker's first and last sample
(``workers``) and the peak. Targets: < 20 MB per 100 runs, no descriptor growth.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

#: Runs whose samples are left out of the slope: the first runs fill the per-process caches
#: (robot catalogue, oracle paths, loaded scenes, PyBullet worlds).
WARMUP_FRACTION = 0.2

SCENES = ("narrow-passage", "building-small")
PLANNERS = ("shape-shifting", "fixed", "shape-shifting-no-memory", "bug2")
#: Runs in a row on one scene before the next one.
RUNS_PER_SCENE = 5


def rss_mb() -> float:
    """Resident memory of this process (MB, from /proc/self/status)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # the peak, in kB


def open_fds() -> int:
    """Open file descriptors of this process."""
    return len(os.listdir("/proc/self/fd"))


def soak_runs(engine: str, n: int, max_decisions: int,
              runs_per_scene: int = RUNS_PER_SCENE) -> list[dict]:
    """``n`` sweep entries of ``engine``, planners and seeds cycling, scenes in blocks of
    ``runs_per_scene``."""
    from amoeba_bullet.batch import check_spec, expand

    runs = []
    for i in range(n):
        scene = SCENES[(i // runs_per_scene) % len(SCENES)]
        spec = check_spec({"scenes": [scene], "planners": [PLANNERS[i % len(PLANNERS)]],
                           "seeds": [i], "engine": engine, "max_decisions": max_decisions})
        runs.append(expand(spec)[0])
    return runs


def growth(samples: list[float]) -> float:
    """Slope of the samples after the warm-up, per 100 runs."""
    skip = int(len(samples) * WARMUP_FRACTION)
    y = np.asarray(samples[skip:], float)
    if len(y) < 2:
        return float("nan")
    return float(np.polyfit(np.arange(len(y)), y, 1)[0] * 100.0)


def measured_run(run: dict) -> dict:
    """One run through the batch worker's function, then the memory and descriptors of the
    process that made it (sampled there, after a garbage collection)."""
    from amoeba_bullet.batch import execute_run

    result = execute_run(run)
    gc.collect()
    return {"status": result["status"], "pid": os.getpid(), "rss_mb": round(rss_mb(), 2),
            "fds": open_fds()}


def _samples(runs: list[dict], in_process: bool):
    """``measured_run`` of every run, in order, where a one-worker batch makes it (or in
    this process when ``in_process``)."""
    from amoeba_bullet.batch import _needs_recycling, run_locally

    if in_process or not _needs_recycling(runs):
        for run in runs:
            yield measured_run(run)
        return
    for _, fut in run_locally(runs, 1, True, measured_run):  # one worker: in order
        yield fut.result()


def _per_worker(samples: list[dict]) -> list[dict]:
    """Each process's runs and its first, last and peak resident memory (MB)."""
    out: dict[int, dict] = {}
    for s in samples:
        w = out.setdefault(s["pid"], {"pid": s["pid"], "runs": 0, "rss_first_mb": s["rss_mb"],
                                      "peak_rss_mb": s["rss_mb"]})
        w["runs"] += 1
        w["rss_last_mb"] = s["rss_mb"]
        w["peak_rss_mb"] = max(w["peak_rss_mb"], s["rss_mb"])
    return list(out.values())


def soak(engine: str, n: int, max_decisions: int, runs_per_scene: int = RUNS_PER_SCENE,
         verbose: bool = True, in_process: bool = False) -> dict:
    rss, fds, pids, statuses, samples = [], [], [], {}, []
    t0 = time.perf_counter()
    runs = soak_runs(engine, n, max_decisions, runs_per_scene)
    for i, sample in enumerate(_samples(runs, in_process)):
        samples.append(sample)
        statuses[sample["status"]] = statuses.get(sample["status"], 0) + 1
        rss.append(sample["rss_mb"])
        fds.append(sample["fds"])
        pids.append(sample["pid"])
        if verbose and (i + 1) % max(1, n // 10) == 0:
            print(f"  {engine} {i + 1}/{n}: RSS {rss[-1]:.1f} MB (pid {pids[-1]}), "
                  f"{fds[-1]} fds, {time.perf_counter() - t0:.0f} s", flush=True)
    skip = int(n * WARMUP_FRACTION)
    own = all(pid == os.getpid() for pid in pids)
    return {"engine": engine, "runs": n, "max_decisions": max_decisions,
            "runs_per_scene": runs_per_scene,
            "where": "this process" if own else "recycled worker processes",
            "wall_s": round(time.perf_counter() - t0, 1), "statuses": statuses,
            "rss_mb": rss, "fds": fds, "pids": pids, "workers": _per_worker(samples),
            "soak_process_rss_mb": round(rss_mb(), 2),
            "rss_after_warmup_mb": rss[skip] if rss else None,
            "rss_last_mb": rss[-1] if rss else None,
            "growth_mb_per_100_runs": round(growth(rss), 3),
            "peak_rss_mb": max(rss) if rss else None,
            "fd_growth_after_warmup": (fds[-1] - fds[skip]) if fds else None}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planar", type=int, default=500, help="planar runs (default 500)")
    ap.add_argument("--bullet", type=int, default=50, help="bullet runs (default 50)")
    ap.add_argument("--quick", action="store_true", help="40 planar and 6 bullet runs")
    ap.add_argument("--planar-decisions", type=int, default=300,
                    help="decision budget of a planar run (default 300)")
    ap.add_argument("--bullet-decisions", type=int, default=40,
                    help="decision budget of a bullet run (default 40)")
    ap.add_argument("--runs-per-scene", type=int, default=RUNS_PER_SCENE,
                    help=f"runs in a row on one scene (default {RUNS_PER_SCENE}); 1 changes "
                    "the scene, and a bullet worker its PyBullet world, every run")
    ap.add_argument("--in-process", action="store_true",
                    help="make the physics runs in this process too, not in recycled "
                    "worker processes as a one-worker batch does")
    ap.add_argument("--json", default="out/bench_soak.json", help="where to write the JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.planar, args.bullet = 40, 6
    report = {"python": platform.python_version(), "machine": platform.machine(),
              "cpus": os.cpu_count(), "start_rss_mb": round(rss_mb(), 2),
              "start_fds": open_fds(), "results": []}
    for engine, n, budget in (("planar", args.planar, args.planar_decisions),
                              ("bullet", args.bullet, args.bullet_decisions)):
        if n <= 0:
            continue
        res = soak(engine, n, budget, args.runs_per_scene, in_process=args.in_process)
        report["results"].append(res)
        print(f"{engine:6s}: {n} runs in {res['wall_s']:.0f} s ({res['where']}), RSS "
              f"{res['rss_after_warmup_mb']} -> {res['rss_last_mb']} MB, peak "
              f"{res['peak_rss_mb']} MB, growth {res['growth_mb_per_100_runs']:+.2f} MB "
              f"per 100 runs, descriptors {res['fd_growth_after_warmup']:+d} after warm-up "
              f"({res['statuses']})", flush=True)
        if len(res["workers"]) > 1:
            print("        per worker (runs: first -> last, peak MB): " + ", ".join(
                f"{w['runs']}: {w['rss_first_mb']:.0f} -> {w['rss_last_mb']:.0f}, "
                f"{w['peak_rss_mb']:.0f}" for w in res["workers"]), flush=True)
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
    print(f"written to {out}")
    return report


if __name__ == "__main__":
    main()
