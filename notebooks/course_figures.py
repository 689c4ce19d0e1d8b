"""Drawing and running helpers shared by the course notebooks 04-07 (the four states of
the paper's method), so that each notebook's cells show the method and not the plotting.

The notebooks import it from their own folder (their kernel runs in ``notebooks/``):
``from course_figures import draw_world, draw_rect, run, draw_path, state_legend``.
"""

from __future__ import annotations

from matplotlib.patches import Polygon

from amoeba_bullet.figures import STATE_COLOURS, STATE_LABELS
from planner import make_planner
from planner.geometry import rectangle_corners
from planner.planar_world import run_episode


def draw_world(ax, scenario, xlim=None, ylim=None):
    """A planar scenario (``planner.scenarios``): its obstacles, start (circle), goal (star)."""
    for poly in scenario.polygons:
        ax.add_patch(Polygon(poly, closed=True, facecolor="0.55", edgecolor="0.3"))
    ax.plot(*scenario.start_pose[:2], "o", ms=9, mfc="w", mec="k")
    ax.plot(*scenario.goal, "*", ms=15, color="gold", mec="k")
    ax.set_xlim(xlim or scenario.bounds[0::2])
    ax.set_ylim(ylim or scenario.bounds[1::2])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_rect(ax, xy, heading, footprint, **kw):
    """The rectangle R_X of ``footprint`` placed at ``xy`` with body heading ``heading`` (rad)."""
    ax.add_patch(Polygon(rectangle_corners(xy, heading, footprint), closed=True, **kw))


def run(name, scenario, catalogue, params, seed=0, max_decisions=400, after_decision=None):
    """One planar episode of planner ``name`` on ``scenario``: (planner, EpisodeRecord).

    ``after_decision(planner, decision)``, when given, is called after each decision (to
    look at the planner's state along the run, e.g. its memory table)."""
    planner = make_planner(name, catalogue, params, seed=seed)
    if after_decision is not None:
        decide = planner.decide

        def watched(*args, **kwargs):
            decision = decide(*args, **kwargs)
            after_decision(planner, decision)
            return decision

        planner.decide = watched
    record = run_episode(scenario.world(), planner, scenario.start_pose, scenario.goal,
                         max_decisions=max_decisions)
    return planner, record


def draw_path(ax, record):
    """The path coloured by the state of each decision (Fig. 3's states), the
    reconfigurations (orange diamonds, labelled) and the deadlocks (red crosses)."""
    for i, state in enumerate(record.states):
        ax.plot(record.path[i:i + 2, 0], record.path[i:i + 2, 1], color=STATE_COLOURS[state],
                lw=2.2)
    for i in range(1, len(record.configurations)):
        before, after = record.configurations[i - 1], record.configurations[i]
        if after != before:
            ax.plot(*record.path[i - 1], "D", color="orange", mec="k", ms=7)
            ax.annotate(f"{before}->{after}", record.path[i - 1], fontsize=8, xytext=(4, -12),
                        textcoords="offset points")
    for t in record.transitions:
        if t.reason in ("DL", "memory_return"):
            ax.plot(*t.position, "X", color="red", mec="k", ms=10)


def state_legend(ax, loc="lower left"):
    """The legend of :func:`draw_path`."""
    for state, colour in STATE_COLOURS.items():
        ax.plot([], [], color=colour, lw=2.2, label=STATE_LABELS[state])
    ax.plot([], [], "D", color="orange", mec="k", label="reconfiguration")
    ax.plot([], [], "X", color="red", mec="k", label="deadlock")
    ax.legend(loc=loc, fontsize=7)
