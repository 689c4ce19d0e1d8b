"""``amoeba-bullet scene generate``: write a procedural collapsed building."""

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
    gen.add_argument("--json", action="store_true", help="print the metadata as JSON")
    gen.set_defaults(func=run_generate)
    scene.set_defaults(func=lambda args: (scene.print_help(), 2)[1])
