"""A planner's occupancy grid as files: ``map.npz`` and a ROS map (PGM + YAML).

The ROS map is map_server's format (what Nav2's map server and rviz load): a binary PGM
(P5, 8 bit) whose first row is the grid's top (largest y), occupied cells 0 (black), free
254, unknown 205, and a YAML file naming the image, the resolution, the origin of the
lower-left pixel ``[x, y, yaw]``, ``negate``, ``occupied_thresh`` and ``free_thresh``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

OCCUPIED_THRESH = 0.65
"""Cells with P(occupied) above this are written occupied (map_server's usual value)."""

FREE_THRESH = 0.196
"""Cells with P(occupied) below this are written free (map_server's usual value)."""

PGM_OCCUPIED, PGM_FREE, PGM_UNKNOWN = 0, 254, 205
"""Pixel values of the trinary image."""


def probability(log_odds: np.ndarray) -> np.ndarray:
    """P(occupied) of log-odds cells."""
    return 1.0 / (1.0 + np.exp(-np.asarray(log_odds, dtype=float)))


def pgm_pixels(log_odds: np.ndarray) -> np.ndarray:
    """The image rows (top row = largest y) of a log-odds grid[ny, nx], uint8."""
    p = probability(log_odds)
    img = np.full(p.shape, PGM_UNKNOWN, dtype=np.uint8)
    img[p > OCCUPIED_THRESH] = PGM_OCCUPIED
    img[p < FREE_THRESH] = PGM_FREE
    return img[::-1]


def write_map(out_dir: Path, log_odds, origin_xy, resolution_m: float,
              stem: str = "map") -> dict:
    """Write ``stem.npz`` (log_odds, probability, origin, resolution), ``stem.pgm`` and
    ``stem.yaml`` into ``out_dir``; returns {"map": ..., "map_pgm": ..., "map_yaml": ...}."""
    out_dir = Path(out_dir)
    lo = np.asarray(log_odds, dtype=np.float32)
    np.savez_compressed(out_dir / f"{stem}.npz", log_odds=lo, probability=probability(lo),
                        origin=np.asarray(origin_xy, dtype=float),
                        resolution=np.float64(resolution_m))
    img = pgm_pixels(lo)
    h, w = img.shape
    with open(out_dir / f"{stem}.pgm", "wb") as fh:
        fh.write(f"P5\n{w} {h}\n255\n".encode("ascii"))
        fh.write(img.tobytes())
    yaml = (f"image: {stem}.pgm\nmode: trinary\nresolution: {float(resolution_m):.6g}\n"
            f"origin: [{float(origin_xy[0]):.6g}, {float(origin_xy[1]):.6g}, 0.0]\n"
            f"negate: 0\noccupied_thresh: {OCCUPIED_THRESH}\nfree_thresh: {FREE_THRESH}\n")
    (out_dir / f"{stem}.yaml").write_text(yaml, encoding="utf-8")
    return {"map": f"{stem}.npz", "map_pgm": f"{stem}.pgm", "map_yaml": f"{stem}.yaml"}


def occupied_points(log_odds: np.ndarray, origin_xy, resolution_m: float, z_m: float = 0.0
                    ) -> np.ndarray:
    """Centres of the cells the ROS map calls occupied (P(occupied) above
    ``OCCUPIED_THRESH``), at height ``z_m``, (K, 3) m, row by row from the grid's first."""
    j, i = np.nonzero(probability(log_odds) > OCCUPIED_THRESH)
    r = float(resolution_m)
    return np.stack([origin_xy[0] + (i + 0.5) * r, origin_xy[1] + (j + 0.5) * r,
                     np.full(len(j), float(z_m))], axis=1)


def read_map(path) -> tuple[np.ndarray, tuple[float, float], float]:
    """(log_odds grid[ny, nx], origin (x0, y0) m, resolution m) of a ``map.npz``;
    ValueError naming the file when it is not one."""
    try:
        with np.load(path) as z:
            lo = np.asarray(z["log_odds"], dtype=np.float32)
            origin = tuple(float(v) for v in np.asarray(z["origin"], dtype=float).reshape(-1))
            res = float(z["resolution"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a map.npz ({str(exc).splitlines()[0]})") from None
    if lo.ndim != 2 or len(origin) != 2 or not res > 0 or not np.isfinite(lo).all():
        raise ValueError(f"{path}: not a map.npz (log_odds {lo.shape}, origin {origin}, "
                         f"resolution {res})")
    return lo, origin, res


def read_pgm(path) -> np.ndarray:
    """A binary (P5, 8-bit) PGM's pixels, (rows, columns) uint8 (comments allowed)."""
    data = Path(path).read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    if fields[0] != b"P5" or int(fields[3]) > 255:
        raise ValueError(f"{path}: not an 8-bit binary PGM")
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(data[pos + 1:pos + 1 + w * h], dtype=np.uint8).reshape(h, w)
