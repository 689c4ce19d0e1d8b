"""``amoeba-bullet scene generate``: write a procedural collapsed building;
``amoeba-bullet scene from-mesh``: a scene from any building mesh."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys

from amoeba_bullet.commands import options
from amoeba_bullet.errors import UserInputError

EPILOG = """\
examples:
  amoeba-bullet scene generate --seed 7 --out out/building7
  amoeba-bullet scene generate --seed 3 --extent 12,9 --rooms 2,2 --rubble-density 0.4 --out out/b3
  amoeba-bullet scene generate --seed 5 --d-gaps 3 --narrow-gaps 0 --slabs 4 --json --out out/b5

writes into OUT: NAME.yaml (the scene file, usable with --scene), rubble.obj (concrete
chunks), metadata.json (start, goal, gaps with width and fitting configurations, thresholds),
occupancy.npy (body-band occupancy grid, True = occupied) and topdown.png.
"""


def _pair(text: str, name: str, cast):
    try:
        a, b = (cast(v) for v in text.split(","))
    except ValueError as exc:
        raise UserInputError(f"{name}: expected two comma-separated numbers, got {text!r}") from exc
    if not (math.isfinite(a) and math.isfinite(b)):
        raise UserInputError(f"{name}: expected two finite numbers, got {text!r}")
    return (a, b)


#: The generator's parameters by the option that sets them.
OPTION_OF = {"n_d_gaps": "--d-gaps", "n_narrow_gaps": "--narrow-gaps",
             "d_only_rooms": "--d-only-rooms", "n_slabs": "--slabs",
             "n_collapsed_walls": "--collapsed-walls", "rubble_density": "--rubble-density",
             "start_goal": "--start-goal"}


def run_generate(args: argparse.Namespace) -> int:
    from amoeba_bullet.run_output import prepare_out_dir
    from amoeba_bullet.scene.generator import generate_building, write_building

    params = {
        "extent": _pair(args.extent, "--extent", float),
        "rooms": _pair(args.rooms, "--rooms", int),
        "rubble_density": args.rubble_density,
        "n_d_gaps": args.d_gaps,
        "n_narrow_gaps": args.narrow_gaps,
        "d_only_rooms": args.d_only_rooms,
        "n_slabs": args.slabs,
        "n_collapsed_walls": args.collapsed_walls,
        "start_goal": args.start_goal,
        "oracle_check": not args.no_oracle_check,
    }
    if args.name:
        params["name"] = args.name
    try:
        scene, meta = generate_building(args.seed, **params)
    except UserInputError as exc:  # name the options, not the generator's parameters
        text = re.sub(r"\b(" + "|".join(OPTION_OF) + r")\b(?=[: ])",
                      lambda m: OPTION_OF[m.group(1)], str(exc))
        text = re.sub(r"^(rooms|extent):", r"--\1:", text)
        raise UserInputError(text) from None
    out = prepare_out_dir(args.out)
    files = write_building(scene, meta, out, png=not args.no_png)
    short = meta.shortfall()
    if short:  # the building is written; say what it lacks (also in metadata.json)
        print(f"amoeba-bullet scene generate: note: {short}", file=sys.stderr)
    if args.json:
        out = {
            "scene": str(files["scene"]),
            "files": {k: str(v) for k, v in files.items()},
            "start": meta.start,
            "goal": meta.goal,
            "reachable_by": meta.reachable_by,
            "gaps": meta.gaps,
        }
        print(json.dumps(out, indent=1))
    else:
        n_d = sum(1 for g in meta.gaps if g["fits"] == ["d"])
        print(
            f"wrote {files['scene']} ({len(meta.gaps)} gaps, {n_d} only 'd' fits; "
            f"goal reachable by {'+'.join(meta.reachable_by)})"
        )
    return 0


FROM_MESH_EPILOG = """\
examples:
  amoeba-bullet scene from-mesh building.obj --out out/building
  amoeba-bullet scene from-mesh ruin.dae --unit inch --up y --out out/ruin
  amoeba-bullet scene from-mesh ruin.glb --start 3.5,3.5 --goal 18,9 --out out/ruin

