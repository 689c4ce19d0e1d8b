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
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.run_output import prepare_out_file
from planner.checks import is_number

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


def _real_array(value, name: str) -> np.ndarray:
    """``value`` as a numpy array of real numbers (bool and other dtypes refused)."""
    try:
        arr = np.asarray(value)
    except ValueError:  # ragged nested lists
        arr = None
    if arr is None or arr.dtype.kind not in "iuf":
        raise UserInputError(f"Cloud {name}: expected an array of numbers (got {value!r:.60})")
    return arr


def _check_finite(arr: np.ndarray, name: str) -> None:
    if arr.dtype.kind == "f" and not np.isfinite(arr).all():
        k = int(np.flatnonzero(~np.isfinite(arr).reshape(len(arr), -1).all(axis=1))[0])
        raise UserInputError(
            f"Cloud {name}: expected finite values (got {arr[k].tolist()!r} at index {k})"
        )


@dataclass
class Cloud:
    """Points (N, 3) m, ``scan_index`` (N,) int32, ``time_s`` (N,) float64 s.

    Arrays of another shape, or holding anything but finite numbers (integers for
    ``scan_index``), raise :class:`UserInputError` naming the field.
    """

    points: np.ndarray
    scan_index: np.ndarray
    time_s: np.ndarray

    def __post_init__(self) -> None:
        pts = _real_array(self.points, "points")
        if pts.size == 0 and pts.ndim == 1:
            pts = pts.reshape(0, 3)  # [] is an empty cloud
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise UserInputError(f"Cloud points: expected an (N, 3) array (got shape {pts.shape})")
        _check_finite(pts, "points")
        n = len(pts)
        idx = _real_array(self.scan_index, "scan_index")
        t = _real_array(self.time_s, "time_s")
        for name, arr in (("scan_index", idx), ("time_s", t)):
            if arr.shape != (n,):
                raise UserInputError(
                    f"Cloud {name}: expected shape ({n},), one value per point "
                    f"(got shape {arr.shape})"
                )
            _check_finite(arr, name)
        if idx.dtype.kind == "f" and not np.array_equal(idx, np.round(idx)):
            k = int(np.flatnonzero(idx != np.round(idx))[0])
            raise UserInputError(
                f"Cloud scan_index: expected integers (got {idx[k].item()!r} at index {k})"
            )
        lim = np.iinfo(np.int32)
        if n and (idx.min() < lim.min or idx.max() > lim.max):
            raise UserInputError(
                f"Cloud scan_index: expected integers in [{lim.min}, {lim.max}] "
                f"(got {idx.min().item()!r} .. {idx.max().item()!r})"
            )
        self.points = pts.astype(np.float64, copy=False)
        self.scan_index = idx.astype(np.int32)
        self.time_s = t.astype(np.float64, copy=False)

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
    if not isinstance(cloud, Cloud):
        raise UserInputError(f"voxel_downsample: expected a Cloud (got {cloud!r:.60})")
    if not is_number(voxel_m) or voxel_m <= 0:
        raise UserInputError(f"voxel size: expected a finite length > 0 m (got {voxel_m!r})")
    if len(cloud) == 0:
        return Cloud.empty()
    if np.abs(cloud.points).max() / voxel_m >= 2.0**62:  # cube indices must fit int64
        raise UserInputError(
            f"voxel size: expected a length of at least "
            f"{np.abs(cloud.points).max() / 2.0**62:.3g} m for this cloud (got {voxel_m!r})"
        )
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
    if not isinstance(cloud, Cloud):
        raise UserInputError(f"write_cloud: expected a Cloud (got {cloud!r:.60})")
    path = Path(path)
    ext = _format(path)
    if len(cloud) == 0:
        raise UserInputError(f"cloud file {str(path)!r}: the cloud has no points, nothing to write")
    o3d = import_open3d()
    existed = path.exists()
    # open3d only says yes or no; the probe says why not (and leaves no file behind)
    prepare_out_file(path, CLOUD_FORMATS, "cloud file")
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
    """Read a PLY/PCD written by :func:`write_cloud` (missing extra fields become 0).

    A file whose header declares no points gives an empty cloud. A file that is not a PLY/PCD
    point cloud, is cut short, or of which open3d reads fewer points than its header declares
    (open3d only prints a warning) raises :class:`UserInputError` naming the file.
    """
    path = Path(path)
    ext = _format(path)
    if not path.is_file():
        raise UserInputError(f"cloud file {str(path)!r} does not exist")
    declared = _declared_points(path, ext)
    if declared == 0:
        return Cloud.empty()  # open3d reads a PLY of none, and warns about a PCD of none
    o3d = import_open3d()
    pc = o3d.t.io.read_point_cloud(str(path))
    pts = (
        pc.point.positions.numpy().astype(np.float64)
        if "positions" in pc.point
        else np.zeros((0, 3))
    )
    n = len(pts)
    if n != declared:
        raise UserInputError(
            f"cloud file {str(path)!r}: expected the {declared} points its header declares "
            f"(open3d read {n}; the file is corrupt or of a kind open3d cannot read)"
        )
    idx = pc.point.scan_index.numpy().reshape(-1) if "scan_index" in pc.point else np.zeros(n)
    t = pc.point.time.numpy().reshape(-1) if "time" in pc.point else np.zeros(n)
    finite = np.isfinite(pts).all(axis=1)
    if not finite.all():  # an organized or non-dense cloud marks missing points with NaN
        pts, idx, t = pts[finite], idx[finite], t[finite]
    try:
        return Cloud(pts, idx, t)
    except UserInputError as exc:
        raise UserInputError(f"cloud file {str(path)!r}: {exc}") from None


