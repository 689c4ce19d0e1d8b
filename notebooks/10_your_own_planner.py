# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 10. Writing your own planner, run in both engines
#
# Every planner of the project, the paper's method included, is a subclass of
# `planner.Planner` with two methods:
#
# - `reset(start_pose, goal_xy, configuration)`: start a run (the base class re-seeds the
#   generator `self.rng`, clears the record and stores the goal $G$ as `self.goal`);
# - `decide(obs) -> Decision`: given one `Observation` (the pose $(x, y, \psi)$, the
#   configuration, the detected points $p_j$ and the goal), return the next position $q_i$,
#   the configuration to be in while moving there, and the planner's state.
#
# The loop around it is the same for every planner: observe, decide, move. This notebook
# writes a small greedy planner, runs it with `planner.planar_world.run_episode`, sees it
# fail where the paper's Boundary Following is needed (the deadlock of its Figs. 6-7), and
# compares it with the paper's method on the same scenario, then runs the same class on a
# scene file in both engines of `Simulation`, planar and PyBullet. The step length is the paper's
# eq. (2) without the disturbance, $\lambda = c_1 \min_j |q_{i-1} - p_j|$, clipped by
# eq. (3), $\lambda \le |x_{goal} - q_{i-1}|$.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from amoeba_bullet import figures
from amoeba_bullet.simulation import Simulation, planner_catalogue
from planner import Decision, Planner, PlannerParams, PlannerState, make_planner
from planner.planar_world import run_episode
from planner.scenarios import SCENARIOS

catalogue = planner_catalogue(names=("T", "d"))

# %% [markdown]
# ## A greedy planner
#
# It heads for the goal. Of the headings $\theta$ closest to the goal direction first
# (0, +-20, +-40 ... degrees off it), it takes the first whose straight step keeps a bubble
# of radius $r = \frac{1}{2}\sqrt{l_X^2 + b_X^2} + d_s$ (the footprint's half diagonal plus
# the safe distance, so the in-place turn is safe too) clear of every point $p_j$. It never
# changes shape and has no notion of a deadlock.

# %%
class GreedyPlanner(Planner):
    """Head for the goal; step c1 * (nearest point) long; turn aside when the way is blocked."""

    name = "greedy"
    OFFSETS_DEG = (0, 20, -20, 40, -40, 60, -60, 80, -80, 100, -100, 120, -120, 150, -150, 180)
    """Heading offsets from the goal direction tried in turn, deg."""

    def decide(self, obs):
        x, y, yaw = obs.pose
        q = np.array([x, y])
        to_goal = self.goal - q
        fp = self.catalogue[obs.configuration]
        radius = 0.5 * math.hypot(fp.length_m, fp.width_m) + self.params.safe_distance_m
        pts = obs.obstacle_points
        step = adaptive_step(obs, self.params)
        base = math.atan2(to_goal[1], to_goal[0])
        for offset in self.OFFSETS_DEG:
            theta = base + math.radians(offset)
            target = q + step * np.array([math.cos(theta), math.sin(theta)])
            if len(pts) == 0 or segment_distance(pts, q, target).min() > radius:
                return Decision(tuple(target), obs.configuration, PlannerState.REACHING_GOAL,
                                heading_rad=theta)
        return Decision((x, y), obs.configuration, PlannerState.REACHING_GOAL, heading_rad=yaw)


def adaptive_step(obs, params):
    """lambda = c1 min|q - p_j| (eq. 2 without the disturbance), bounded, clipped by eq. (3)."""
    q = np.array(obs.pose[:2])
    goal_m = float(np.linalg.norm(np.array(obs.goal) - q))
    if len(obs.obstacle_points) == 0:
        return min(params.max_step_m, goal_m)
    nearest = float(np.min(np.linalg.norm(obs.obstacle_points - q, axis=1)))
    lam = min(max(params.step_gain * nearest, params.min_step_m), params.max_step_m)
    return min(lam, goal_m)  # eq. (3)


