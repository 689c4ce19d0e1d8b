"""``amoeba-bullet batch``: a sweep of runs in parallel, resumable."""

from __future__ import annotations

import argparse
import json
import os
import sys

EPILOG = """examples:
  amoeba-bullet batch sweep.yaml --out out/sweep               # local worker processes
  amoeba-bullet batch sweep.yaml --out out/sweep --workers 1   # one at a time (physics: in a
                                                               # worker replaced every 20 runs)
  amoeba-bullet batch sweep.yaml --out out/sweep --scheduler tcp://127.0.0.1:8786

sweep.yaml:
  scenes: [narrow-passage]
  generator_seeds: [3]
  planners: [shape-shifting, shape-shifting-no-memory, fixed]
  seeds: 5
  engine: planar
  params: {c3: [12, 16]}

Results go to OUT/results.jsonl, one line per finished run; run the same command again to
resume (finished runs are skipped). OUT/summary.md and OUT/summary.csv hold the table.
"""


def register(sub) -> None:
    ap = sub.add_parser(
        "batch", help="run a sweep (scenes x planners x seeds x parameter grid) in parallel",
        description="Run every combination of a sweep file headless, in parallel worker "
        "processes (one PyBullet client each) or on an existing Dask cluster; append each "
        "finished run to OUT/results.jsonl and resume from it when run again.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", help="sweep file (YAML)")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--workers", type=int, default=None,
                    help="local worker processes (default: the sweep file's 'workers', "
                    "else 2 or the number of cores if fewer)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="address of a Dask distributed scheduler to run on instead")
    ap.set_defaults(func=run)


def run(args) -> int:
    from amoeba_bullet.batch import load_spec, run_batch
    from amoeba_bullet.errors import UserInputError
    from amoeba_bullet.summary import markdown_table

    if args.workers is not None and args.workers < 1:
        raise UserInputError(f"--workers {args.workers}: expected at least 1")
    spec = load_spec(args.spec)
    workers = args.workers or spec.get("workers") or min(2, os.cpu_count() or 1)
    info = run_batch(spec, args.out, workers=workers, scheduler=args.scheduler)
    if info.get("other_lines"):
        print(f"amoeba-bullet batch: note: {info['other_lines']} lines of "
              f"{info['results']} belong to no run of this sweep (another sweep's, or "
              "written by an older version whose run keys lacked the budgets and the scene "
              "digest); they are kept and not counted", file=sys.stderr)
    print(markdown_table(info["summary"]))
    info.pop("summary")
    print(json.dumps(info))
    if info.get("failed"):
        print(f"amoeba-bullet batch: error: {info['failed']} runs failed (the first: "
              f"{info['first_failure']}); they are listed in {info['failures']} and run again "
              "when the same command is repeated", file=sys.stderr)
        return 1
    return 0
