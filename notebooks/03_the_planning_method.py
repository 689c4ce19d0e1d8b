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
# obstacle points p_j around the robot and picks the next position q_i. It has four states
# (the paper's Fig. 3):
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

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Polygon

from planner import Footprint, FootprintCatalogue, PlannerParams, make_planner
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
# ## The ingredients: footprints, parameters, a world
#
# The planner knows each configuration only as its rectangle R_X (`Footprint`: length,
# width, binary code). We use the two shapes of the paper with the sizes the robot model of
# notebook 1 gives them ("T" 0.67 x 1.08 m, "d" 2.56 x 0.32 m);
# `amoeba_bullet.simulation.planner_catalogue()` builds all nine from the URDF.

# %%
catalogue = FootprintCatalogue([Footprint("T", "00", 0.67, 1.08),
                                Footprint("d", "01", 2.56, 0.32)], travelling="T")
T, D = catalogue["T"], catalogue["d"]
print(catalogue, "narrow shape:", catalogue.narrow)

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
# **Eqs. (2)-(3), the step length.** lambda = c1 min|q - p_j| + c2 min|q - p_j| (2 rand - 1):
# half the distance to the nearest point, disturbed by up to 10 % (sensor error), bounded
# to [min_step_m, max_step_m] and clipped to the goal distance (eq. 3). Near obstacles the
# robot takes short steps, in the open long ones.
#
# **Eq. (2), the headings.** theta_1 starts at the robot's heading, each next theta_k is
# 2 pi / c3 further, each disturbed by up to pi / c4.
#
# **Eq. (1), the candidates.** x_i(k) = q_{i-1} + (lambda, theta_k) in polar form.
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
# **Eq. (4), the clearance and the abolition.** R_X, the rectangle of the current shape, is
# placed at every candidate, oriented along the motion (the robot may also back up, so the
# body heading is theta_k or theta_k + pi, whichever needs the smaller turn). d_Xk(1) is the
# smallest distance from any p_j to R_X: `footprint_clearance` measures it as the Euclidean
# point-to-rectangle distance (`clearance_metric="euclidean"`), or along the segment
# x_i(k) p_j as the paper writes it (`"ray"`). A candidate with d_Xk(1) <= d_s is abolished.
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
# f = K / (1 + D_k^2) + d_goal(k): the distance to the goal, plus a penalty that grows as the
# clearance shrinks (K = 1 m). **Eq. (7)** adds a random offset (rand - 1/2) to the chosen
# point; the package scales it by `perturbation_m` and halves it until the motion is still
# admissible, so the offset can never undo the safety check.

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
# Every candidate towards the wall is abolished: "T" placed there would come within d_s of
# the wall (a negative D_k: it would overlap it). Most of those to the sides (4-6, 11-13)
# keep D_k > d_s, but turning in place to face them would swing a corner of "T" within
# `turn_clearance_m` of the wall, so they are abolished too. The best survivor points away
# from the gap. Repeated, this makes the robot turn back and forth in front of the wall: the
# deadlock of section C. Unless it can change shape.
#
# ## B. Accessibility to Narrow Space, eq. (8)
#
# For a candidate abolished in the current shape X **because both sides are blocked**
# (d_XLk(1) < d_s and d_XRk(1) < d_s; the package adds `narrow_side_margin_m` = 0.1 m to
# d_s here), the desired shape Y is tried: it passes when d_YLk(1) + d_YRk(1) >= d_s and no
# obstacle point lies in the region A_d ahead of the candidate, of size l_A >= l_d + d_s by
# b_A >= b_d (eq. 8). The candidate is then kept with D_k = (d_YLk(1) + d_YRk(1)) / 2, and
# if it wins eq. (5) the robot reconfigures at q_{i-1}. With nine shapes the package tries
# them in preference order (travelling first, then the widest) and takes the first that
# passes; it also requires each side > d_s and the whole motion to be clear: the turn, the
# drive, and the reconfiguration at q_{i-1}, where the sweep envelope of the change
# (`catalogue.sweep("T", "d")`: here the smallest rectangle holding both shapes,
# 2.56 x 1.08 m) must keep d_s.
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
# The Fig. 11 scenario: the gap opens into a closed pocket. With the memory, the robot that
# went in and deadlocked returns to P_m1 and goes round the wall; without it, it keeps
# following the pocket's walls.

# %%
fig11 = SCENARIOS["fig11"]()
memory_runs = {name: run(name, fig11, seed=3)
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
# The purple square is P_m1, where the robot changed into "d"; the dotted circle is the radius
# l. With the memory (left), the robot deadlocks in the pocket twice while still in "d"
# (rule 1 waits for the travelling shape: a reversal while squeezing through is no dead end)
# and follows the boundary; back in "T", its next deadlock, within l of P_m1, sends it back
# there (purple, `memory_return`). It sets eta_1 = 1 and, not allowed to reconfigure there
# again, follows the wall round to the goal. Without the memory (right) it goes on following
# the pocket's walls and runs out of decisions: the unnecessary boundary following the
# memory removes.
#
# One seed shows one run. Over seeds (notebook 4 does this with the full simulation):

# %%
for name in ("shape-shifting", "shape-shifting-no-memory", "fixed"):
    rows = [run(name, fig11, seed=seed, max_decisions=300)[1] for seed in range(4)]
    reached = [r for r in rows if r.status == "reached"]
    lengths = [r.path_length_m for r in reached]
    mean = f"{np.mean(lengths):.1f} m" if lengths else "n/a"
    print(f"fig11 {name:25s} reached {len(reached)}/4, mean path {mean}")

# %% [markdown]
# On this scenario a fixed "T" robot is never tempted into the pocket and goes straight
# round the wall, so its path is the shortest: the memory does not make the shape-shifting
# robot better than a fixed one here; it limits the cost of a reconfiguration that led into
# a dead end. On Fig. 9 (above) the reconfiguration itself shortens the path.
#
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