def segment_distance(points, a, b):
    """Distance of every point (N, 2) to the segment a-b, m."""
    ab = b - a
    t = np.clip(((points - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


# %% [markdown]
# ## Running it in the planar world
#
# `run_episode(world, planner, start_pose, goal)` calls `planner.reset` and then loops
# observe -> `planner.decide` -> move until the goal is reached, the robot is stuck, a
# collision happens or the decisions run out. In the open field the greedy planner goes
# straight; in front of Fig. 9's wall it is stuck.

# %%
def draw(ax, scenario, record, label):
    for poly in scenario.polygons:
        ax.add_patch(Polygon(poly, closed=True, facecolor="0.6", edgecolor="0.3"))
    ax.plot(*record.path.T, ".-", ms=3, lw=1.4, label=label)
    ax.plot(*scenario.start_pose[:2], "o", mfc="w", mec="k")
    ax.plot(*scenario.goal, "*", ms=13, color="gold", mec="k")
    ax.set_xlim(scenario.bounds[0::2])
    ax.set_ylim(scenario.bounds[1::2])
    ax.set_aspect("equal")


params = PlannerParams()
records = {}
for key in ("open", "fig9"):
    scenario = SCENARIOS[key]()
    greedy = GreedyPlanner(catalogue, params, seed=0)
    records[key] = run_episode(scenario.world(), greedy, scenario.start_pose, scenario.goal,
                               max_decisions=150, stuck_decisions=20)
    print(f"{key:5s} greedy: {records[key].status}, {records[key].decisions} decisions, "
          f"path {records[key].path_length_m:.1f} m")
assert records["open"].status == "reached"
assert records["fig9"].status != "reached"

fig9 = SCENARIOS["fig9"]()
paper = run_episode(fig9.world(), make_planner("shape-shifting", catalogue, params, seed=0),
                    fig9.start_pose, fig9.goal, max_decisions=150)
fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
draw(axes[0], SCENARIOS["open"](), records["open"], "greedy")
axes[0].set_title(f"open field: greedy {records['open'].status}")
draw(axes[1], fig9, records["fig9"], f"greedy ({records['fig9'].status})")
axes[1].plot(*paper.path.T, lw=1.6, color="tab:green", label=f"shape-shifting ({paper.status})")
axes[1].legend(loc="lower left", fontsize=8)
axes[1].set_title("Fig. 9: greedy against the paper's method")
plt.show()

# %% [markdown]
# The greedy planner walks up to the wall, then turns to and fro in front of it: the
# "direction changes times without number" of the paper's Fig. 6. Boundary Following
# (notebook 6) is the cure; Accessibility to Narrow Space (notebook 5) is the shortcut.
#
# ## Running it in both engines
#
# The same class drives the simulation: `Simulation` takes a planner object (or a class,
# or `path/to/file.py:Class` on the command line, `amoeba-bullet run --planner ...`) as well
# as a built-in name, and runs it through the same loop in either engine: the planar world
# (kinematic, fast) and PyBullet (the tracks drive the robot to each $q_i$, the multi-layer
# laser scans). On the `narrow-passage` scene, a few decisions each (physics is slower):

# %%
ENGINE_DECISIONS = 6
engine_runs = {}
for engine in ("planar", "bullet"):
    with Simulation("narrow-passage", planner=GreedyPlanner(catalogue, params, seed=0),
                    engine=engine, seed=0, max_decisions=ENGINE_DECISIONS) as sim:
        result = sim.run()
        xy = np.array([[row["x"], row["y"]] for row in sim.trajectory])
        engine_runs[engine] = (result, xy)
        scene = sim.scene
    print(f"greedy, {engine:6s}: {result['status']} after {result['decisions']} decisions, "
          f"path {result['path_length_m']:.2f} m, {result['sim_time_s']:.1f} s simulated")
physics = engine_runs["bullet"][0]
assert physics["decisions"] == ENGINE_DECISIONS and physics["path_length_m"] > 0

fig, ax = plt.subplots(figsize=(9, 5))
figures.draw_scene(ax, scene)
for engine, (result, xy) in engine_runs.items():
    ax.plot(*xy.T, lw=2, label=f"{engine} engine: {result['path_length_m']:.2f} m")
ax.legend(loc="upper left", fontsize=8)
ax.set_title(f"GreedyPlanner, the first {ENGINE_DECISIONS} decisions in the two engines")
plt.show()

# %% [markdown]
# The physical robot does not land exactly on each $q_i$ (track slip, the closed-loop
# follower): the two path lengths differ, and over a longer run the scans, and with them
# the decisions, part ways.

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** How many decisions did the greedy planner need in the open field?
# Read it from `records`.

# %%
def check_decision_count(answer):
    """Exercise 1: the greedy planner's decisions in the open field."""
    if answer is None:
        print("check_decision_count: not answered yet")
        return
    assert int(answer) == records["open"].decisions, (
        f"{answer}: the EpisodeRecord of the open field holds the count")
    print("check_decision_count: correct")


answer = None  # your answer
check_decision_count(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = records["open"].decisions
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = records["open"].decisions
check_decision_count(answer)

# %% [markdown]
# **Exercise 2.** Write a function `step(obs)` returning the paper's step length without
# disturbance, eqs. (2)-(3) with $c_1 = 0.5$: half the distance to the nearest point, but no
# more than the distance to the goal (leave out the package's bounds). The check tries it
# on three observations.

# %%
def check_step_function(answer):
    """Exercise 2: a function obs -> lambda = min(c1 min|q - p_j|, |goal - q|), c1 = 0.5."""
    if answer is None:
        print("check_step_function: not answered yet")
        return
    from planner import Observation

    cases = [((0.0, 0.0, 0.0), [[2.0, 0.0], [0.0, 3.0]], (9.0, 0.0), 1.0),
             ((1.0, 1.0, 0.3), [[1.0, 1.6]], (8.0, 1.0), 0.3),
             ((0.0, 0.0, 0.0), [[5.0, 5.0]], (0.5, 0.0), 0.5)]
    for pose, pts, goal, expected in cases:
        got = float(answer(Observation(pose, "T", np.array(pts), goal)))
        assert abs(got - expected) < 1e-9, (
            f"for points {pts} seen from {pose[:2]}, goal {goal}: {got}, expected {expected}")
    print("check_step_function: correct")


answer = None  # your answer
check_step_function(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# def answer(obs):
#     q = np.array(obs.pose[:2])
#     nearest = np.linalg.norm(obs.obstacle_points - q, axis=1).min()
#     return min(0.5 * nearest, np.linalg.norm(np.array(obs.goal) - q))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
def answer(obs):
    q = np.array(obs.pose[:2])
    nearest = np.linalg.norm(obs.obstacle_points - q, axis=1).min()
    return min(0.5 * nearest, np.linalg.norm(np.array(obs.goal) - q))
check_step_function(answer)

# %% [markdown]
# ## What to try next
#
# - Give the greedy planner a deadlock test (a heading reversal $\ge \varphi$) and a wall
#   follower: you have rebuilt the paper's Boundary Following.
# - Let it change shape: return `Decision(..., configuration="d", ...)` in front of a gap
#   "d" fits (`catalogue["d"].width_m`).
# - `planner/baselines.py` holds two more planners written this way (Bug2, APF).
