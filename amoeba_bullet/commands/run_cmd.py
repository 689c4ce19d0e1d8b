"""``amoeba-bullet run``: one planner in one scene, results and figures written to a folder."""

from __future__ import annotations

import argparse
import json

from amoeba_bullet.commands import options

EPILOG = """examples:
  amoeba-bullet run --scene narrow-passage --planner shape-shifting --seed 1 --out out/run1
  amoeba-bullet run --scene narrow-passage --planner fixed --config T --engine planar --out out/r2
  amoeba-bullet run --scene my.yaml --planner shape-shifting --param c3=24 --param d_s=0.12 \\
      --max-time 600 --gif --out out/r3
  amoeba-bullet run --scene narrow-passage --planner my_planners.py:GoalSeeker --out out/r4

"""

#: How --param values are written (``run`` and ``compare`` epilogs).
PARAM_NOTE = """\
--param keys are the planner's parameter names (see planner/README.md) or the paper's
symbols c1..c4, K, d_s, phi_deg, D_fo, xi, l, delta. Values take the parameter's type:
numbers (whole numbers for counts such as c3), true/false (also yes/no, 1/0) for switches
such as gap_probes, and text for follow_side (auto, left, right) and clearance_metric
(euclidean, ray), e.g. --param follow_side=left --param gap_probes=false.
"""
EPILOG += PARAM_NOTE

#: The planners, for --help (``planner.PLANNER_NAMES``; not imported here, to keep the CLI
#: quick to start; a test checks the two agree).
PLANNER_HELP = ("shape-shifting, shape-shifting-no-memory, fixed, bug2, apf, oracle, "
                "shape-shifting-map")


def add_run_arguments(ap: argparse.ArgumentParser,
                      seed_help: str = "seed of the planner and the noise, an integer >= 0 "
                      "(default 0)") -> None:
    """Arguments shared by run-like commands."""
    ap.add_argument("--scene", required=True, help="scene YAML file or preset name")
    ap.add_argument("--seed", type=options.seed, default=0, help=seed_help)
    ap.add_argument("--engine", choices=("bullet", "planar"), default="bullet",
                    help="PyBullet physics (default) or the planner's kinematic 2-D world")
    ap.add_argument("--config", default=None, metavar="NAME",
                    help="configuration to start in (and the fixed planner's shape); default T")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="planner parameter, repeatable: a number, true/false or a text "
                    "value as the parameter takes (see below)")
    ap.add_argument("--max-time", type=options.positive_float, default=900.0, metavar="S",
                    help="simulated time budget in seconds, > 0 (default 900)")
    ap.add_argument("--max-decisions", type=options.positive_int, default=600, metavar="N",
                    help="decision budget, >= 1 (default 600)")
    ap.add_argument("--noise", type=options.non_negative_float, default=0.0, metavar="STD_M",
                    help="scanner range noise, standard deviation in metres, >= 0 (default 0)")


def register(sub) -> None:
    ap = sub.add_parser(
        "run", help="run one planner in one scene and write results and figures",
        description="Run the sense-plan-act loop of one planner in one scene and write "
        "result.json, trajectory.csv, path.png and distance.png (and with --gif an "
        "animation) into --out.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(ap)
    ap.add_argument("--planner", default="shape-shifting", metavar="NAME",
                    help=f"planner: {PLANNER_HELP}, or your own as package.module:Class or "
                    "path/to/file.py:Class (default %(default)s)")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--gif", action="store_true", help="also write run.gif (TinyRenderer)")
    ap.add_argument("--gui", action="store_true",
                    help="open the PyBullet window (headless without a display)")
    ap.set_defaults(func=run)


def simulation_from_args(args, planner: str | None = None, seed: int | None = None, **kw):
    from amoeba_bullet.commands.params import parse_params
    from amoeba_bullet.simulation import Simulation

    return Simulation(
        args.scene, planner=planner or args.planner, seed=args.seed if seed is None else seed,
        engine=args.engine, configuration=args.config, params=parse_params(args.param),
        max_time_s=args.max_time, max_decisions=args.max_decisions,
        noise_std_m=args.noise, **kw)


def run(args) -> int:
    from amoeba_bullet.run_output import prepare_out_dir, write_run

    gif = getattr(args, "gif", False)
    with simulation_from_args(args, gui=getattr(args, "gui", False),
                              record_points=args.engine == "bullet") as sim:
        out = prepare_out_dir(args.out)  # once the run's settings are known to be good
        recorder = None
        if gif:
            from amoeba_bullet.animation import GifRecorder

            recorder = GifRecorder(sim)
        sim.run(progress=True)
        result = write_run(sim, out)
        if recorder is not None:
            recorder.write(out / "run.gif")
            result["files"]["gif"] = "run.gif"
    summary = {k: result[k] for k in ("status", "planner", "engine", "path_length_m",
                                      "decisions", "sim_time_s")}
    summary["reconfigurations"] = len(result["reconfigurations"])
    summary["out"] = str(out)
    print(json.dumps(summary))
    return 0
