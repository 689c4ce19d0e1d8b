"""``amoeba-bullet configs``: the catalogue of the nine configurations."""

from __future__ import annotations

import argparse
import json
import math
import sys

EPILOG = """examples:
  amoeba-bullet configs                    # the catalogue as a table
  amoeba-bullet configs --json             # the same as JSON
  amoeba-bullet configs --actuate --json   # actuate all nine in physics and measure them
"""


def register(sub) -> None:
    ap = sub.add_parser(
        "configs",
        help="print the nine configurations (joint targets, codes, footprints)",
        description="Print the catalogue of AMOEBA-I's nine configurations. With --actuate, "
        "build the robot on a flat floor and drive every configuration in turn with the "
        "joint motors, reporting whether it was reached, the joint error, the duration and "
        "the footprint measured in physics.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    ap.add_argument("--actuate", action="store_true",
                    help="actuate every configuration in PyBullet and measure it")
    ap.set_defaults(func=run)


def actuate_all(progress: bool = False) -> list[dict]:
    """Actuate every configuration in turn from the previous one; a dict per configuration
    with the catalogue entry plus ``reached``, ``max_joint_error_rad``, ``duration_s`` and
    ``measured_footprint``."""
    from amoeba_bullet.configurations import default_catalogue
    from amoeba_bullet.progress import progress_bar
    from amoeba_bullet.robot import Robot
    from amoeba_bullet.world import World

    cat = default_catalogue()
    names = cat.names
    out = []
    with World() as world:
        # Start in the last shape so that the first move is a real one.
        robot = Robot(world, configuration=names[-1])
        world.step(60)
        for name in progress_bar(names, desc="actuating", enabled=progress):
            res = robot.reconfigure(name)
            fp = robot.measured_footprint()
            entry = cat[name].as_dict()
            entry.update(
                reached=res.reached,
                max_joint_error_rad=round(res.max_joint_error_rad, 5),
                duration_s=round(res.duration_s, 3),
                reason=res.reason,
                measured_footprint={"length_m": round(fp.length_m, 4),
                                    "width_m": round(fp.width_m, 4)},
            )
            out.append(entry)
    return out


def run(args) -> int:
    from amoeba_bullet.configurations import default_catalogue

    if args.actuate:
        rows = actuate_all(progress=not args.json)
    else:
        rows = [c.as_dict() for c in default_catalogue()]
    if args.json:
        json.dump(rows, sys.stdout, indent=2)
        print()
        return 0
    head = f"{'name':<4} {'code':<5} {'length_m':>8} {'width_m':>8}  joints (deg)"
    if args.actuate:
        head += "   reached  err_rad  time_s  measured LxW"
    print(head)
    for r in rows:
        deg = " ".join(f"{math.degrees(v):6.1f}" for v in r["joints"].values())
        fp = r["footprint"]
        line = f"{r['name']:<4} {r['code']:<5} {fp['length_m']:8.3f} {fp['width_m']:8.3f}  {deg}"
        if args.actuate:
            m = r["measured_footprint"]
            line += (f"   {str(r['reached']):<7} {r['max_joint_error_rad']:7.4f} "
                     f"{r['duration_s']:7.2f}  {m['length_m']:.3f} x {m['width_m']:.3f}")
        print(line)
    return 0
