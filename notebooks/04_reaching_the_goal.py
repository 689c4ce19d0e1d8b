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
# # 4. Reaching The Goal, eqs. (1)-(7)
#
# The paper's method is local and reactive: at every decision it looks at the detected
# obstacle points $p_j$ around the robot (notebook 2) and picks the next position $q_i$. It
# has four states (the paper's **Fig. 3**, drawn below), one notebook each:
#
# - **Reaching The Goal** (entered first; this notebook): candidate positions, eqs. (1)-(7);
# - **Accessibility to Narrow Space** (notebook 5): when both sides of the current shape are
#   blocked, try another shape (eq. (8)); the environmental variation EV enters it, the
#   reconfiguration end RE leaves it;
# - **Boundary Following** (notebook 6): on a deadlock DL (a heading reversal
#   $\ge \varphi$) follow the obstacle until the robot is closer to the goal than where it
#   deadlocked ($D_{rG} < D_{block}$);
# - **Reconfiguration Memory** (notebook 7): remember where the robot reconfigured, and go
#   back there after a deadlock nearby.
#
# This notebook takes one decision of Reaching The Goal apart on one observation, on the
# paper's **Fig. 4** (the candidates $x_i(k)$ around $q_{i-1}$ and the rectangle $R_X$ placed
# at each):
#
# $$x_i(k) = q_{i-1} + \Delta t\,\dot x, \quad k = 1..c_3 \qquad (1)$$
#
# $$\lambda = c_1 \min_j |q_{i-1} - p_j| + c_2 \min_j |q_{i-1} - p_j|\,(2\,\mathrm{rand} - 1),
# \qquad \theta_k = \theta_{k-1} + \frac{2\pi}{c_3} + \frac{\pi}{c_4}(2\,\mathrm{rand} - 1)
# \qquad (2)$$
#
# $$\lambda = \min(\lambda, |x_{goal} - q_{i-1}|) \qquad (3)$$
#
# $$d_{Xk}(j) = |r_j - p_j|, \quad d_{Xk}(1) \le d_{Xk}(2) \le \dots,
# \quad \text{abolish } x_i(k) \text{ if } d_{Xk}(1) \le d_s \qquad (4)$$
#
# $$f = K \frac{1}{1 + D_k^2} + d_{goal}(k) \qquad (5), \qquad
# d_{goal}(k) = |x_i(k) - x_{goal}| \qquad (6)$$
#
# $$q_i = f(x_i(k)) + (\mathrm{rand} - 1/2) \qquad (7)$$
#
# It uses the `planner` package (pure numpy, no physics); lengths are metres, angles
# radians unless a name says `_deg`. With sliders for $c_1, c_2, c_3, c_4, K, d_s$ in a
# running notebook.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np
from course_figures import draw_rect, draw_world
from matplotlib.patches import FancyBboxPatch

from amoeba_bullet.simulation import planner_catalogue
from planner import PlannerParams
from planner.geometry import footprint_clearance
from planner.planar_world import ScannerLayout
from planner.reaching_goal import (
    candidate_headings,
    generate_candidates,
    goal_cost,
    motion_admissible,
    nearest_distance,
    perturb,
    step_length,
)
from planner.scenarios import SCENARIOS

# %% [markdown]
# ### Fig. 3, the state transition diagram

