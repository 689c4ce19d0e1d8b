"""``amoeba-bullet scan``: one laser scan of a scene from a planar pose, written as a cloud."""

from __future__ import annotations

import argparse
import json
import math

from amoeba_bullet.commands import options
from amoeba_bullet.errors import UserInputError

EPILOG = """\
examples:
  amoeba-bullet scan --scene narrow-passage --pose 2,4,0 --out out/scan.pcd --json
  amoeba-bullet scan --scene building-s7 --pose 4.8,9.5,-30 --layers 16 --out out/scan.ply
  amoeba-bullet scan --scene my.yaml --pose 1,6,0 --noise 0.01 --seed 3 --out out/noisy.pcd

the sensor stands at --sensor-height above the floor at X,Y (metres) facing YAW_DEG
(degrees, counter-clockwise from +x). --json prints the number of points, the sensor origin
in the world frame and the minimum range per direction sector (sector k covers azimuths
[-180 + k*360/S, -180 + (k+1)*360/S) degrees relative to the heading; null = no return),
over all returns and over obstacle returns only (heights in the body band 0.03-0.45 m).
A pose with a negative first number is written with "=": --pose=-2,4,0. A scan that returns
no points (nothing within --range-max) cannot be written to --out: that is an error.
"""


def _pose(text: str):
    try:
        x, y, yaw = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise UserInputError(f"--pose: expected X,Y,YAW_DEG (three numbers), got {text!r}") from exc
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise UserInputError(f"--pose: expected finite numbers, got {text!r}")
    return x, y, yaw


def run_scan(args: argparse.Namespace) -> int:
    import numpy as np
    import pybullet as p

    from amoeba_bullet.pointcloud import (
        CLOUD_FORMATS,
        accumulate_scans,
        voxel_downsample,
        write_cloud,
    )
    from amoeba_bullet.run_output import prepare_out_file
    from amoeba_bullet.scanner import LaserScanner, ScannerParams
    from amoeba_bullet.scene import load_into_bullet, load_scene_file, resolve_scene

    x, y, yaw = _pose(args.pose)
    scene = load_scene_file(resolve_scene(args.scene))
    if not (0 < x < scene.size[0] and 0 < y < scene.size[1]):
        raise UserInputError(
            f"--pose: ({x}, {y}) lies outside the floor [0, {scene.size[0]}] x [0, {scene.size[1]}]"
        )
    if scene.point_blocked((x, y)):
        raise UserInputError(f"--pose: ({x}, {y}) lies inside an obstacle of the scene")
    if args.out:  # before the scan: a bad --out costs nothing
        prepare_out_file(args.out, CLOUD_FORMATS)
    params = ScannerParams(
        beams=args.beams,
        layers=args.layers,
        range_max_m=args.range_max,
        noise_std_m=args.noise,
        sensor_height_m=args.sensor_height,
        vertical_fov_deg=(args.vfov_min, args.vfov_max),
    )
    cid = p.connect(p.DIRECT)
    try:
        load_into_bullet(cid, scene)
        rng = np.random.default_rng(args.seed) if args.noise > 0 else None
        scan = LaserScanner(cid, params).scan(rng=rng, pose=(x, y, yaw))
    finally:
        p.disconnect(cid)
    cloud = accumulate_scans([scan])
    if args.voxel > 0:
        cloud = voxel_downsample(cloud, args.voxel)
    if args.out:
        if len(cloud) == 0:
            raise UserInputError(
                f"--pose {args.pose}: the scan returned no points within --range-max "
                f"{args.range_max:g} m (sensor at {args.sensor_height:g} m), nothing to write "
                f"to {args.out!r}"
            )
        write_cloud(cloud, args.out)
    sectors = scan.sector_min_ranges(args.sectors)
    if args.json:
        print(
            json.dumps(
                {
                    "scene": scene.name,
                    "points": len(cloud),
                    "hits": scan.n_points,
                    "planar_points": int(len(scan.planar_points)),
                    "sensor_origin_world": [round(float(v), 6) for v in scan.origin_world],
                    "sector_min_range_m": [None if math.isinf(r) else round(r, 4) for r in sectors],
                    "sector_min_obstacle_range_m": [
                        None if math.isinf(r) else round(r, 4)
                        for r in scan.sector_min_ranges(args.sectors, True)
                    ],
                    "out": args.out,
                },
                indent=1,
            )
        )
    else:
        written = f"written to {args.out}" if args.out else "not written: no --out"
        nearest = min(sectors)
        near = (
            f"nearest {nearest:.3f} m"
            if math.isfinite(nearest)
            else f"no return within {args.range_max:g} m"
        )
        print(f"scanned {scan.n_points} hits ({len(cloud)} points, {written}); {near}")
    return 0


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "scan",
        help="scan a scene once from a pose and write the point cloud",
        description="Load a scene (file or preset name), scan once from X,Y,YAW_DEG with no "
        "robot, and write the world-frame cloud as binary PCD or PLY.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=EPILOG,
    )
    parser.add_argument("--scene", required=True, help="scene YAML file or preset name")
    parser.add_argument(
        "--pose",
        required=True,
        help="sensor pose X,Y,YAW_DEG (m, m, deg); write a pose starting with a minus sign "
        "with '=': --pose=-2,4,0",
    )
    parser.add_argument("--out", default="", help="cloud file, .pcd or .ply (default: none)")
    parser.add_argument(
        "--layers", type=options.positive_int, default=1, help="scan layers (default 1, planar)"
    )
    parser.add_argument(
        "--beams", type=options.positive_int, default=360, help="beams per layer (default 360)"
    )
    parser.add_argument(
        "--vfov-min",
        type=options.finite_float,
        default=-15.0,
        help="lowest layer elevation, deg (default -15)",
    )
    parser.add_argument(
        "--vfov-max",
        type=options.finite_float,
        default=15.0,
        help="highest layer elevation, deg (default 15)",
    )
    parser.add_argument(
        "--range-max", type=options.positive_float, default=10.0, help="max range, m (default 10)"
    )
    parser.add_argument(
        "--noise",
        type=options.non_negative_float,
        default=0.0,
        help="range noise std, m (default 0)",
    )
    parser.add_argument(
        "--seed", type=options.seed, default=0, help="noise seed, an integer >= 0 (default 0)"
    )
    parser.add_argument(
        "--sensor-height",
        type=options.positive_float,
        default=0.42,
        help="sensor height above the floor, m, > 0 (default 0.42)",
    )
    parser.add_argument(
        "--voxel",
        type=options.non_negative_float,
        default=0.0,
        help="voxel size for downsampling, m (default 0: none)",
    )
    parser.add_argument(
        "--sectors", type=options.positive_int, default=8, help="direction sectors for --json"
    )
    parser.add_argument("--json", action="store_true", help="print a JSON summary")
    parser.set_defaults(func=run_scan)
