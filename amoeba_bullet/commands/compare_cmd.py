"""``amoeba-bullet compare``: several planners over several seeds in one scene."""

from __future__ import annotations

import argparse
import json
import re

from amoeba_bullet.commands import options

EPILOG = """examples:
  amoeba-bullet compare --scene narrow-passage --planners shape-shifting,fixed,bug2 \\
      --seeds 5 --engine planar --out out/cmp
  amoeba-bullet compare --scene narrow-passage --planners shape-shifting,fixed --seeds 3 \\
      --out out/cmp-bullet

--seeds N runs seeds S..S+N-1 for each planner, S being --seed (default 0).

writes into OUT: paths.png (every path overlaid), summary.md and summary.csv (success
rate, path length, ratio to the oracle, reconfigurations, boundary-following decisions,
mean and spread) and runs/PLANNER-seedN/result.json for every run.
"""


def register(sub) -> None:
    from amoeba_bullet.commands.run_cmd import PARAM_NOTE, PLANNER_HELP, add_run_arguments

    ap = sub.add_parser(
        "compare", help="compare planners over seeds in one scene (figure and table)",
        description="Run each planner for each seed in one scene and write one figure with "
        "all paths overlaid and a table of success rate, path length, ratio to the oracle, "
        "reconfigurations and boundary-following decisions.",
        epilog=f"{EPILOG}\n{PARAM_NOTE}", formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(ap, seed_help="first seed of the planner and the noise, an integer "
                      ">= 0 (default 0); the runs use --seed .. --seed + --seeds - 1")
    ap.add_argument("--planners", required=True, metavar="NAMES",
                    help=f"comma-separated planner names, each once, of: {PLANNER_HELP}")
    ap.add_argument("--seeds", type=options.positive_int, default=5, metavar="N",
                    help="number of seeds per planner, >= 1 (default 5)")
    ap.add_argument("--out", required=True, help="output folder")
    ap.set_defaults(func=run)


def run(args) -> int:
    import planner as planner_pkg
    from amoeba_bullet.commands.params import parse_params
    from amoeba_bullet.commands.run_cmd import simulation_from_args
    from amoeba_bullet.errors import UserInputError
    from amoeba_bullet.figures import overlay_figure
    from amoeba_bullet.progress import progress_bar
    from amoeba_bullet.run_output import prepare_out_dir, write_run
    from amoeba_bullet.simulation import load_scene
    from amoeba_bullet.summary import markdown_table, summarise, write_summary

    valid = ", ".join(planner_pkg.PLANNER_NAMES)
    names = [n.strip() for n in args.planners.split(",") if n.strip()]
    if not names:
        raise UserInputError(f"--planners {args.planners!r}: expected at least one planner "
                             f"name, comma-separated, of {valid}")
    for i, n in enumerate(names):
        if n not in planner_pkg.PLANNER_NAMES and ":" not in n:
            raise UserInputError(f"--planners: unknown planner {n!r}; valid planners are "
                                 f"{valid}, or package.module:Class or file.py:Class")
        if n in names[:i]:
            raise UserInputError(f"--planners {args.planners!r}: planner {n!r} is listed "
                                 "twice; expected each planner once")
    seeds = range(args.seed, args.seed + args.seeds)
    parse_params(args.param)
    scene = load_scene(args.scene)
    out = prepare_out_dir(args.out)
    results, paths = [], []
    jobs = [(n, s) for n in names for s in seeds]
    for name, seed in progress_bar(jobs, desc="compare"):
        with simulation_from_args(args, planner=name, seed=seed) as sim:
            sim.run()
            folder = re.sub(r"[^A-Za-z0-9_.-]+", "_", sim.planner_name)
            res = write_run(sim, out / "runs" / f"{folder}-seed{seed}", figures=False)
            results.append(res)
            paths.append((name, sim.trajectory))
    rows = summarise(results)
    write_summary(rows, out)
    overlay_figure(scene, paths, out / "paths.png",
                   title=f"{scene.name}: {len(names)} planners x {args.seeds} seeds")
    print(markdown_table(rows))
    print(json.dumps({"out": str(out), "runs": len(results)}))
    return 0