writes into OUT: NAME.yaml (the scene file, usable with --scene; it refers to MESH by a
relative path) and topdown.png (the free space the planner sees in the body band, with start
and goal). The mesh is moved so its walking surface is at z = 0 (floor: auto).
"""


def _unit(text: str):
    from amoeba_bullet.scene.mesh_io import UNITS

    if text in UNITS:
        return text
    try:
        return float(text)
    except ValueError:
        raise UserInputError(f"--unit: expected one of {', '.join(UNITS)} or a number > 0 "
                             f"(metres per unit), got {text!r}") from None


def run_from_mesh(args: argparse.Namespace) -> int:
    from amoeba_bullet.run_output import prepare_out_dir
    from amoeba_bullet.scene.from_mesh import scene_from_mesh
    from amoeba_bullet.scene.topdown import save_topdown_png

    start = _pair(args.start, "--start", float) if args.start else None
    goal = _pair(args.goal, "--goal", float) if args.goal else None
    made = scene_from_mesh(args.mesh, unit=_unit(args.unit), up=args.up,
                           name=args.name or None, start=start, goal=goal)
    out = prepare_out_dir(args.out)
    scene = made.scene
    path = scene.save(out / f"{scene.name}.yaml")
    png = save_topdown_png(scene, out / "topdown.png", grid=made.grid,
                           resolution_m=made.resolution_m)
    sx, sy = scene.size
    print(f"wrote {path} and {png}: floor {sx:g} x {sy:g} m, {100 * made.free_share:.1f} % "
          f"free in the body band; start {list(scene.start.xy)}, goal {list(scene.goal.xy)}, "
          f"reachable by {'+'.join(made.reachable_by)}")
    return 0


def _register_from_mesh(sub) -> None:
    cmd = sub.add_parser(
        "from-mesh",
        help="write a scene from a building mesh (OBJ, STL, PLY, GLB/GLTF, DAE, OFF)",
        description="Write a scene file from any mesh trimesh reads: the planner's obstacles "
        "are cross-sections of the surface in the robot's height band, the physics uses the "
        "mesh as a static concave triangle mesh.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=FROM_MESH_EPILOG,
    )
    cmd.add_argument("mesh", metavar="MESH", help="the mesh file")
    cmd.add_argument("--out", required=True, help="output directory")
    cmd.add_argument("--unit", default="m",
                     help="the mesh's length unit: m, cm, mm, inch, ft or metres per unit "
                     "(default m)")
    cmd.add_argument("--up", choices=("z", "y"), default="z", help="the mesh's up axis "
                     "(default z)")
    cmd.add_argument("--name", default="", help="scene name (default: the mesh file's stem)")
    cmd.add_argument("--start", default="", help="start X,Y in m (default: chosen, far from "
                     "the goal)")
    cmd.add_argument("--goal", default="", help="goal X,Y in m (default: chosen)")
    cmd.set_defaults(func=run_from_mesh)


def register(subparsers) -> None:
    scene = subparsers.add_parser(
        "scene",
        help="generate scenes (collapsed buildings)",
        description="Scene tools.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=EPILOG,
    )
    sub = scene.add_subparsers(dest="scene_command", metavar="ACTION")
    gen = sub.add_parser(
        "generate",
        help="write a seeded procedural collapsed building",
        description="Write a seeded, deterministic collapsed building: rooms, doorways, "
        "narrow gaps sized to the robot's footprints, slabs and rubble.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=EPILOG,
    )
    gen.add_argument(
        "--seed",
        type=options.seed,
        required=True,
        help="random seed, an integer >= 0 (same seed, same files)",
    )
    gen.add_argument("--out", required=True, help="output directory")
    gen.add_argument("--name", default="", help="scene name (default collapsed-building-SEED)")
    gen.add_argument("--extent", default="20,12", help="floor size X,Y in metres (default 20,12)")
    gen.add_argument("--rooms", default="3,2", help="room grid COLS,ROWS (default 3,2)")
    gen.add_argument(
        "--rubble-density",
        type=options.non_negative_float,
        default=0.25,
        help="rubble pieces per square metre of floor (default 0.25)",
    )
    gen.add_argument(
        "--d-gaps", type=options.count, default=2, help="gaps only 'd' fits (default 2)"
    )
    gen.add_argument(
        "--narrow-gaps", type=options.count, default=1, help="gaps nothing fits (default 1)"
    )
    gen.add_argument(
        "--d-only-rooms",
        type=options.count,
        default=1,
        help="rooms reachable only through a d-gap (default 1)",
    )
    gen.add_argument(
        "--slabs", type=options.count, default=3, help="fallen/leaning slabs (default 3)"
    )
    gen.add_argument(
        "--collapsed-walls",
        type=options.count,
        default=2,
        help="walls with a broken section (default 2)",
    )
    gen.add_argument(
        "--start-goal", choices=("rooms", "across_d_gap"), default="rooms",
        help="where start and goal go: random spots in the first and last rooms (default), "
        "or facing each other through a gap only d fits (the paper's Fig. 9)",
    )
    gen.add_argument("--no-png", action="store_true", help="skip the top-down PNG")
    gen.add_argument("--no-oracle-check", action="store_true",
                     help="check start and goal on the grid only, not with the lattice oracle "
                     "(faster; the goal may then be one no shape can turn into)")
    gen.add_argument("--json", action="store_true", help="print the metadata as JSON")
    gen.set_defaults(func=run_generate)
    _register_from_mesh(sub)
    scene.set_defaults(func=lambda args: (scene.print_help(), 2)[1])
