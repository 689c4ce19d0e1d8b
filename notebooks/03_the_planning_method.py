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
# # 3. The planning method, step by step
#
# The paper's method is local and reactive: at every decision it looks at the detected
# obstacle points $p_j$ around the robot and picks the next position $q_i$. It has four
# states (the paper's **Fig. 3**, drawn below); this notebook shows each on the paper's
# figures: Fig. 4 (candidates and $R_X$), Fig. 5 (the region $A_d$), Figs. 6-7 (deadlock and
# boundary following), Fig. 8 (the adaptive step), Figs. 9 and 11 (whole runs), and the
# memory table of Table I:
#
# - **Reaching The Goal** (entered first): candidate positions, eqs. (1)-(7);
# - **Accessibility to Narrow Space**: when both sides of the current shape are blocked,
#   try another shape (eq. 8 and the reconfiguration constraint); the environmental
#   variation EV enters it, the reconfiguration end RE leaves it;
# - **Boundary Following**: on a deadlock DL (a heading reversal >= phi) follow the obstacle
#   until the robot is closer to the goal than where it deadlocked (D_rG < D_block);
# - **Reconfiguration Memory**: remember where the robot reconfigured, and go back there
#   after a deadlock nearby.
#
# This notebook takes the `planner` package (pure numpy, no physics) apart on one
# observation, then runs whole episodes in its kinematic planar world. Lengths are metres,
# angles radians unless a name says `_deg`.

# %%
import math
import os

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyBboxPatch, Polygon