# %%
def draw_fig3():
    boxes = {"Reaching The Goal": (0.0, 1.0), "Boundary Following": (0.0, -1.0),
             "Accessibility to\nNarrow Space": (3.2, 0.0), "Reconfiguration\nMemory": (6.2, 0.0)}
    fig, ax = plt.subplots(figsize=(9, 3.4))
    for label, (x, y) in boxes.items():
        ax.add_patch(FancyBboxPatch((x - 1.05, y - 0.35), 2.1, 0.7,
                                    boxstyle="round,pad=0.05", fc="#dde8f5", ec="k"))
        ax.text(x, y, label, ha="center", va="center", fontsize=9)
    arrows = [((0.0, 0.62), (0.0, -0.62), "DL", (-0.25, 0.0)),
              ((0.3, -0.62), (0.3, 0.62), "$D_{rG} < D_{block}$", (0.95, 0.0)),
              ((1.1, 0.9), (2.3, 0.3), "EV", (0.0, 0.25)),
              ((1.1, -0.9), (2.3, -0.3), "EV", (0.0, -0.25)),
              ((2.2, 0.05), (1.1, 0.75), "RE", (-0.25, -0.2)),
              ((4.3, 0.1), (5.1, 0.1), "store $m_{ei}$", (0.0, 0.22)),
              ((5.6, 0.4), (1.1, 1.15), "DL and $d_P < l$: go to $P_{mi}$;\n"
               "$d_{rn} < \\delta$: back to G", (0.4, 0.5))]
    for start, end, text, (dx, dy) in arrows:
        ax.annotate("", xy=end, xytext=start, arrowprops={"arrowstyle": "->", "lw": 1.3})
        ax.text((start[0] + end[0]) / 2 + dx, (start[1] + end[1]) / 2 + dy, text,
                ha="center", va="center", fontsize=8, color="tab:red")
    ax.text(-1.6, 1.5, "start", fontsize=8)
    ax.annotate("", xy=(-0.9, 1.3), xytext=(-1.4, 1.55), arrowprops={"arrowstyle": "->"})
    ax.set_xlim(-1.8, 7.5)
    ax.set_ylim(-1.6, 2.2)
    ax.axis("off")
    ax.set_title("Fig. 3: the four states and their transitions")
    plt.show()


draw_fig3()

# %% [markdown]
# ## The ingredients: footprints, parameters, a world
#
# The planner knows each configuration only as its rectangle $R_X$ (`Footprint`: length
# $l_X$, width $b_X$, binary code). `planner_catalogue()` builds the footprints and the
# reconfiguration envelopes from the URDF (notebook 1's catalogue: one catalogue for the
# whole course). We keep only the paper's two shapes, "T" and "d", so the planner weighs
# the one change the paper describes; the simulation offers all nine.

# %%
catalogue = planner_catalogue(names=("T", "d"))
T, D = catalogue["T"], catalogue["d"]
assert (round(T.length_m, 2), round(T.width_m, 2)) == (0.67, 1.08)
assert (round(D.length_m, 2), round(D.width_m, 2)) == (2.56, 0.32)
print(catalogue, "narrow shape:", catalogue.narrow)
sweep = catalogue.sweep("T", "d")
print(f'envelope swept by "T" -> "d": {sweep.length_m:.2f} x {sweep.width_m:.2f} m')

params = PlannerParams()
for symbol, field in PlannerParams.ALIASES.items():
    if symbol != "phi":
        print(f"{symbol:6s} {field:28s} {getattr(params, field)}")
# the values the text below quotes
assert (params.step_gain, params.step_disturbance, params.distance_factor_m,
        params.safe_distance_m) == (0.5, 0.1, 1.0, 0.1)

# %% [markdown]
# Every symbol of the paper is a field of the frozen dataclass `PlannerParams` (the paper
# gives no values; these defaults are the package's choices). `params.replace(c3=24)` or
# `PlannerParams.from_mapping({"d_s": 0.12})` accept the paper's symbols.
#
# The world is the planar reading of the paper's Fig. 9: a wall across the way with a 0.8 m
# gap on the line from start to goal. With d_s = 0.1 m on both sides only "d" fits through.

# %%
scenario = SCENARIOS["fig9"]()
world = scenario.world()
goal = np.array(scenario.goal)
print(scenario.description, "| start", scenario.start_pose, "goal", scenario.goal)
assert "gap 0.8 m" in scenario.description  # the 0.8 m of the text
# only "d" fits the gap with d_s on both sides:
assert D.width_m + 2 * params.safe_distance_m < 0.8 < T.width_m + 2 * params.safe_distance_m


# %% [markdown]
# ## One decision of Reaching The Goal, eqs. (1)-(7)
#
# The robot stands in "T" 0.65 m in front of the wall, a little off the gap's centre line.
# `world.observe` casts the planar laser (360 beams, 8 m) and returns the `Observation` a
# planner gets: pose (x, y, yaw), configuration, obstacle points p_j (N, 2), goal.

