"""Batch throughput: runs per minute with 1 and 2 local worker processes, planar and bullet
engines. Prints figures; not a test."""

import tempfile
import time

from amoeba_bullet.batch import check_spec, run_batch


def measure(engine: str, workers: int, seeds: int, max_decisions: int) -> float:
    spec = check_spec({"scenes": ["narrow-passage"], "planners": ["shape-shifting", "fixed"],
                       "seeds": seeds, "engine": engine, "max_decisions": max_decisions})
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        info = run_batch(spec, out, workers=workers, progress=False)
        dt = time.perf_counter() - t0
    return info["ran"] / dt * 60.0


if __name__ == "__main__":
    for engine, seeds, budget in (("planar", 4, 300), ("bullet", 2, 40)):
        per_min = {w: measure(engine, w, seeds, budget) for w in (1, 2)}
        print(f"{engine:6s} engine ({budget} decisions max): "
              f"{per_min[1]:6.1f} runs/min with 1 worker, {per_min[2]:6.1f} with 2 "
              f"(x{per_min[2] / per_min[1]:.2f})")