from amoeba_bullet.simulation import planner_catalogue
from planner import Footprint, PlannerParams, make_planner
from planner.boundary_following import DeadlockDetector, tracking_distance
from planner.geometry import (
    footprint_clearance,
    rectangle_corners,
    side_clearances,
)
from planner.narrow_space import gap_probes, narrow_space_options, region_size
from planner.planar_world import run_episode
from planner.reaching_goal import (
    append_candidates,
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


def draw_world(ax, scenario, xlim=None, ylim=None):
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
    ax.add_patch(Polygon(rectangle_corners(xy, heading, footprint), closed=True, **kw))


# %% [markdown]
# ## A. Reaching The Goal, eqs. (1)-(7), on one observation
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
# The same decision for other values of $c_1, c_3, c_4, K, d_s$. In a running notebook with
# ipywidgets the sliders redraw it; executed headless (`AMOEBA_HEADLESS=1`, as the tests and
# `make notebooks` do) the cell draws two fixed settings instead.

# %%
def one_decision(ax, c1=0.5, c3=16, c4=16.0, K=1.0, d_s=0.10, seed=0):
    """Draw the candidates of one decision at ``pose`` for the given coefficients."""
    prm = params.replace(c1=c1, c3=int(c3), c4=c4, K=K, d_s=d_s)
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
    ax.set_title(f"c1={c1} c3={int(c3)} c4={c4} K={K} d_s={d_s}: lambda={c.step_m:.2f} m, "
                 f"{int(ok.sum())}/{len(ok)} kept", fontsize=8)


try:
    import ipywidgets as widgets
except ImportError:
    widgets = None
if widgets is not None and os.environ.get("AMOEBA_HEADLESS") != "1":
    def _redraw(c1, c3, c4, K, d_s):
        fig, ax = plt.subplots(figsize=(6, 5))
        one_decision(ax, c1, c3, c4, K, d_s)
        plt.show()

    widgets.interact(_redraw, c1=(0.1, 1.0, 0.05), c3=(4, 36, 1), c4=(2.0, 32.0, 1.0),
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
# deadlock of section C. Unless it can change shape.

# %% [markdown]
# ## B. Accessibility to Narrow Space, eq. (8)
#
# For a candidate abolished in the current shape X **because both sides are blocked**
# ($d_{XLk}(1) < d_s$ and $d_{XRk}(1) < d_s$; the package adds `narrow_side_margin_m` =
# 0.1 m to $d_s$ here), the desired shape Y is tried (the paper's Fig. 5): it passes when
# $d_{YLk}(1) + d_{YRk}(1) \ge d_s$ and no obstacle point lies in the region $A_d$ ahead of
# the candidate, of size
#
# $$l_A \ge l_d + d_s, \qquad b_A \ge b_d \qquad (8)$$
#
# The candidate is then kept with $D_k = \frac{1}{2}(d_{YLk}(1) + d_{YRk}(1))$, and if it
# wins eq. (5) the robot reconfigures at $q_{i-1}$. With nine shapes the package tries
# them in preference order (travelling first, then the widest) and takes the first that
# passes; it also requires each side > d_s and the whole motion to be clear: the turn, the
# drive, and the reconfiguration at $q_{i-1}$, where the sweep envelope of the change
# (`catalogue.sweep("T", "d")`, from the URDF: the end modules swing out while the arms
# turn, so it is wider than both shapes) must keep $d_s$.
#
# That last check matters here. The step lambda is about half the distance to the nearest
# point, so an eq. (1) candidate reaches the gap's mouth, where "T" is blocked on both
# sides, only from close to the wall; there the envelope at q_{i-1} would reach into the
# wall (from 0.55 m before the wall, the candidate straight into the gap fits "d" and is
# dropped for that alone). So the package also tests *gap probes* (`gap_probes`): one more
# candidate just inside each gap ahead that the narrow shape fits and the wide one does
# not. From a point on the gap's centre line, 1.5 m before the wall:

# %%
pose_b = (2.5, 0.0, 0.0)
obs_b = world.observe(pose_b, "T", scenario.goal)
q_b, pts_b = obs_b.position, obs_b.obstacle_points
cand_b = generate_candidates(pts_b, q_b, pose_b[2], goal, params, np.random.default_rng(3))
n_eq1 = len(cand_b.positions)
probes = gap_probes(pts_b, q_b, goal, T, D, params, range_m=params.max_step_m + 1.0)
cand_b = append_candidates(cand_b, probes, pose_b[2])  # reached straight from q
clear_b, ok_b = motion_admissible(pts_b, q_b, pose_b[2], cand_b.positions,
                                  cand_b.body_headings, cand_b.turns, T, params)
left, right = side_clearances(pts_b, cand_b.positions, cand_b.body_headings, T)
names, d_y = narrow_space_options(pts_b, q_b, pose_b[2], cand_b, T, ok_b, catalogue,
                                  catalogue.preference_order(exclude="T"), params)
kept_b = ok_b | (names != "")
f_b = goal_cost(np.where(names != "", d_y, clear_b), cand_b.positions, goal, params)
best_b = int(np.argmin(np.where(kept_b, f_b, np.inf)))
l_a, b_a = region_size(D, params)
print(f"lambda = {cand_b.step_m:.2f} m; {len(probes)} gap probe(s) after the {n_eq1} "
      f"eq. (1) candidates")
print(f"A_d for \"d\": l_A = {l_a:.2f} m, b_A = {b_a:.2f} m (eq. 8)")
print(" k  theta(deg)  in T: ok   d_XL   d_XR  ->  shape Y   D_k      f")
for k in range(len(cand_b.positions)):
    y_text = f"{names[k]:>3s}  {d_y[k]:.3f}" if names[k] else " " * 10
    f_text = f"  {f_b[k]:6.3f}" if kept_b[k] else ""
    print(f"{k:2d}  {np.degrees(cand_b.headings[k]):9.0f}  {ok_b[k]!s:>8s}  {left[k]:5.2f}"
          f"  {right[k]:5.2f}  ->  {y_text}{f_text}"
          + ("   probe" if k >= n_eq1 else "") + ("   <- best" if k == best_b else ""))

# %%
fig, ax = plt.subplots(figsize=(9, 6))
draw_world(ax, scenario, xlim=(1.0, 7.0), ylim=(-1.8, 1.8))
ax.plot(*pts_b.T, ".", ms=3, color="k")
draw_rect(ax, q_b, pose_b[2], T, fill=False, ec="tab:blue", lw=2)
for k, xy in enumerate(cand_b.positions):
    colour = "tab:green" if ok_b[k] else ("tab:orange" if names[k] else "tab:red")
    ax.plot(*xy, "s" if k >= n_eq1 else "o", color=colour, mec="k", ms=7)
    if names[k]:
        h = cand_b.body_headings[k]
        draw_rect(ax, xy, h, D, facecolor="tab:orange", alpha=0.3, ec="tab:orange")
        region = Footprint("A_d", "0", l_a, b_a, offset_m=(l_a / 2, 0.0))
        draw_rect(ax, xy, cand_b.headings[k], region, fill=False, ec="purple", ls="--")
        draw_rect(ax, q_b, h, catalogue.sweep("T", names[k]), fill=False, ec="0.4", ls=":")
ax.plot([], [], "o", color="tab:green", mec="k", label="admissible in T")
ax.plot([], [], "o", color="tab:orange", mec="k", label="kept in d (reconfigure)")
ax.plot([], [], "o", color="tab:red", mec="k", label="abolished")
ax.plot([], [], "s", color="0.7", mec="k", label="gap probe")
ax.plot([], [], "--", color="purple", label="region A_d")
ax.plot([], [], ":", color="0.4", label="T -> d envelope at q_{i-1}")
ax.legend(loc="upper left", fontsize=8)
ax.set_title("Accessibility to Narrow Space at the gap")
plt.show()

# %% [markdown]
# ### Try the gap width
#
# The whole Fig. 9 run for another gap width: below about 0.8 m only "d" passes, from
# about 1.6 m "T" passes too and no reconfiguration is needed (a slider in a running
# notebook; two fixed widths headless).

# %%
def gap_run(ax, gap_width_m=0.8, seed=0):
    """Run shape-shifting through Fig. 9 with the given gap width and draw the path."""
    world_g = SCENARIOS["fig9"](gap_width_m=gap_width_m)
    rec = run_episode(world_g.world(), make_planner("shape-shifting", catalogue, params, seed),
                      world_g.start_pose, world_g.goal, max_decisions=200)
    draw_world(ax, world_g, xlim=(-1.0, 10.0), ylim=(-3.0, 3.0))
    ax.plot(*rec.path.T, lw=2, color="tab:blue")
    ax.set_title(f"gap {gap_width_m:.2f} m: {rec.status}, {rec.reconfiguration_count} "
                 f"reconfiguration(s), {rec.path_length_m:.1f} m", fontsize=9)
    return rec


if widgets is not None and os.environ.get("AMOEBA_HEADLESS") != "1":
    def _redraw_gap(gap_width_m):
        fig, ax = plt.subplots(figsize=(7, 3.2))
        gap_run(ax, gap_width_m)
        plt.show()

    widgets.interact(_redraw_gap, gap_width_m=(0.5, 2.0, 0.05))
else:
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.4))
    narrow_rec, wide_rec = gap_run(axes[0], 0.8), gap_run(axes[1], 1.8)
    plt.show()
    assert narrow_rec.reconfiguration_count >= 1 and wide_rec.reconfiguration_count == 0

