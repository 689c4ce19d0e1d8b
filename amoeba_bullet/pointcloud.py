"""World-frame point clouds from scans: accumulate, voxel-downsample, write and read.

A :class:`Cloud` holds points (N, 3) in metres (world = floor frame) with a per-point
``scan_index`` (N,) int32 and ``time_s`` (N,) float64 (the scan's time). Files are written
with open3d's tensor I/O (``open3d.t.io``), which keeps the extra fields:

* binary PLY: float64 x y z (lossless), int ``scan_index``, double ``time``;
* binary PCD: float32 x y z (the usual PCD type), int ``scan_index``, double ``time``.

Both open in PCL's tools (``pcl_viewer``, ``pcl_pcd2ply``) and open3d, the PLY in CloudCompare
(whose PCD reader is a plugin, missing from Debian's build).
open3d is imported lazily through :func:`import_open3d` (it is slow to import and needs
libusb, loaded from the ``libusb-package`` wheel first).
"""

from __future__ import annotations

import errno
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from amoeba_bullet.errors import UserInputError

CLOUD_FORMATS = (".ply", ".pcd")
_OPEN3D = None


def import_open3d():
    """Import and return ``open3d``, loading libusb from ``libusb_package`` first.

    ``import open3d`` fails on machines without the system libusb-1.0; the wheel's copy,
    loaded with RTLD_GLOBAL, satisfies it (see shared notes, pybullet-facts.md).
    """
    global _OPEN3D
    if _OPEN3D is None:
        import ctypes

        try:
            import libusb_package

            lib = libusb_package.get_library_path()
            if lib is not None:
                ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        except (ImportError, OSError):
            pass  # the system library may still be there
        import open3d

        _OPEN3D = open3d
    return _OPEN3D


@dataclass
class Cloud:
    """Points (N, 3) m, ``scan_index`` (N,) int32, ``time_s`` (N,) float64 s."""

    points: np.ndarray
    scan_index: np.ndarray
    time_s: np.ndarray

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=np.float64).reshape(-1, 3)
        self.scan_index = np.asarray(self.scan_index, dtype=np.int32).reshape(-1)
        self.time_s = np.asarray(self.time_s, dtype=np.float64).reshape(-1)
        if not (len(self.points) == len(self.scan_index) == len(self.time_s)):
            raise ValueError("Cloud: points, scan_index and time_s must have the same length")

    def __len__(self) -> int:
        return len(self.points)

    @classmethod
    def empty(cls) -> Cloud:
        return cls(np.zeros((0, 3)), np.zeros(0, np.int32), np.zeros(0))


class CloudAccumulator:
    """Collects the world-frame hits of successive scans along a trajectory."""

    def __init__(self) -> None:
        self._parts: list[Cloud] = []
        self.n_scans = 0

    def add(self, scan, scan_index: int | None = None, time_s: float | None = None) -> None:
        """Add one :class:`~amoeba_bullet.scanner.Scan` (index defaults to the count so far,
        time to ``scan.time_s``)."""
        idx = self.n_scans if scan_index is None else int(scan_index)
        t = float(scan.time_s if time_s is None else time_s)
        n = len(scan.points_world)
        self._parts.append(Cloud(scan.points_world, np.full(n, idx), np.full(n, t)))
        self.n_scans += 1

    def cloud(self) -> Cloud:
        """All points so far, in the order added."""
        if not self._parts:
            return Cloud.empty()
        return Cloud(
            np.concatenate([c.points for c in self._parts]),
            np.concatenate([c.scan_index for c in self._parts]),
            np.concatenate([c.time_s for c in self._parts]),
        )


def accumulate_scans(scans: Iterable, times_s: Iterable[float] | None = None) -> Cloud:
    """One world-frame cloud of ``scans``; scan k's points get ``scan_index`` k."""
    acc = CloudAccumulator()
    times = list(times_s) if times_s is not None else None
    for k, scan in enumerate(scans):
        acc.add(scan, k, None if times is None else times[k])
    return acc.cloud()


