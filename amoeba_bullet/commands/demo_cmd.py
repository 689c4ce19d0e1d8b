"""``amoeba-bullet demo``: the main job, headless. Generates a collapsed building, runs the
shape-shifting planner and the fixed-shape robot on it in physics, and writes results,
figures and a point cloud."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from amoeba_bullet.commands import options

EPILOG = """examples:
  amoeba-bullet demo --out out/demo
  amoeba-bullet demo --seed 3 --engine planar --out out/demo-planar
  amoeba-bullet demo --gui                      # the classroom: the run explained live
  amoeba-bullet demo --gui --scene narrow-passage --paused
  amoeba-bullet demo --gif --out out/classroom   # the classroom's drawing, headless, a GIF

writes into OUT: scene/ (the generated building), shape-shifting/ and fixed/ (result.json,
trajectory.csv, path.png, distance.png each), compare.png (both paths), cloud.ply (the
shape-shifting run's scans) and summary.json.

--gui opens the classroom demo instead (amoeba_bullet.teach): the shape-shifting run in the
PyBullet window, each decision drawn (scan points, candidates with their rectangles R_X,
the chosen step, the state of the paper's Fig. 3, the memory targets); keys: p pause,
n one decision, r restart, q quit. It needs a display (or xvfb-run) and writes nothing.

--gif is the classroom headless: the same run, the same drawing, one frame per decision
(chase-camera render beside the top-down view) written to OUT/classroom.gif, nothing else.
"""


#: The building the demo generates: 12 x 8 m, four rooms, start and goal facing each other
#: through a gap only "d" fits (with this seed the travelling shape has no way round).
DEMO_BUILDING = {"seed": 9, "extent": (12.0, 8.0), "rooms": (2, 2), "d_only_rooms": 0,
                 "n_d_gaps": 1, "n_narrow_gaps": 0, "start_goal": "across_d_gap"}


DESCRIPTION = """\
The main job, headless: generate a collapsed building, run the shape-shifting planner and
the fixed-shape robot (locked in T) on it in PyBullet physics (or with --engine planar in
the kinematic 2-D world), and write results, figures and a point cloud."""


def register(sub) -> None:
    ap = sub.add_parser(
        "demo", help="generate a building, run shape-shifting and fixed, write everything",
        description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    ap.add_argument("--seed", type=options.seed, default=0,
                    help="planner seed, an integer >= 0 (default 0)")
    ap.add_argument("--scene", default="generate",
                    help="'generate' (default) makes a collapsed building from "
                    "--building-seed; or a scene file or preset name to run in instead")
    ap.add_argument("--building-seed", type=options.seed, default=DEMO_BUILDING["seed"],
                    help=f"generator seed, an integer >= 0 (default {DEMO_BUILDING['seed']})")
    ap.add_argument("--engine", choices=("bullet", "planar"), default="bullet",
                    help="PyBullet physics (default) or the planner's kinematic 2-D world "
                    "(fast; no point cloud)")
    ap.add_argument("--max-time", type=options.positive_float, default=600.0, metavar="S",
                    help="simulated time budget per run, > 0 (default 600 s)")
    ap.add_argument("--gui", action="store_true",
                    help="the classroom demo: run shape-shifting in the PyBullet window with "
                    "every decision drawn and keys p/n/r/q (needs a display)")
    ap.add_argument("--paused", action="store_true",
                    help="with --gui: start paused (n steps one decision)")
    ap.add_argument("--gif", action="store_true",
                    help="the classroom demo headless: write OUT/classroom.gif, every "
                    "decision drawn as --gui draws it (no display needed)")
    ap.set_defaults(func=run)


def _classroom_scene(args):
    """The scene of the classroom (``--gui``, ``--gif``): the demo building or ``--scene``."""
    from amoeba_bullet.simulation import load_scene

    if args.scene == "generate":
        from amoeba_bullet.scene import generate_building

        params = {k: v for k, v in DEMO_BUILDING.items() if k != "seed"}
        scene, _ = generate_building(args.building_seed, **params)
        return scene
    return load_scene(args.scene)


def run_classroom(args) -> int:
    """``demo --gui``: the shape-shifting run explained in the PyBullet window."""
    from amoeba_bullet.errors import UserInputError
    from amoeba_bullet.simulation import Simulation
    from amoeba_bullet.teach import Classroom
    from amoeba_bullet.world import display_available

    if not display_available():
        raise UserInputError("demo --gui needs a display: DISPLAY is not set (run it on a "
                             "desktop or under xvfb-run, or leave out --gui)")
    scene = _classroom_scene(args)

    def make_sim():
        return Simulation(scene, planner="shape-shifting", seed=args.seed, engine="bullet",
                          max_time_s=args.max_time, gui=True)

    room = Classroom(make_sim, paused=args.paused)
    print("classroom: p pause/resume, n one decision, r restart, q quit", flush=True)
    try:
        room.run()
    finally:
        room.sim.close()
    return 0


def run_classroom_gif(args) -> int:
    """``demo --gif``: the shape-shifting run, each decision drawn, written as a GIF."""
    from amoeba_bullet.run_output import prepare_out_dir
    from amoeba_bullet.simulation import Simulation
    from amoeba_bullet.teach import record_explained_gif

    scene = _classroom_scene(args)
    with Simulation(scene, planner="shape-shifting", seed=args.seed, engine=args.engine,
                    max_time_s=args.max_time) as sim:
        out = prepare_out_dir(args.out)
        print(f"classroom GIF of {scene.name} ({args.engine}) ...", flush=True)
        gif = record_explained_gif(sim, out / "classroom.gif")
        print(json.dumps({"status": sim.status, "decisions": len(sim.decisions),
                          "gif": str(gif)}))
    return 0


def run(args) -> int:
    if args.gui and getattr(args, "gif", False):
        from amoeba_bullet.errors import UserInputError

        raise UserInputError("demo: give --gui (the classroom in a window) or --gif (the "
                             "same drawing written to a GIF), not both")
    if getattr(args, "gif", False):
        return run_classroom_gif(args)
    if args.gui:
        if args.engine != "bullet":
            from amoeba_bullet.errors import UserInputError

            raise UserInputError(f"demo --gui runs in physics; --engine {args.engine} was "
                                 "given (expected bullet, the default)")
        return run_classroom(args)
    from amoeba_bullet.commands.export_cloud_cmd import export_run_cloud
    from amoeba_bullet.figures import overlay_figure
    from amoeba_bullet.run_output import atomic_write_text, prepare_out_dir, write_run
    from amoeba_bullet.simulation import Simulation, load_scene

    out = prepare_out_dir(args.out)
    if args.scene == "generate":
        from amoeba_bullet.scene import generate_building, write_building

        params = {k: v for k, v in DEMO_BUILDING.items() if k != "seed"}
        scene, meta = generate_building(args.building_seed, **params)
        files = write_building(scene, meta, out / "scene")
        scene_ref = str(files["scene"])
    else:
        scene_ref = args.scene
    scene = load_scene(scene_ref)
    summary = {"scene": scene.name, "engine": args.engine, "runs": {}}
    overlay = []
    for planner, cfg in (("shape-shifting", None), ("fixed", "T")):
        print(f"running {planner} in {scene.name} ({args.engine}) ...", flush=True)
        with Simulation(scene, planner=planner, seed=args.seed, engine=args.engine,
                        configuration=cfg, max_time_s=args.max_time,
                        record_points=planner == "shape-shifting") as sim:
            sim.run(progress=True)
            res = write_run(sim, out / planner)
            overlay.append((planner, sim.trajectory))
        summary["runs"][planner] = {
            k: res[k] for k in ("status", "path_length_m", "oracle_length_m", "decisions",
                                "sim_time_s", "wall_time_s", "boundary_following_decisions",
                                "final_distance_m")}
        summary["runs"][planner]["reconfigurations"] = len(res["reconfigurations"])
    overlay_figure(scene, overlay, out / "compare.png",
                   title=f"{scene.name}: shape-shifting vs fixed T")
    if (out / "shape-shifting" / "scans.npz").exists():
        summary["cloud"] = export_run_cloud(out / "shape-shifting", out / "cloud.ply")
    else:  # a planar demo has no scans: no cloud of an earlier demo stays beside it
        (out / "cloud.ply").unlink(missing_ok=True)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))
    print(f"results, figures and the point cloud are in {Path(out).resolve()}")
    return 0