# %%
assert not admissible[np.abs(np.degrees(cand.headings)) < 45].any()  # section A's claim
assert n_eq1 == 16 and ok_b[:n_eq1].all()  # section B's: the eq. (1) candidates pass in "T",
assert (names[n_eq1:] == "d").any() and not ok_b[n_eq1:].any()  # a probe only in "d"

# %% [markdown]
# The 16 eq. (1) candidates stay in the open and are admissible in "T". The probe just
# inside the gap is blocked on both sides for "T" (negative d_XL, d_XR) but passes for "d"
# (orange): an environmental variation. It also has the lowest f, so the robot changes into
# "d" where it stands (the dotted envelope keeps d_s from the wall) and drives into the gap,
# as the shape-shifting robot of the Fig. 9 run below does. It changes back ("RE") as soon
# as "T" placed at the current pose has a clearance >= d_s + `change_back_margin_m`: our
# reading of the garbled change-back condition "d_YL >= d_s and d_YR >= b_d" (room on both
# sides for the wider shape).
#
# ## C. Boundary Following
#
# A deadlock shows as the direction of motion reversing again and again. The package counts
# a *reversal* when the heading change between successive moves is |delta alpha_i| >= phi
# (phi = 100 deg, the paper's value), and declares a deadlock DL at `deadlock_reversals`
# reversals within `deadlock_window` moves (default: one, the paper's literal test):