#: Bytes of each PLY property type.
_PLY_SIZES = {
    **dict.fromkeys(("char", "int8", "uchar", "uint8"), 1),
    **dict.fromkeys(("short", "int16", "ushort", "uint16"), 2),
    **dict.fromkeys(("int", "int32", "uint", "uint32", "float", "float32"), 4),
    **dict.fromkeys(("double", "float64"), 8),
}
_HEADER_MAX = 1 << 20  # bytes searched for the end of a header


def _declared_points(path: Path, ext: str) -> int:
    """The number of points the header of the PLY/PCD file ``path`` declares, after checking
    that the file holds the data of that many (binary: bytes, ascii: values); a header that
    cannot be parsed or data cut short raise UserInputError naming the file."""
    with open(path, "rb") as f:
        head = f.read(_HEADER_MAX)
    if not head:
        raise UserInputError(
            f"cloud file {str(path)!r}: expected a point cloud (got an empty file, 0 bytes)"
        )
    parse = _ply_header if ext == ".ply" else _pcd_header
    try:
        n_points, fields, header_len, data, need = parse(head)
    except ValueError as exc:
        raise UserInputError(
            f"cloud file {str(path)!r}: expected a {ext[1:].upper()} point cloud header "
            f"({exc}; the file starts {head[:24]!r})"
        ) from None
    if n_points and not {"x", "y", "z"} <= set(fields):
        raise UserInputError(
            f"cloud file {str(path)!r}: expected x, y and z fields (got {', '.join(fields)})"
        )
    if need is None:  # not checkable (PLY list properties before or in the vertices)
        return n_points
    if data == "ascii":
        with open(path, "rb") as f:
            f.seek(header_len)
            have = _count_tokens(f.read())
        unit = "values"
    elif data == "binary_compressed":  # PCD: compressed and raw sizes, then the data
        raw = head[header_len : header_len + 4]
        need = 8 + (int.from_bytes(raw, "little") if len(raw) == 4 else 0)
        have, unit = path.stat().st_size - header_len, "data bytes"
    else:
        have, unit = path.stat().st_size - header_len, "data bytes"
    if have < need:
        raise UserInputError(
            f"cloud file {str(path)!r}: expected {need} {unit} for the {n_points} points "
            f"its header declares (got {have}; the file is cut short)"
        )
    return n_points