# %%
pose = (3.35, 0.21, 0.0)
obs = world.observe(pose, "T", scenario.goal)
q = obs.position
points = obs.obstacle_points
print(f"{len(points)} obstacle points p_j")
wall_x = min(float(np.min(np.asarray(poly)[:, 0])) for poly in scenario.polygons)
assert abs(wall_x - pose[0] - 0.65) < 1e-9  # 0.65 m in front of the wall
laser = ScannerLayout()  # what world.observe casts when given no layout
assert (laser.beams, laser.max_range_m) == (360, 8.0)  # the laser of the text

# %% [markdown]
# **Eqs. (2)-(3), the step length.**
# $\lambda = c_1 \min_j |q_{i-1} - p_j| + c_2 \min_j |q_{i-1} - p_j| (2\,\mathrm{rand} - 1)$:
# half the distance to the nearest point ($c_1 = 0.5$), disturbed by up to 10 % ($c_2$,
# sensor error), bounded to [min_step_m, max_step_m] and clipped to the goal distance,
# $\lambda = \min(\lambda, |x_{goal} - q_{i-1}|)$ (eq. 3). Near obstacles the robot takes
# short steps, in the open long ones (the paper's Fig. 8).
#
# **Eq. (2), the headings.** $\theta_1$ starts at the robot's heading,
# $\theta_k = \theta_{k-1} + 2\pi / c_3 + (\pi / c_4)(2\,\mathrm{rand} - 1)$.
#
# **Eq. (1), the candidates.** $x_i(k) = q_{i-1} + \Delta t\,\dot x$ with
# $\Delta t\,\dot x = (\lambda, \theta_k)$ in polar form, $k = 1..c_3$ (Fig. 4).
#
# All randomness comes from one `numpy.random.Generator`; we draw in the order the planner
# does, so a planner with the same seed makes exactly these candidates.

# %%
rng = np.random.default_rng(0)
nearest = nearest_distance(points, q)
lam = step_length(nearest, float(np.hypot(*(goal - q))), params, rng)
theta = candidate_headings(pose[2], params, rng)
print(f"min|q - p_j| = {nearest:.3f} m -> lambda = {lam:.3f} m "
      f"(c1 * min = {params.step_gain * nearest:.3f} m)")
print("theta_k (deg):", np.round(np.degrees(theta)).astype(int).tolist())

rng = np.random.default_rng(0)  # the same draws through the package's one call
cand = generate_candidates(points, q, pose[2], goal, params, rng)
print("same candidates:", np.allclose(cand.positions,
                                      q + lam * np.stack([np.cos(theta), np.sin(theta)], 1)))

# %% [markdown]
# **Eq. (4), the clearance and the abolition.** $R_X$, the rectangle of the current shape,
# is placed at every candidate, oriented along the motion (the robot may also back up, so
# the body heading is $\theta_k$ or $\theta_k + \pi$, whichever needs the smaller turn).
# $d_{Xk}(j) = |r_j - p_j|$, sorted ascending, so $d_{Xk}(1)$ is the smallest distance from
# any $p_j$ to $R_X$: `footprint_clearance` measures it as the Euclidean
# point-to-rectangle distance (`clearance_metric="euclidean"`), or along the segment
# $x_i(k) p_j$ as the paper writes it (`"ray"`). A candidate with $d_{Xk}(1) \le d_s$ is
# abolished.
#
# `motion_admissible` adds what a real robot needs on top: the turn in place and the straight
# drive to the candidate must keep clear too.

# %%
d_euclid = footprint_clearance(points, cand.positions, cand.body_headings, T)
d_ray = footprint_clearance(points, cand.positions, cand.body_headings, T, metric="ray")
clearance, admissible = motion_admissible(points, q, pose[2], cand.positions,
                                          cand.body_headings, cand.turns, T, params)
f = goal_cost(clearance, cand.positions, goal, params)  # eqs. (5)-(6)
f_masked = np.where(admissible, f, np.inf)
best = int(np.argmin(f_masked))
print(" k  theta(deg)  D_k eucl.  D_k ray  admissible    f")
for k in range(len(cand.positions)):
    print(f"{k:2d}  {np.degrees(cand.headings[k]):9.0f}  {d_euclid[k]:9.3f}  {d_ray[k]:7.3f}"
          f"  {admissible[k]!s:>10s}  {f[k]:6.3f}" + ("   <- best" if k == best else ""))