# %%
detector = DeadlockDetector(params)
for change_deg in (10.0, -35.0, 60.0, 120.0):
    print(f"delta alpha = {change_deg:6.1f} deg -> deadlock: "
          f"{detector.push(math.radians(change_deg))}")

# %% [markdown]
# On DL the planner records D_block = |q_{i-1} - G|, limits the heading change to
# [-phi, phi], and among those candidates takes the one whose clearance d_ro(i)(k) is
# closest to the tracking distance d_fo (ties: the smaller turn). d_fo keeps the last
# clearance while it lies within D_fo +- xi, else resets to D_fo; the constraint
# D_fo - xi >= d_s is checked by `PlannerParams`. Which side to follow the paper leaves
# open; `follow_side="auto"` goes round on the side of the free direction nearest the goal.

# %%
for previous in (0.35, 0.55, math.inf):
    print(f"d_ro(i-1) = {previous} m -> d_fo = {tracking_distance(previous, params)} m")
try:
    PlannerParams(tracking_distance_m=0.15, tracking_tolerance_m=0.1)
except ValueError as exc:
    print("rejected:", exc)

# %% [markdown]
# ## Whole episodes: shape-shifting against fixed shape (Fig. 9)
#
# `make_planner(name, catalogue, params, seed)` builds the planner; `run_episode(world,
# planner, start, goal)` loops observe -> decide -> step in the planar world (reconfigure in
# place, turn in place, drive straight; a collision stops the run) and returns an
# `EpisodeRecord` with the path, the state of every decision, the transitions and the memory.
# "fixed" is the same method locked to "T", the paper's Fig. 9(a) robot.

# %%
STATE_COLOURS = {"reaching_goal": "tab:blue", "narrow_space": "tab:green",
                 "boundary_following": "tab:red", "reconfiguration_memory": "tab:purple"}


def run(name, scenario, seed=0, max_decisions=400):
    planner = make_planner(name, catalogue, params, seed=seed)
    record = run_episode(scenario.world(), planner, scenario.start_pose, scenario.goal,
                         max_decisions=max_decisions)
    return planner, record


def draw_path(ax, record):
    for i, state in enumerate(record.states):
        ax.plot(record.path[i:i + 2, 0], record.path[i:i + 2, 1], color=STATE_COLOURS[state],
                lw=2.2)
    changes = [i for i in range(1, len(record.configurations))
               if record.configurations[i] != record.configurations[i - 1]]
    for i in changes:
        ax.plot(*record.path[i - 1], "D", color="orange", mec="k", ms=7)
        ax.annotate(f"{record.configurations[i - 1]}->{record.configurations[i]}",
                    record.path[i - 1], fontsize=8, xytext=(4, -12), textcoords="offset points")
    for t in record.transitions:
        if t.reason in ("DL", "memory_return"):
            ax.plot(*t.position, "X", color="red", mec="k", ms=10)


def legend(ax):
    for state, colour in STATE_COLOURS.items():
        ax.plot([], [], color=colour, lw=2.2, label=state.replace("_", " "))
    ax.plot([], [], "D", color="orange", mec="k", label="reconfiguration")
    ax.plot([], [], "X", color="red", mec="k", label="deadlock")
    ax.legend(loc="lower left", fontsize=7)

# %%
runs = {name: run(name, scenario) for name in ("shape-shifting", "fixed")}
fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
for ax, (name, (_, record)) in zip(axes, runs.items(), strict=True):
    draw_world(ax, scenario)
    draw_path(ax, record)
    ax.set_title(f"{name}: {record.status}, {record.path_length_m:.1f} m, "
                 f"{record.decisions} decisions")
    print(f"{name:15s} {record.status}, path {record.path_length_m:.1f} m, "
          f"{record.reconfiguration_count} reconfigurations, {record.deadlock_count} deadlocks, "
          f"{record.boundary_following_decisions} boundary-following decisions, "
          f"min clearance {record.min_true_clearance_m:.3f} m")
    for t in record.transitions:
        print(f"    decision {t.decision_index:3d}: {t.from_state.value} -> {t.to_state.value}"
              f" ({t.reason}) at ({t.position[0]:.2f}, {t.position[1]:.2f})")
