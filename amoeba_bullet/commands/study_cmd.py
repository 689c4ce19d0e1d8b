"""``amoeba-bullet study``: the navigation study (every planner, many generated buildings)."""

from __future__ import annotations

import argparse

from amoeba_bullet.commands import options

EPILOG = """examples:
  amoeba-bullet study --out docs/results                 # the whole study (resumable)
  amoeba-bullet study --out out/study --buildings 10 --bullet-buildings 2
  amoeba-bullet study --out out/study --engines planar
"""


def register(sub) -> None:
    ap = sub.add_parser(
        "study", help="run the navigation study and write results.md with figures",
        description="Run every planner on generated collapsed buildings (seeds from 1000, "
        "generator defaults) and the presets in the planar engine, and the shape-shifting "
        "and fixed robots on the first buildings in physics; write results.md, success.png "
        "and path_ratio.png into --out. Interrupted, the same command resumes it.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--buildings", type=options.positive_int, default=50, metavar="N",
                    help="generated buildings in the planar engine, >= 1 (default 50)")
    ap.add_argument("--bullet-buildings", type=options.positive_int, default=10, metavar="N",
                    help="of them, how many also in physics, >= 1 (default 10)")
    ap.add_argument("--engines", default="planar,bullet", metavar="LIST",
                    help="comma-separated engines to run: planar, bullet (default both)")
    ap.add_argument("--max-decisions", type=options.positive_int, default=1500, metavar="N",
                    help="decision budget per run, >= 1 (default 1500)")
    ap.add_argument("--workers", type=options.positive_int, default=2, metavar="N",
                    help="worker processes, >= 1 (default 2)")
    ap.set_defaults(func=run)


def run(args) -> int:
    from amoeba_bullet.errors import UserInputError
    from amoeba_bullet.study import StudyPlan, run_study

    engines = [e.strip() for e in args.engines.split(",") if e.strip()]
    bad = [e for e in engines if e not in ("planar", "bullet")]
    if not engines or bad:
        raise UserInputError(f"--engines {args.engines!r}: expected planar, bullet or both, "
                             "comma-separated")
    if args.bullet_buildings > args.buildings:
        raise UserInputError(f"--bullet-buildings {args.bullet_buildings}: expected at most "
                             f"--buildings ({args.buildings})")
    plan = StudyPlan(buildings=args.buildings, bullet_buildings=args.bullet_buildings,
                     max_decisions=args.max_decisions, workers=args.workers)
    path = run_study(args.out, plan, engines=tuple(engines))
    print(path)
    return 0
