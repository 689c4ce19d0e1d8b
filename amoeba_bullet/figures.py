"""Figures of runs in the paper's style: the top-down path coloured by planner state, and the
distance to the goal against decisions (the paper's Fig. 10(b))."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

STATE_COLOURS = {
    "reaching_goal": "#1f77b4",
    "narrow_space": "#2ca02c",
    "boundary_following": "#d62728",
    "reconfiguration_memory": "#9467bd",
}
STATE_LABELS = {
    "reaching_goal": "Reaching The Goal",
    "narrow_space": "Accessibility to Narrow Space",
    "boundary_following": "Boundary Following",
    "reconfiguration_memory": "Reconfiguration Memory",
}
_META = {"Software": None}  # no version or date stamps: the same run gives the same PNG


def _figure(figsize):
    """A matplotlib Figure with its own Agg canvas: no pyplot state, no backend switch (so
    figures made here do not disturb an inline notebook backend)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def draw_scene(ax, scene) -> None:
    """Obstacle outlines of the robot's height band, start and goal."""
    from matplotlib.patches import Polygon

    for poly in scene.obstacle_polygons():
        ax.add_patch(Polygon(poly, closed=True, facecolor="0.35", edgecolor="0.2", lw=0.5))
    sx, sy = scene.size
    ax.set_xlim(0, sx)
    ax.set_ylim(0, sy)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if scene.start is not None:
        ax.plot(*scene.start.xy, marker="o", ms=9, color="k", mfc="w", zorder=5, label="start S")
    if scene.goal is not None:
        ax.plot(*scene.goal.xy, marker="*", ms=14, color="gold", mec="k", zorder=5,
                label="goal G")


def path_figure(scene, result: dict, trajectory: list[dict], out: Path,
                memory_targets: list | None = None, title: str | None = None,
                occupancy=None) -> Path:
    """Top-down figure: obstacles, the path coloured by state, reconfiguration, deadlock and
    memory-target points, start and goal, legend; under them the planner's map
    ``occupancy`` = (log-odds grid, origin, resolution) when given (white free, grey
    unknown, black occupied)."""
    fig = _figure((9, 9 * scene.size[1] / max(scene.size[0], 1e-6) + 0.8))
    ax = fig.add_subplot()
    if occupancy is not None:
        log_odds, (x0, y0), res = occupancy
        ny, nx = np.shape(log_odds)
        prob = 1.0 / (1.0 + np.exp(-np.asarray(log_odds, dtype=float)))
        ax.imshow(prob, origin="lower", cmap="gray_r", vmin=0.0, vmax=1.0, zorder=0,
                  extent=(x0, x0 + nx * res, y0, y0 + ny * res), interpolation="nearest")
    draw_scene(ax, scene)
    xy = np.array([[r["x"], r["y"]] for r in trajectory])
    states = [r["state"] for r in trajectory]
    seen = set()
    for i in range(1, len(xy)):
        s = states[i]
        label = STATE_LABELS.get(s, s) if s not in seen else None
        seen.add(s)
        ax.plot(xy[i - 1:i + 1, 0], xy[i - 1:i + 1, 1], color=STATE_COLOURS.get(s, "k"),
                lw=2.2, label=label, solid_capstyle="round")
    rc = result.get("reconfigurations", [])
    if rc:
        pts = np.array([r["xy"] for r in rc])
        ax.scatter(pts[:, 0], pts[:, 1], marker="D", s=60, c="orange", edgecolors="k",
                   zorder=6, label="reconfiguration")
        anchors: list[list] = []  # [xy, labels so far]: changes at one spot stack
        for r in rc:
            near = next((a for a in anchors if math.dist(a[0], r["xy"]) < 0.3), None)
            if near is None:
                near = [r["xy"], 0]
                anchors.append(near)
            ax.annotate(f"{r['from']}→{r['to']}", near[0], textcoords="offset points",
                        xytext=(6, 6 + 10 * near[1]), fontsize=8)
            near[1] += 1
    dl = result.get("deadlocks", [])
    if dl:
        pts = np.array([d["xy"] for d in dl])
        ax.scatter(pts[:, 0], pts[:, 1], marker="X", s=80, c="red", edgecolors="k", zorder=6,
                   label="deadlock (DL)")
    if memory_targets:
        pts = np.array(memory_targets)
        ax.scatter(pts[:, 0], pts[:, 1], marker="s", s=90, facecolors="none",
                   edgecolors="purple", linewidths=2, zorder=6, label="memory target P_m")
    ax.set_title(title or f"{result['planner']} ({result['engine']}): {result['status']}, "
                 f"path {result['path_length_m']:.1f} m")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    fig.savefig(out, dpi=110, metadata=_META)
    return Path(out)


def distance_figure(distances: list[float], out: Path, title: str = "") -> Path:
    """Distance to the goal against decisions (Fig. 10(b))."""
    fig = _figure((7, 3.5))
    ax = fig.add_subplot()
    ax.plot(np.arange(len(distances)), distances, color="#1f77b4", lw=1.8)
    ax.set_xlabel("decision i")
    ax.set_ylabel("distance to goal (m)")
    ax.grid(alpha=0.3)
    ax.set_title(title or "distance to the goal")
    fig.tight_layout()
    fig.savefig(out, dpi=110, metadata=_META)
    return Path(out)


def overlay_figure(scene, runs: list[tuple[str, list[dict]]], out: Path, title: str = "") -> Path:
    """All paths of several runs over one scene, a colour per planner."""
    from matplotlib import colormaps

    fig = _figure((9, 9 * scene.size[1] / max(scene.size[0], 1e-6) + 0.8))
    ax = fig.add_subplot()
    draw_scene(ax, scene)
    names = sorted({n for n, _ in runs})
    cmap = colormaps["tab10"]
    colours = {n: cmap(i % 10) for i, n in enumerate(names)}
    labelled = set()
    for name, traj in runs:
        xy = np.array([[r["x"], r["y"]] for r in traj])
        ax.plot(xy[:, 0], xy[:, 1], color=colours[name], lw=1.4, alpha=0.75,
                label=name if name not in labelled else None)
        labelled.add(name)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or "paths")
    fig.tight_layout()
    fig.savefig(out, dpi=110, metadata=_META)
    return Path(out)