legend(axes[0])
_, fixed_record = runs["fixed"]
dl = next(t for t in fixed_record.transitions if t.reason == "DL")
d_block = math.dist(dl.position, scenario.goal)
axes[1].add_patch(Circle(scenario.goal, d_block, fill=False, ls=":", ec="tab:red"))
axes[1].text(scenario.goal[0], scenario.goal[1] + d_block + 0.2, "D_block", color="tab:red",
             ha="center")
plt.show()

# %% [markdown]
# ### Figs. 6-8 in numbers: reversals, the tracking distance, the adaptive step
#
# The fixed robot's run, decision by decision: the heading change $\Delta\alpha_i$ against
# $\varphi$ (a reversal beyond it is the deadlock of Figs. 6 and 7(a)); while it follows
# the boundary, its clearance $d_{ro}$ against the band $D_{fo} \pm \xi$ it tries to keep
# (Fig. 7(b)). And for the shape-shifting run, each step's length against the distance to
# the nearest point, $\min_j |q_{i-1} - p_j|$: the step adapts to the obstacles, the
# paper's Fig. 8 ($\lambda \approx c_1 \min_j |q_{i-1} - p_j|$, between the bounds).

# %%
def along_the_run(scenario, record):
    """Per decision: change of the motion direction (deg; the robot may drive backwards, so
    not of the body heading), clearance of R_X (m), nearest point (m), step (m)."""
    world_r = scenario.world()
    moves = np.diff(record.path, axis=0)
    direction = np.arctan2(moves[:, 1], moves[:, 0])
    turn, clear, near, step = [0.0], [], [], []
    for i in range(len(record.path) - 1):
        xy, cfg = record.path[i], record.configurations[i]
        pts = world_r.observe((*xy, record.headings[i]), cfg, scenario.goal).obstacle_points
        fp = catalogue[cfg]
        clear.append(float(footprint_clearance(pts, xy[None], record.headings[i:i + 1], fp)[0]))
        near.append(float(np.min(np.hypot(*(pts - xy).T))) if len(pts) else np.inf)
        step.append(float(np.hypot(*(record.path[i + 1] - xy))))
        if i > 0:
            turn.append(math.degrees(math.remainder(direction[i] - direction[i - 1],
                                                    2 * math.pi)))
    return np.array(turn), np.array(clear), np.array(near), np.array(step)

# %%
turn_f, clear_f, _, _ = along_the_run(scenario, fixed_record)
_, _, near_s, step_s = along_the_run(scenario, runs["shape-shifting"][1])
bf = np.array([s == "boundary_following" for s in fixed_record.states[:len(clear_f)]])
fig, axes = plt.subplots(1, 3, figsize=(14, 3.6))
axes[0].plot(np.abs(turn_f), ".-")
axes[0].axhline(params.deadlock_angle_deg, color="tab:red", ls="--", label="$\\varphi$")
axes[0].set_xlabel("decision")
axes[0].set_ylabel("$|\\Delta\\alpha_i|$ (deg)")
axes[0].set_title("fixed: direction changes (Figs. 6, 7(a))")
axes[0].legend()
idx = np.arange(len(clear_f))
axes[1].plot(idx[bf], clear_f[bf], "o", color="tab:red", ms=4, label="boundary following")
axes[1].plot(idx[~bf], clear_f[~bf], "o", color="tab:blue", ms=3, label="other states")
d_fo, xi = params.tracking_distance_m, params.tracking_tolerance_m
axes[1].axhspan(d_fo - xi, d_fo + xi, color="tab:red", alpha=0.15, label="$D_{fo} \\pm \\xi$")
axes[1].axhline(params.safe_distance_m, color="k", ls=":", label="$d_s$")
axes[1].set_xlabel("decision")
axes[1].set_ylabel("clearance $d_{ro}$ (m)")
axes[1].set_title("fixed: tracking distance (Fig. 7(b))")
axes[1].legend(fontsize=7)
axes[2].plot(near_s, step_s, "o", ms=4)
x = np.linspace(0, np.nanmax(near_s[np.isfinite(near_s)]), 50)
axes[2].plot(x, np.clip(params.step_gain * x, params.min_step_m, params.max_step_m), "k--",
             label="$c_1 \\min_j |q - p_j|$, bounded")
