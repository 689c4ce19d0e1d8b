"""The paper's three claims (Figs. 9-11) at other sizes than the presets': gaps, walls,
rooms and pockets of the sizes in :data:`planner.claims.SIZE_GRID`, planar world, the example
catalogue.

    PYTHONPATH=. python benchmarks/claims_sizes.py [--seeds 5] [--workers 2]
        [--figures fig9,fig10,fig11] [--json out/claims-sizes.json]

Prints one markdown row per size (the claim's verdict and its figures) and a count per
figure; it is a measurement, not a test. Fig. 10's fixed robot runs one seed (its runs end
`unreachable` after a few hundred decisions; the oracle in T decides that no T reaches the
room). About 11 minutes on one core with 5 seeds (the table in planner/README.md).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from planner.claims import (
    CLAIM_PLANNERS,
    claim_verdict,
    oracle_lengths,
    size_variants,
    variant_runs,
)
from planner.scenarios import example_catalogue


def _job(args):
    figure, sizes, planner, seeds = args
    t = time.process_time()
    runs = variant_runs(figure, sizes, planner, example_catalogue(), seeds)
    return figure, sizes, planner, runs, time.process_time() - t


def _oracle(args):
    figure, sizes = args
    return figure, sizes, oracle_lengths(figure, sizes, example_catalogue())


def _key(figure: str, sizes: dict) -> str:
    return figure + " " + ", ".join(f"{k.removesuffix('_m')}={v:g}" for k, v in sizes.items())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds per planner and size")
    ap.add_argument("--workers", type=int, default=2, help="processes")
    ap.add_argument("--figures", default="fig9,fig10,fig11", help="comma-separated")
    ap.add_argument("--json", default=None, help="also write every run's figures here")
    a = ap.parse_args(argv)
    if a.seeds < 1 or a.workers < 1:
        ap.error(f"--seeds and --workers must be >= 1, got {a.seeds} and {a.workers}")
    figures = [f for f in a.figures.split(",") if f]
    variants = {f: size_variants(f) for f in figures}
    jobs, oracles = [], []
    for f, sizes_list in variants.items():
        for sizes in sizes_list:
            oracles.append((f, sizes))
            for name in CLAIM_PLANNERS[f]:
                seeds = range(1) if (f, name) == ("fig10", "fixed") else range(a.seeds)
                jobs.append((f, sizes, name, seeds))
    results: dict = {}
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        for f, sizes, lengths in pool.map(_oracle, oracles):
            results.setdefault(_key(f, sizes), {"figure": f, "sizes": sizes})["oracle"] = lengths
        for k, (f, sizes, name, runs, cpu) in enumerate(pool.map(_job, jobs), 1):
            results[_key(f, sizes)].setdefault("runs", {})[name] = runs
            print(f"[{k}/{len(jobs)}] {_key(f, sizes)} {name}: "
                  f"{runs['status'].count('reached')}/{len(runs['status'])} reached, "
                  f"{cpu:.1f} CPU s", file=sys.stderr, flush=True)
    print("| figure | sizes (m) | oracle m (T) | claim | figures |\n|---|---|---|---|---|")
    counts: dict = {}
    for r in results.values():
        verdict, text = claim_verdict(r["figure"], r["runs"], r["oracle"])
        r["verdict"], r["text"] = verdict, text
        counts.setdefault(r["figure"], {}).setdefault(verdict, 0)
        counts[r["figure"]][verdict] += 1
        o = r["oracle"]
        ot = f"{o['T']:.1f}" if math.isfinite(o["T"]) else "none"
        sizes = ", ".join(f"{k.removesuffix('_m')} {v:g}" for k, v in r["sizes"].items())
        print(f"| {r['figure']} | {sizes} | {o['any']:.1f} ({ot}) | {verdict} | {text} |")
    for f, c in counts.items():
        print(f"{f}: " + ", ".join(f"{v} {k}" for k, v in sorted(c.items())))
    print(f"{len(jobs)} jobs in {time.perf_counter() - t0:.0f} s wall")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as fh:
            json.dump(list(results.values()), fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