# %% [markdown]
# **Eqs. (5)-(6), the choice.** Among the m survivors, minimise
# $f = K \frac{1}{1 + D_k^2} + d_{goal}(k)$ with $D_k = d_{Xk}(1)$ and
# $d_{goal}(k) = |x_i(k) - x_{goal}|$: the distance to the goal, plus a penalty that grows as
# the clearance shrinks (K = 1 m). **Eq. (7)**, $q_i = f(x_i(k)) + (\mathrm{rand} - 1/2)$,
# adds a random offset to the chosen point; the package scales it by `perturbation_m` and
# halves it until the motion is still admissible, so the offset can never undo the safety
# check.

# %%
q_next, heading_next, d_next = perturb(points, q, pose[2], cand.positions[best], T, params, rng)
print(f"chosen x_i({best}) = {np.round(cand.positions[best], 3)}, after eq. (7) q_i = "
      f"{np.round(q_next, 3)}, clearance {d_next:.3f} m > d_s = {params.safe_distance_m} m")

fig, ax = plt.subplots(figsize=(8, 6))
draw_world(ax, scenario, xlim=(2.0, 5.0), ylim=(-1.6, 1.6))
ax.plot(*points.T, ".", ms=3, color="k", label="p_j")
draw_rect(ax, q, pose[2], T, fill=False, ec="tab:blue", lw=2)
for k, xy in enumerate(cand.positions):
    colour = "tab:green" if admissible[k] else "tab:red"
    draw_rect(ax, xy, cand.body_headings[k], T, fill=False, ec=colour, lw=0.6, alpha=0.5)
    ax.plot(*xy, "o", color=colour, ms=5)
    ax.annotate(str(k), xy, fontsize=7, xytext=(3, 3), textcoords="offset points")
draw_rect(ax, q_next, heading_next, T, facecolor="tab:green", alpha=0.25, ec="k")
ax.plot([], [], "o", color="tab:green", label="admissible candidate")
ax.plot([], [], "o", color="tab:red", label="abolished (D_k <= d_s, or turn not clear)")
ax.plot(*q_next, "*", color="tab:green", mec="k", ms=14, label="q_i (eq. 7)")
ax.legend(loc="upper left", fontsize=8)
ax.set_title(f"One decision in \"T\": lambda = {lam:.2f} m, c3 = {params.candidate_count}")
plt.show()

# %% [markdown]
# ### Try the coefficients
#
# The same decision for other values of $c_1, c_2, c_3, c_4, K, d_s$. In a running notebook with
# ipywidgets the sliders redraw it; executed headless (`AMOEBA_HEADLESS=1`, as the tests and
# `make notebooks` do) the cell draws two fixed settings instead.

# %%
def one_decision(ax, c1=0.5, c2=0.1, c3=16, c4=16.0, K=1.0, d_s=0.10, seed=0):
    """Draw the candidates of one decision at ``pose`` for the given coefficients."""
    prm = params.replace(c1=c1, c2=c2, c3=int(c3), c4=c4, K=K, d_s=d_s)
    c = generate_candidates(points, q, pose[2], goal, prm, np.random.default_rng(seed))
    clear, ok = motion_admissible(points, q, pose[2], c.positions, c.body_headings, c.turns,
                                  T, prm)
    cost = np.where(ok, goal_cost(clear, c.positions, goal, prm), np.inf)
    draw_world(ax, scenario, xlim=(2.0, 5.0), ylim=(-1.6, 1.6))
    ax.plot(*points.T, ".", ms=2, color="k")
    for k, xy in enumerate(c.positions):
        ax.plot(*xy, "o", color="tab:green" if ok[k] else "tab:red", ms=4)
    if np.isfinite(cost).any():
        k = int(np.argmin(cost))
        draw_rect(ax, c.positions[k], c.body_headings[k], T, facecolor="tab:green",
                  alpha=0.3, ec="k")
    ax.set_title(f"c1={c1} c2={c2} c3={int(c3)} c4={c4} K={K} d_s={d_s}: "
                 f"lambda={c.step_m:.2f} m, "
                 f"{int(ok.sum())}/{len(ok)} kept", fontsize=8)


try:
    import ipywidgets as widgets
except ImportError:
    widgets = None