axes[2].set_xlabel("nearest point $\\min_j |q_{i-1} - p_j|$ (m)")
axes[2].set_ylabel("step (m)")
axes[2].set_title("shape-shifting: the adaptive step (Fig. 8)")
axes[2].legend(fontsize=7)
fig.tight_layout()
plt.show()
print(f"{int(np.sum(np.abs(turn_f) >= params.deadlock_angle_deg))} heading change(s) "
      f">= phi; {bf.sum()} boundary-following decisions, median clearance "
      f"{np.median(clear_f[bf]):.2f} m")

# %%
shifting_record = runs["shape-shifting"][1]
assert shifting_record.deadlock_count == 0 and shifting_record.reconfiguration_count >= 1
assert fixed_record.deadlock_count >= 1
assert fixed_record.path_length_m > shifting_record.path_length_m

# %% [markdown]
# The shape-shifting robot never deadlocks: 1.5 m before the wall the gap probe passes in
# "d" (EV), as in section B; it reconfigures, passes the gap and changes back (RE) once the
# wall is behind it. The fixed robot deadlocks in front of the wall (X) and follows it (red)
# round its lower end, until it is inside the dotted circle of radius D_block around the
# goal, where D_rG < D_block ends the boundary following: its path is much longer, as in
# the paper's Fig. 9.
#
# ## D. Reconfiguration Memory (Fig. 11)
#
# Each reconfiguration into a narrow-space shape stores a row m_ei = (P_mi, C_mi, eta_mi):
# where, into which shape (its binary code), and whether returning there helped. Rule 1: on a
# deadlock within l (5 m) of P_mi, P_mi becomes the temporary target; within delta of it the
# goal switches back to G and eta_mi = 1. Rule 2: with eta_mi = 1, the robot does not
# reconfigure there again but takes another path.
#
# The Fig. 11 scenario: the gap opens into a closed pocket. With the memory, a robot that
# went in and deadlocked can return to $P_{m1}$ and go round the wall; without it, it keeps
# following the pocket's walls. Rule 1 fires only in some runs (a randomised method), so
# we take the first seed whose run returns to the memory.

# %%
fig11 = SCENARIOS["fig11"]()
memory_seed = next((seed for seed in range(12)
                    if run("shape-shifting", fig11, seed, 200)[1].memory_returns > 0), 0)
print("seed", memory_seed)
memory_runs = {name: run(name, fig11, seed=memory_seed)
               for name in ("shape-shifting", "shape-shifting-no-memory")}
planner_m, record_m = memory_runs["shape-shifting"]
for t in record_m.transitions:
    print(f"decision {t.decision_index:3d}: {t.from_state.value} -> {t.to_state.value}"
          f" ({t.reason}) at ({t.position[0]:.2f}, {t.position[1]:.2f})")
print("Reconfiguration Memory table:")
for row in planner_m.memory.as_rows():
    print(f"  P_mi = ({row['P_mi'][0]:.2f}, {row['P_mi'][1]:.2f})  C_mi = {row['C_mi']} "
          f"({row['configuration']})  eta_mi = {row['eta_mi']}  stored at decision "
          f"{row['decision']}")
for name, (_, record) in memory_runs.items():
    print(f"{name:25s} {record.status}, path {record.path_length_m:.1f} m, "
          f"{record.memory_returns} memory returns, "
          f"{record.boundary_following_decisions} boundary-following decisions")

fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
for ax, (name, (planner, record)) in zip(axes, memory_runs.items(), strict=True):
    draw_world(ax, fig11)
    draw_path(ax, record)
    for row in planner.memory.as_rows():
        ax.plot(*row["P_mi"], "s", ms=11, mfc="none", mec="purple", mew=2)
        ax.add_patch(Circle(row["P_mi"], params.memory_radius_m, fill=False, ls=":",
                            ec="purple"))
    ax.set_title(f"{name}: {record.status}, {record.path_length_m:.1f} m")
legend(axes[0])
plt.show()