def voxel_downsample(cloud: Cloud, voxel_m: float) -> Cloud:
    """One point per occupied cube of side ``voxel_m`` (m): the centroid of its points,
    with the latest ``scan_index``/``time_s`` among them. Output sorted by voxel; pure numpy,
    deterministic."""
    if voxel_m <= 0:
        raise UserInputError(f"voxel size: expected a length > 0 m (got {voxel_m!r})")
    if len(cloud) == 0:
        return Cloud.empty()
    keys = np.floor(cloud.points / voxel_m).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    m = len(counts)
    sums = np.zeros((m, 3))
    np.add.at(sums, inverse, cloud.points)
    idx = np.full(m, np.iinfo(np.int32).min, dtype=np.int64)
    np.maximum.at(idx, inverse, cloud.scan_index.astype(np.int64))
    t = np.full(m, -np.inf)
    np.maximum.at(t, inverse, cloud.time_s)
    return Cloud(sums / counts[:, None], idx.astype(np.int32), t)


def _format(path: Path) -> str:
    ext = path.suffix.lower()
    if ext not in CLOUD_FORMATS:
        raise UserInputError(f"cloud file {str(path)!r}: expected a .ply or .pcd name")
    return ext


def write_cloud(cloud: Cloud, path: str | os.PathLike, binary: bool = True) -> Path:
    """Write ``cloud`` as PLY or PCD (by extension) with open3d, keeping the extra fields.

    The folder is created if needed. A cloud without points (open3d writes none), a folder
    that cannot be created and a file that cannot be opened raise :class:`UserInputError`
    naming the path; open3d failing anyway raises ``OSError`` with the path.
    """
    path = Path(path)
    ext = _format(path)
    if len(cloud) == 0:
        raise UserInputError(f"cloud file {str(path)!r}: the cloud has no points, nothing to write")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserInputError(
            f"cloud file {str(path)!r}: cannot create the folder "
            f"{str(path.parent)!r} ({exc.strerror})"
        ) from None
    if path.is_dir():
        raise UserInputError(f"cloud file {str(path)!r}: is an existing folder, not a file")
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass  # open3d only says yes or no; this says why not
    except OSError as exc:
        raise UserInputError(
            f"cloud file {str(path)!r}: cannot write the file ({exc.strerror})"
        ) from None
    o3d = import_open3d()
    pc = o3d.t.geometry.PointCloud()
    dtype = np.float32 if ext == ".pcd" else np.float64
    pc.point.positions = o3d.core.Tensor(np.ascontiguousarray(cloud.points, dtype=dtype))
    pc.point.scan_index = o3d.core.Tensor(cloud.scan_index.reshape(-1, 1).astype(np.int32))
    pc.point.time = o3d.core.Tensor(cloud.time_s.reshape(-1, 1).astype(np.float64))
    if not o3d.t.io.write_point_cloud(str(path), pc, write_ascii=not binary):
        if not existed:
            path.unlink(missing_ok=True)
        raise OSError(errno.EIO, "open3d could not write the cloud", str(path))
    return path


def read_cloud(path: str | os.PathLike) -> Cloud:
    """Read a PLY/PCD written by :func:`write_cloud` (missing extra fields become 0)."""
    path = Path(path)
    _format(path)
    if not path.is_file():
        raise UserInputError(f"cloud file {str(path)!r} does not exist")
    o3d = import_open3d()
    pc = o3d.t.io.read_point_cloud(str(path))
    pts = (
        pc.point.positions.numpy().astype(np.float64)
        if "positions" in pc.point
        else np.zeros((0, 3))
    )
    n = len(pts)
    idx = pc.point.scan_index.numpy().reshape(-1) if "scan_index" in pc.point else np.zeros(n)
    t = pc.point.time.numpy().reshape(-1) if "time" in pc.point else np.zeros(n)
    return Cloud(pts, idx, t)