if widgets is not None and os.environ.get("AMOEBA_HEADLESS") != "1":
    def _redraw(c1, c2, c3, c4, K, d_s):
        fig, ax = plt.subplots(figsize=(6, 5))
        one_decision(ax, c1, c2, c3, c4, K, d_s)
        plt.show()

    widgets.interact(_redraw, c1=(0.1, 1.0, 0.05), c2=(0.0, 0.5, 0.05), c3=(4, 36, 1),
                     c4=(2.0, 32.0, 1.0),
                     K=(0.0, 5.0, 0.25), d_s=(0.02, 0.3, 0.02))
else:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    one_decision(axes[0])
    one_decision(axes[1], c1=0.25, c3=8, K=3.0, d_s=0.2)
    plt.show()

# %% [markdown]
# Every candidate towards the wall is abolished: "T" placed there would come within d_s of
# the wall (a negative D_k: it would overlap it). Several of those to the sides
# keep D_k > d_s, but turning in place to face them would swing a corner of "T" within
# `turn_clearance_m` of the wall, so they are abolished too. The best survivor points away
# from the gap. Repeated, this makes the robot turn back and forth in front of the wall: the
# deadlock of notebook 6. Unless it can change shape (notebook 5).


# %%
assert not admissible[np.abs(np.degrees(cand.headings)) < 45].any()  # the claim above
assert admissible.any()  # and some survive

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** At the pose above, what step length $\lambda$ do eqs. (2)-(3) give
# without the disturbance ($c_2 = 0$), with the package's bounds `min_step_m` and
# `max_step_m`? Compute it from `points`, `q`, `goal` and `params`.

# %%
def check_step_length(answer):
    """Exercise 1: lambda at the pose above with c2 = 0, bounded, clipped by eq. (3), m."""
    if answer is None:
        print("check_step_length: not answered yet")
        return
    nearest_m = float(np.min(np.linalg.norm(points - q, axis=1)))
    lam = min(max(params.step_gain * nearest_m, params.min_step_m), params.max_step_m)
    expected = min(lam, float(np.linalg.norm(goal - q)))  # eq. (3)
    assert abs(float(answer) - expected) < 1e-6, (
        f"{answer} m: lambda = c1 * min|q - p_j| (nearest point {nearest_m:.3f} m), bounded")
    print("check_step_length: correct")


answer = None  # your answer
check_step_length(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# nearest_m = np.linalg.norm(points - q, axis=1).min()
# lam = np.clip(params.step_gain * nearest_m, params.min_step_m, params.max_step_m)
# answer = min(lam, np.linalg.norm(goal - q))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
nearest_m = np.linalg.norm(points - q, axis=1).min()
lam = np.clip(params.step_gain * nearest_m, params.min_step_m, params.max_step_m)
answer = min(lam, np.linalg.norm(goal - q))
check_step_length(answer)

# %% [markdown]
# **Exercise 2.** How many of the candidates of the decision above survive (are
# admissible), with the default coefficients? And what happens with $c_3 = 32$ (try it
# with `one_decision`)? The check takes the first number.

# %%
def check_survivors(answer):
    """Exercise 2: the number of admissible candidates of the decision above."""
    if answer is None:
        print("check_survivors: not answered yet")
        return
    assert int(answer) == int(np.count_nonzero(admissible)), (
        f"{answer}: count the candidates drawn green, the `admissible` column")
    print("check_survivors: correct")


answer = None  # your answer
check_survivors(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = int(np.count_nonzero(admissible))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = int(np.count_nonzero(admissible))
check_survivors(answer)


# %% [markdown]
# ## What to try next
#
# - Change the paper's coefficients: `params.replace(c3=8)`, `params.replace(c1=0.3)`,
#   `params.replace(K=3.0)`: how do the step lengths and the chosen candidate change?
# - Use the literal eq. (4), `params.replace(clearance_metric="ray")`, and compare the
#   columns `D_k eucl.` and `D_k ray` of the table.
# - Move the robot (`pose = (2.0, 1.5, 0.3)`) and rerun the cells: in the open the step is
#   long, next to the wall short (the paper's Fig. 8, drawn in notebook 6).
# - Next notebook: what the robot does when every candidate in "T" is abolished at the gap,
#   Accessibility to Narrow Space.