# %% [markdown]
# The purple square marks each $P_{mi}$, where the robot changed into "d"; the dotted
# circle is the radius $l$. The table above is the paper's Table I filling up: one row per
# reconfiguration, $\eta_{mi} = 1$ once the robot came back. A deadlock (in "T": a reversal
# while squeezing through in "d" is no dead end) within $l$ of a $P_{mi}$ makes it the
# temporary target (purple, `memory_return`, rule 1); arrived there, $\eta_{mi} = 1$ and the
# robot may not reconfigure there again (rule 2), so it follows the wall round. Without the
# memory (right) nothing stops it from going back into the pocket.
#
# One seed shows one run. Over seeds (notebook 4 does this with the full simulation and
# `batch`):

# %%
seed_means = {}
for name in ("shape-shifting", "shape-shifting-no-memory", "fixed"):
    rows = [run(name, fig11, seed=seed, max_decisions=300)[1] for seed in range(4)]
    reached = [r for r in rows if r.status == "reached"]
    lengths = [r.path_length_m for r in reached]
    mean = f"{np.mean(lengths):.1f} m" if lengths else "n/a"
    print(f"fig11 {name:25s} reached {len(reached)}/4, mean path {mean}")
    seed_means[name] = np.mean(lengths) if lengths else np.inf
assert seed_means["fixed"] <= min(seed_means.values())

# %% [markdown]
# On this scenario a fixed "T" robot is never tempted into the pocket and goes straight
# round the wall, so its path is the shortest (checked below): the memory does not make the
# shape-shifting robot better than a fixed one here; at best it limits the cost of a
# reconfiguration that led into a dead end. On Fig. 9 (above) the reconfiguration itself
# shortens the path.

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** At the pose of section A, what step length $\lambda$ do eqs. (2)-(3) give
# without the disturbance ($c_2 = 0$), with the package's bounds `min_step_m` and
# `max_step_m`? Compute it from `points`, `q`, `goal` and `params`.

# %%
def check_step_length(answer):
    """Exercise 1: lambda at section A's pose with c2 = 0, bounded, clipped by eq. (3), m."""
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
# **Exercise 2.** How many of section A's candidates survive (are admissible), with the
# default coefficients? And what happens with $c_3 = 32$ (try it with `one_decision`)?
# The check takes the first number.

# %%
def check_survivors(answer):
    """Exercise 2: the number of admissible candidates of section A's decision."""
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
# **Exercise 3.** Eq. (8) gives lower bounds for the region $A_d$. What are the smallest
# $(l_A, b_A)$ it allows for "d", with the default $d_s$? Give a pair, in metres.

# %%
def check_region(answer):
    """Exercise 3: the smallest (l_A, b_A) of eq. (8) for "d", m."""
    if answer is None:
        print("check_region: not answered yet")
        return
    l_a, b_a = (float(v) for v in answer)
    expected = (D.length_m + params.safe_distance_m, D.width_m)  # eq. (8)
    assert np.allclose((l_a, b_a), expected), (
        f"({l_a}, {b_a}): eq. (8) says l_A >= l_d + d_s and b_A >= b_d")
    print("check_region: correct")


answer = None  # your answer
check_region(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = (D.length_m + params.safe_distance_m, D.width_m)
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = (D.length_m + params.safe_distance_m, D.width_m)
check_region(answer)

# %% [markdown]
# ## What to try next
#
# - Run the Fig. 10 scenario (`SCENARIOS["fig10"]()`): a U trap, then a room whose only door
#   fits "d". Which planners reach the goal, over several seeds?
# - Change the paper's coefficients: `params.replace(c3=8)`, `params.replace(c1=0.3)`,
#   `params.replace(K=3.0)`: how do the step lengths and the paths change?
# - Use the literal eq. (4), `params.replace(clearance_metric="ray")`, and compare.
# - Widen the gap (`SCENARIOS["fig9"](gap_width_m=1.6)`): "T" fits, and no reconfiguration
#   happens. At 1.4 m "T" fits too, but both its sides come within d_s +
#   `narrow_side_margin_m`, and most runs still change into "d".
# - Plot `record.goal_distance` against the decision index: the paper's Fig. 10(b).
# - Compare with the baselines `make_planner("bug2", ...)` and `make_planner("apf", ...)`.
# - Next notebook: the same planner in the PyBullet simulation loop.
