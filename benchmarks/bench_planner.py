"""Planner benchmark: decision latency, planar-world throughput, and the claims table.

Usage: python benchmarks/bench_planner.py [--seeds 20] [--no-claims]
Prints figures; it is not a test.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from amoeba_bullet.bench import decision_latency as bench_latency
from planner import make_planner
from planner.claims import HEADER, run_many
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import example_catalogue, fig9_narrow_gap

CATALOGUE = example_catalogue()


def decision_latency(repeats: int = 300) -> tuple[float, float, int]:
    """Median and 90th percentile latency (ms) of one decide() of the paper's planner with
    360 points, c3 = 16 (:func:`amoeba_bullet.bench.decision_latency`)."""
    out = bench_latency("shape-shifting", repeats, CATALOGUE)
    return 1e3 * statistics.median(out), 1e3 * float(np.percentile(out, 90)), 360


def world_throughput(seeds: int = 10) -> tuple[float, int, float]:
    """Planar-world decisions per second (scan + decide + step) over full episodes: per
    wall-clock second and per CPU second of this process (steadier when other processes
    share the cores)."""
    sc = fig9_narrow_gap()
    world = sc.world()
    n = 0
    t = time.perf_counter()
    c = time.process_time()
    for seed in range(seeds):
        for name in ("shape-shifting", "fixed"):
            rec = run_episode(world, make_planner(name, CATALOGUE, seed=seed), sc.start_pose,
                              sc.goal, max_decisions=800)
            n += rec.decisions
    return n / (time.perf_counter() - t), n, n / (time.process_time() - c)


class _TimedWorld:
    """The world with the time spent in its own calls (scan, step, clearance) counted."""

    def __init__(self, world: PlanarWorld) -> None:
        self._world = world
        self.seconds = 0.0

    def __getattr__(self, name):
        attr = getattr(self._world, name)
        if name not in ("observe", "step", "clearance"):
            return attr

        def timed(*args, **kwargs):
            t = time.perf_counter()
            try:
                return attr(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t

        return timed


PLANNERS = ("shape-shifting", "shape-shifting-no-memory", "fixed", "bug2", "apf")


def per_planner(seeds: int = 10) -> list[tuple[str, int, float, float]]:
    """Per planner on Fig. 9: decisions, decisions per second of the whole loop, and the
    world's share (ms per decision in its scan, step and the episode's clearance check)."""
    sc = fig9_narrow_gap()
    rows = []
    for name in PLANNERS:
        # one untimed episode first (lazy imports, per-process caches)
        run_episode(sc.world(), make_planner(name, CATALOGUE, seed=0), sc.start_pose, sc.goal,
                    max_decisions=100)
        world = _TimedWorld(sc.world())
        n, total = 0, 0.0
        for seed in range(seeds):
            planner = make_planner(name, CATALOGUE, seed=seed)
            t = time.perf_counter()
            rec = run_episode(world, planner, sc.start_pose, sc.goal, max_decisions=800)
            total += time.perf_counter() - t
            n += rec.decisions
        rows.append((name, n, n / total, 1e3 * world.seconds / n))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--no-claims", action="store_true")
    args = ap.parse_args()
    med, p90, n_pts = decision_latency()
    print(f"decision latency, {n_pts} obstacle points, c3 = 16: median {med:.2f} ms, "
          f"p90 {p90:.2f} ms")
    rate, n, cpu_rate = world_throughput()
    print(f"planar world: {rate:.0f} decisions/s ({n} decisions, one core; "
          f"{cpu_rate:.0f} per CPU second)")
    print("\nper planner, Fig. 9, 10 seeds: the whole loop, and the world's own share (its "
          "scan, step and clearance calls)")
    print(f"{'planner':>26} {'decisions':>9} {'decisions/s':>11} {'world ms/decision':>17} "
          f"{'world alone, decisions/s':>24}")
    rows = per_planner()
    for name, n, rate, world_ms in rows:
        print(f"{name:>26} {n:>9} {rate:>11.0f} {world_ms:>17.3f} {1e3 / world_ms:>24.0f}")
    total_n = sum(n for _, n, _, _ in rows)
    world_s = sum(n * world_ms for _, n, _, world_ms in rows) / 1e3
    print(f"the planar world alone: {total_n / world_s:.0f} decisions/s over these "
          f"{total_n} decisions (one core); the rest of each loop is the planner's decide()")
    if args.no_claims:
        return
    seeds = range(args.seeds)
    print()
    print(HEADER)
    plan = {
        "fig9": ["shape-shifting", "shape-shifting-no-memory", "fixed", "bug2", "apf"],
        "fig10": ["shape-shifting", "shape-shifting-no-memory", "fixed", "bug2"],
        "fig11": ["shape-shifting", "shape-shifting-no-memory", "fixed", "bug2"],
    }
    for scenario, planners in plan.items():
        for name in planners:
            t = time.perf_counter()
            s = run_many(scenario, name, CATALOGUE, seeds)
            print(s.row(), f"<!-- {time.perf_counter() - t:.1f} s -->", flush=True)


if __name__ == "__main__":
    main()
