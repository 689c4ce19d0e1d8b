"""Top-down PNG of a scene: the body-band occupancy grid, obstacle outlines, gaps, start/goal."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from amoeba_bullet.scene.model import DEFAULT_Z_BAND, Scene

GAP_COLORS = {"doorway": "tab:green", "d_gap": "tab:orange", "narrow": "tab:red"}


def save_topdown_png(
    scene: Scene,
    path,
    meta: dict | None = None,
    grid=None,
    resolution_m: float = 0.05,
    dpi: int = 90,
) -> Path:
    """Write a top-down picture of ``scene`` to ``path`` (PNG, no timestamp: deterministic).

    Grey cells: occupied in the body band ``DEFAULT_Z_BAND``; dashed outlines: overhead
    slabs the robot passes under; coloured bars: gaps from ``meta["gaps"]``.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    if grid is None:
        grid, _, resolution_m = scene.occupancy_grid(resolution_m)
    sx, sy = scene.size
    fig = Figure(figsize=(min(10.0, 0.45 * sx + 1.5), min(8.0, 0.45 * sy + 1.0)), dpi=dpi)
    ax = fig.add_subplot(1, 1, 1)
    ax.imshow(
        np.asarray(grid, dtype=float),
        origin="lower",
        cmap="Greys",
        vmin=0,
        vmax=1.6,
        extent=(0, grid.shape[1] * resolution_m, 0, grid.shape[0] * resolution_m),
        interpolation="nearest",
    )
    for solid in scene.solids():
        z = solid.vertices[:, 2]
        if z.min() > DEFAULT_Z_BAND[1]:  # entirely above the band: an overhang
            from amoeba_bullet.scene.geometry import convex_hull_2d

            hull = convex_hull_2d(solid.vertices[:, :2])
            ring = np.vstack([hull, hull[:1]])
            ax.plot(ring[:, 0], ring[:, 1], "--", color="tab:blue", lw=0.8)
    for gap in (meta or {}).get("gaps", []):
        cx, cy = gap["center"]
        half = gap["width_m"] / 2
        xs, ys = (
            ([cx - half, cx + half], [cy, cy])
            if gap["wall_axis"] == "x"
            else ([cx, cx], [cy - half, cy + half])
        )
        ax.plot(xs, ys, color=GAP_COLORS.get(gap["kind"], "k"), lw=3)
        fits = "+".join(gap["fits"]) or "none"
        ax.annotate(
            f"{gap['width_m']:.2f} m ({fits})",
            (cx, cy),
            fontsize=6,
            xytext=(3, 3),
            textcoords="offset points",
        )
    if scene.start is not None:
        ax.plot(*scene.start.xy, "o", color="tab:green", ms=7, label="start")
    if scene.goal is not None:
        ax.plot(*scene.goal.xy, "*", color="tab:red", ms=11, label="goal")
    ax.set_xlim(0, sx)
    ax.set_ylim(0, sy)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{scene.name}: body band {DEFAULT_Z_BAND[0]}-{DEFAULT_Z_BAND[1]} m", fontsize=8)
    ax.legend(loc="upper right", fontsize=6)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, format="png", metadata={"Software": None})
    return path