def _ply_header(head: bytes):
    """(vertex count, vertex property names, header length, 'ascii' or 'binary', values or
    bytes up to the last vertex, or None if not computable) of a PLY header; ValueError."""
    match = re.search(rb"(?m)^end_header[ \t\r]*$", head)  # a line of its own
    end = match.start() if match else -1
    if not head.startswith(b"ply") or end < 0:
        raise ValueError("no 'ply' ... 'end_header'")
    newline = head.find(b"\n", end)
    if newline < 0:
        raise ValueError("no line break after 'end_header'")
    fmt, elements = None, []  # [name, count, [property size or None for a list]]
    names: dict[str, list[str]] = {}
    for line in head[:end].decode("ascii", "replace").splitlines()[1:]:
        w = line.split()
        if not w or w[0] in ("comment", "obj_info"):
            continue
        if w[0] == "format" and len(w) == 3:
            fmt = w[1]
        elif w[0] == "element" and len(w) == 3 and w[2].isdigit():
            elements.append((w[1], int(w[2]), []))
            names.setdefault(w[1], [])
        elif w[0] == "property" and elements and len(w) >= 3:
            if w[1] == "list":
                elements[-1][2].append(None)
            elif w[1] in _PLY_SIZES:
                elements[-1][2].append(_PLY_SIZES[w[1]])
            else:
                raise ValueError(f"unknown property type {w[1]!r}")
            names[elements[-1][0]].append(w[-1])
        else:
            raise ValueError(f"unexpected header line {line.strip()!r:.40}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise ValueError(f"format {fmt!r}")
    if "vertex" not in names:
        raise ValueError("no 'element vertex'")
    data = "ascii" if fmt == "ascii" else "binary"
    n_points = next(count for name, count, _ in elements if name == "vertex")
    need = 0
    for name, count, sizes in elements:  # the elements up to the vertices, in file order
        if None in sizes:
            need = None
            break
        need += count * (len(sizes) if data == "ascii" else sum(sizes))
        if name == "vertex":
            break
    return n_points, names["vertex"], newline + 1, data, need


def _pcd_header(head: bytes):
    """(point count, field names, header length, DATA kind, values or bytes of the points) of
    a PCD header; ValueError."""
    keys: dict[str, list[str]] = {}
    pos = 0
    while True:
        newline = head.find(b"\n", pos)
        if newline < 0:
            raise ValueError("no 'DATA' line")
        line = head[pos:newline].decode("ascii", "replace").strip()
        pos = newline + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        keys[key.upper()] = values
        if key.upper() == "DATA":
            break
    for key in ("FIELDS", "SIZE", "TYPE"):
        if key not in keys:
            raise ValueError(f"no {key!r} line")
    fields = keys["FIELDS"]
    try:
        sizes = [int(v) for v in keys["SIZE"]]
        counts = [int(v) for v in keys.get("COUNT", ["1"] * len(fields))]
        if "POINTS" in keys:
            (n_points,) = (int(v) for v in keys["POINTS"])
        else:
            n_points = int(keys["WIDTH"][0]) * int(keys["HEIGHT"][0])
    except (ValueError, KeyError, IndexError):
        raise ValueError("bad SIZE, COUNT or POINTS") from None
    if not len(fields) == len(sizes) == len(keys["TYPE"]) == len(counts) or n_points < 0:
        raise ValueError("FIELDS, SIZE, TYPE and COUNT differ in length")
    data = (keys["DATA"] or [""])[0].lower()
    if data not in ("ascii", "binary", "binary_compressed"):
        raise ValueError(f"DATA {data!r}")
    if data == "ascii":
        need = n_points * sum(counts)
    else:
        need = n_points * sum(s * c for s, c in zip(sizes, counts, strict=True))
    return n_points, fields, pos, data, need


_WHITESPACE = np.zeros(256, dtype=bool)
_WHITESPACE[[9, 10, 11, 12, 13, 32]] = True


def _count_tokens(data: bytes) -> int:
    """Number of whitespace-separated words in ``data``."""
    if not data:
        return 0
    ws = _WHITESPACE[np.frombuffer(data, dtype=np.uint8)]
    return int(np.count_nonzero(~ws[1:] & ws[:-1]) + (not ws[0]))
