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
"""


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
    ap.set_defaults(func=run)


def export_run_cloud(run_dir: str | Path, out: str | Path, voxel_m: float = 0.05) -> dict:
    """Write the cloud of the run in ``run_dir`` to ``out``; returns a small summary."""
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
    prepare_out_file(out, CLOUD_FORMATS)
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
    try:
        write_cloud(cloud, out)
    except OSError as exc:
        raise UserInputError(f"--out {str(out)!r}: cannot write ({exc.strerror})") from None
    return {"out": str(out), "points": len(cloud), "raw_points": raw,
            "scans": int(len(time_s)), "voxel_m": voxel_m}


def run(args) -> int:
    print(json.dumps(export_run_cloud(args.run, args.out, args.voxel)))
    return 0
