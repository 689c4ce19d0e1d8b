"""``amoeba-bullet export-cloud``: the point cloud of a recorded run."""

from __future__ import annotations

import argparse
import json
import zipfile
from pathlib import Path

from amoeba_bullet.commands import options
from amoeba_bullet.errors import UserInputError

EPILOG = """examples:
  amoeba-bullet export-cloud --run out/run1 --out out/run1/cloud.ply
  amoeba-bullet export-cloud --run out/run1 --out cloud.pcd --voxel 0.03
  amoeba-bullet export-cloud --run out/run1 --out cloud.ply --with-map
  amoeba-bullet export-cloud --run out/run1 --out cloud.ply --map-out map_cloud.ply
"""

MAP_SCAN_INDEX = -1
"""Scan index of the map's points in a merged cloud (the scans count from 0)."""


def register(sub) -> None:
    ap = sub.add_parser(
        "export-cloud", help="write the point cloud of a recorded run (PLY or PCD)",
        description="Accumulate every scan of a run recorded with the bullet engine (its "
        "scans.npz) into one world-frame cloud, voxel-downsample it and write binary PLY or "
        "PCD with a per-point scan index and time.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", required=True, help="folder written by 'amoeba-bullet run'")
    ap.add_argument("--out", required=True, help="output file, .ply or .pcd")
    ap.add_argument("--voxel", type=options.non_negative_float, default=0.05, metavar="M",
                    help="voxel size in metres (default 0.05; 0 keeps every point)")
    ap.add_argument("--with-map", action="store_true",
                    help="add the occupied cells of the run's map.npz (a mapping planner's "
                    "grid) to the cloud: cell centres at the scans' median height, scan "
                    "index -1, the last scan's time; not downsampled")
    ap.add_argument("--map-out", default=None, metavar="FILE",
                    help="also write those map points alone to FILE (.ply or .pcd)")
    ap.set_defaults(func=run)


def export_run_cloud(run_dir: str | Path, out: str | Path, voxel_m: float = 0.05,
                     with_map: bool = False, map_out: str | Path | None = None) -> dict:
    """Write the cloud of the run in ``run_dir`` to ``out``; returns a small summary.

    ``with_map`` adds the occupied cells of the run's ``map.npz`` to the cloud, ``map_out``
    writes them alone to that file (see :func:`map_cloud`)."""
    import numpy as np

    from amoeba_bullet.pointcloud import CLOUD_FORMATS, Cloud, voxel_downsample, write_cloud
    from amoeba_bullet.run_output import prepare_out_file

    run_dir, out = Path(run_dir), Path(out)
    scans = run_dir / "scans.npz"
    if not run_dir.is_dir():
        raise UserInputError(f"--run {str(run_dir)!r}: no such folder")
    if not scans.is_file():
        raise UserInputError(f"--run {str(run_dir)!r}: has no scans.npz (record a run with "
                             "--engine bullet first)")
    if voxel_m < 0:
        raise UserInputError(f"--voxel {voxel_m}: expected a size >= 0 m")
    if (with_map or map_out is not None) and not (run_dir / "map.npz").is_file():
        raise UserInputError(f"--run {str(run_dir)!r}: has no map.npz (--with-map and "
                             "--map-out need a run of a planner with a map, e.g. "
                             "shape-shifting-map)")
    prepare_out_file(out, CLOUD_FORMATS)
    if map_out is not None:
        map_out = Path(map_out)
        prepare_out_file(map_out, CLOUD_FORMATS, "--map-out")
    try:
        data = np.load(scans)
        points, scan_index, time_s = data["points"], data["scan_index"], data["time_s"]
        point_times = time_s[scan_index]
    except (OSError, ValueError, KeyError, IndexError, TypeError, zipfile.BadZipFile) as exc:
        raise UserInputError(f"--run {str(run_dir)!r}: scans.npz is not a recorded run's "
                             f"scans ({str(exc).splitlines()[0]})") from None
    cloud = Cloud(points, scan_index, point_times)
    raw = len(cloud)
    if voxel_m > 0:
        cloud = voxel_downsample(cloud, voxel_m)
    summary = {"out": str(out), "points": len(cloud), "raw_points": raw,
               "scans": int(len(time_s)), "voxel_m": voxel_m}
    grid = map_cloud(run_dir, points, time_s) if with_map or map_out is not None else None
    if with_map:
        cloud = Cloud(np.vstack([cloud.points, grid.points]),
                      np.concatenate([cloud.scan_index, grid.scan_index]),
                      np.concatenate([cloud.time_s, grid.time_s]))
    outputs = [(out, cloud, "--out")] + ([(map_out, grid, "--map-out")] if map_out else [])
    for path, what, flag in outputs:
        try:
            write_cloud(what, path)
        except OSError as exc:
            raise UserInputError(f"{flag} {str(path)!r}: cannot write ({exc.strerror})") \
                from None
    if grid is not None:
        summary.update(points=len(cloud), map_points=len(grid))
        if map_out is not None:
            summary["map_out"] = str(map_out)
    return summary


def map_cloud(run_dir: Path, scan_points, scan_times):
    """The occupied cells of ``run_dir/map.npz`` as a cloud: cell centres
    (:func:`amoeba_bullet.ros_map.occupied_points`) at the median height of the run's scan
    points (0 without any), scan index ``MAP_SCAN_INDEX``, the last scan's time."""
    import numpy as np

    from amoeba_bullet.pointcloud import Cloud
    from amoeba_bullet.ros_map import occupied_points, read_map

    try:
        log_odds, origin, res = read_map(run_dir / "map.npz")
    except ValueError as exc:
        raise UserInputError(f"--run {str(run_dir)!r}: {exc}") from None
    z = float(np.median(scan_points[:, 2])) if len(scan_points) else 0.0
    pts = occupied_points(log_odds, origin, res, z)
    t = float(scan_times[-1]) if len(scan_times) else 0.0
    return Cloud(pts, np.full(len(pts), MAP_SCAN_INDEX, np.int32), np.full(len(pts), t))


def run(args) -> int:
    print(json.dumps(export_run_cloud(args.run, args.out, args.voxel, args.with_map,
                                      args.map_out)))
    return 0
