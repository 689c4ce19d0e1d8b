"""Batch throughput: runs per minute with 1 and 2 local worker processes, planar and bullet
engines. Prints figures; not a test."""

from amoeba_bullet.bench import batch_run


def measure(engine: str, workers: int, seeds: int, max_decisions: int) -> float:
    """Runs per minute of one batch (a fresh process, as the command runs)."""
    r = batch_run(engine, workers, seeds, max_decisions)
    return r["ran"] / r["wall_s"] * 60.0


if __name__ == "__main__":
    for engine, seeds, budget in (("planar", 4, 300), ("bullet", 2, 40)):
        per_min = {w: measure(engine, w, seeds, budget) for w in (1, 2)}
        print(f"{engine:6s} engine ({budget} decisions max): "
              f"{per_min[1]:6.1f} runs/min with 1 worker, {per_min[2]:6.1f} with 2 "
              f"(x{per_min[2] / per_min[1]:.2f})")
