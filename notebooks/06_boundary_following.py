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
# # 6. Boundary Following: deadlock at $\varphi$, $d_{ro}$ and $d_{fo}$ (Figs. 6-7)
#
# A robot that cannot pass (a fixed "T" in front of the Fig. 9 wall, notebook 4) turns back
# and forth: the paper's **Fig. 6**, where "the direction changes times without number".
# The third state of Fig. 3 detects this deadlock DL and follows the obstacle's boundary
# (**Fig. 7**) until the robot is closer to the goal than where it deadlocked. With
# $\alpha_i$ the direction of the move $q_{i-1} \to q_i$:
#
# $$|\Delta\alpha_i| = |\alpha_i - \alpha_{i-1}| \ge \varphi \;\Rightarrow\; \text{DL},
# \qquad D_{block} = |q_{i-1} - G|$$
#
# While following, the heading change is limited to $[-\varphi, \varphi]$ and, among the
# candidates, the one whose clearance $d_{ro}(i)(k)$ is closest to the tracking distance
# $d_{fo}$ wins:
#
# $$d_{fo}(i) = \begin{cases} d_{ro}(i-1) & \text{if } |d_{ro}(i-1) - D_{fo}| \le \xi \\
# D_{fo} & \text{otherwise} \end{cases}, \qquad D_{fo} - \xi \ge d_s$$
#
# and the state ends when $D_{rG} < D_{block}$ (the point B of the paper's Fig. 9). This
# notebook teaches the deadlock detector and the tracking distance of the `planner`
# package, then runs Fig. 9 with the shape-shifting and the fixed robot and draws the
# deadlock, $D_{block}$, the followed boundary, the heading changes against $\varphi$, the
# clearance against $D_{fo} \pm \xi$ and the adaptive step of **Fig. 8**.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from course_figures import draw_path, draw_rect, draw_world, run, state_legend
from matplotlib.patches import Circle

from amoeba_bullet import figures
from amoeba_bullet.commands.demo_cmd import DEMO_BUILDING
from amoeba_bullet.scene import generate_building
from amoeba_bullet.simulation import Simulation, planner_catalogue
from planner import PlannerParams
from planner.boundary_following import DeadlockDetector, select_following, tracking_distance
from planner.geometry import footprint_clearance
from planner.reaching_goal import generate_candidates, motion_admissible
from planner.scenarios import SCENARIOS

catalogue = planner_catalogue(names=("T", "d"))  # the URDF's shapes, as in notebooks 1-5
T = catalogue["T"]
params = PlannerParams()
scenario = SCENARIOS["fig9"]()
print(f"phi = {params.deadlock_angle_deg} deg, D_fo = {params.tracking_distance_m} m, "
      f"xi = {params.tracking_tolerance_m} m, d_s = {params.safe_distance_m} m")

# %% [markdown]
# ## 1. The deadlock and the tracking distance
#
# A deadlock shows as the direction of motion reversing again and again. The package counts
# a *reversal* when the heading change between successive moves is
# $|\Delta\alpha_i| \ge \varphi$ ($\varphi$ = 100 deg, the paper's value; printed above),
# and declares a deadlock DL at `deadlock_reversals` reversals within `deadlock_window`
# moves (default: one, the paper's literal test):

# %%
assert params.deadlock_angle_deg == 100.0  # the paper's phi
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
# ## 2. Fig. 9: shape-shifting against the fixed shape
#
# `make_planner(name, catalogue, params, seed)` builds the planner; `run_episode(world,
# planner, start, goal)` loops observe -> decide -> step in the planar world (reconfigure in
# place, turn in place, drive straight; a collision stops the run) and returns an
# `EpisodeRecord` with the path, the state of every decision, the transitions and the memory.
# "fixed" is the same method locked to "T", the paper's Fig. 9(a) robot. The helpers
# `run` and `draw_path` (in `course_figures.py` next to the notebooks) wrap these two calls
# and draw the path coloured by state.

# %%
runs = {name: run(name, scenario, catalogue, params) for name in ("shape-shifting", "fixed")}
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
state_legend(axes[0])
_, fixed_record = runs["fixed"]
dl = next(t for t in fixed_record.transitions if t.reason == "DL")
d_block = math.dist(dl.position, scenario.goal)
axes[1].add_patch(Circle(scenario.goal, d_block, fill=False, ls=":", ec="tab:red"))
axes[1].text(scenario.goal[0], scenario.goal[1] + d_block + 0.2, "$D_{block}$",
             color="tab:red", ha="center")
axes[1].annotate("A", dl.position, xytext=(-14, 6), textcoords="offset points", fontsize=12)
leave = next((t for t in fixed_record.transitions if t.reason == "D_rG<D_block"), None)
if leave is not None:  # where D_rG < D_block ended the boundary following
    axes[1].annotate("B", leave.position, xytext=(6, 6), textcoords="offset points",
                     fontsize=12)
plt.show()

# %% [markdown]
# ### Fig. 7(b): one decision of Boundary Following
#
# Just after the fixed robot's deadlock at A (where no candidate within $\varphi$ of the
# motion was admissible, so the robot backed off first): the eq. (1) candidates in "T",
# their clearance
# $d_{ro}(i)(k)$ (eq. (4)'s $D_k$) and their heading change $\Delta\alpha$ from the last
# move. The paper's rule keeps the admissible candidates with $|\Delta\alpha| \le \varphi$
# and takes the one whose $d_{ro}$ is closest to $d_{fo}$ (`select_following`; on entering
# the state $d_{fo} = D_{fo}$). The package's planner adds rules the paper leaves open (which
# side to follow, staying on one contour), so its own choice may differ.

# %%
k = dl.decision_index + 1  # the decision after the one that declared DL at A
pose_a = (*fixed_record.path[k], fixed_record.headings[k])
obs_a = scenario.world().observe(pose_a, "T", scenario.goal)
q_a, pts_a = obs_a.position, obs_a.obstacle_points
cand_a = generate_candidates(pts_a, q_a, pose_a[2], np.array(scenario.goal), params,
                             np.random.default_rng(0))
d_ro, ok_a = motion_admissible(pts_a, q_a, pose_a[2], cand_a.positions, cand_a.body_headings,
                               cand_a.turns, T, params)
last_move = fixed_record.path[k] - fixed_record.path[k - 1]
alpha_prev = math.atan2(last_move[1], last_move[0])
d_alpha = np.array([math.remainder(h - alpha_prev, 2 * math.pi) for h in cand_a.headings])
phi = math.radians(params.deadlock_angle_deg)
d_fo = tracking_distance(math.inf, params)
chosen = select_following(d_ro, d_alpha, ok_a, d_fo, phi, params.tracking_tie_m)
assert chosen is not None and abs(d_alpha[chosen]) <= phi and ok_a[chosen]

fig, ax = plt.subplots(figsize=(8, 6))
draw_world(ax, scenario, xlim=(q_a[0] - 2.2, q_a[0] + 1.8), ylim=(q_a[1] - 2.0, q_a[1] + 2.0))
ax.plot(*pts_a.T, ".", ms=3, color="k")
draw_rect(ax, q_a, pose_a[2], T, fill=False, ec="tab:blue", lw=2)
ax.annotate("", xy=q_a, xytext=fixed_record.path[k - 1],
            arrowprops={"arrowstyle": "->", "color": "tab:blue"})
for j, xy in enumerate(cand_a.positions):
    within = abs(d_alpha[j]) <= phi
    colour = "0.6" if not within else ("tab:green" if ok_a[j] else "tab:red")
    ax.plot(*xy, "o", color=colour, mec="k", ms=6)
    if within and ok_a[j]:
        ax.annotate(f"{d_ro[j]:.2f}", xy, fontsize=7, xytext=(4, 3), textcoords="offset points")
draw_rect(ax, cand_a.positions[chosen], cand_a.body_headings[chosen], T, facecolor="tab:red",
          alpha=0.3, ec="k")
ax.plot([], [], "o", color="tab:green", mec="k",
        label="admissible, $|\\Delta\\alpha| \\leq \\varphi$ (labels: $d_{ro}$, m)")
ax.plot([], [], "o", color="tab:red", mec="k", label="abolished")
ax.plot([], [], "o", color="0.6", mec="k", label="$|\\Delta\\alpha| > \\varphi$")
ax.legend(loc="upper left", fontsize=8)
ax.set_title(f"After A: the choice closest to $d_{{fo}}$ = {d_fo:.2f} m: "
             f"$d_{{ro}}$ = {d_ro[chosen]:.2f} m, $\\Delta\\alpha$ = "
             f"{math.degrees(d_alpha[chosen]):.0f} deg", fontsize=10)
plt.show()

# %% [markdown]
# ## 3. Figs. 6-8 in numbers: reversals, the tracking distance, the adaptive step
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
# The shape-shifting robot never deadlocks: in front of the wall the gap probe passes in
# "d" (EV), as in notebook 5; it reconfigures, passes the gap and changes back (RE) once the
# wall is behind it. The fixed robot deadlocks in front of the wall (X, the paper's point A)
# and follows it (red) round one of its ends, until it is inside the dotted circle of
# radius $D_{block}$ around the goal, where $D_{rG} < D_{block}$ ends the boundary following
# (the point B): its path is longer (checked above), as in the paper's Fig. 9.

# %% [markdown]
# ## 4. A dead end of the followed wall
#
# Where the contour ends ahead (nothing admissible within $\pm\varphi$ of the direction of
# following: the end of a pocket, the paper's own deadlock test), the memory's rule 1 acts
# if it can; else the robot turns round, keeping its side, and the **direction of
# following turns with it**. A hand on the wall stays on it round the end of a corridor, so
# the follower comes back out along the pocket's other wall. The paper is silent here
# (planner/README.md, "A dead end of the contour"). The demo's building shows why it
# matters: its goal lies behind a gap only "d" fits, so the fixed T must go round every
# wall it can reach before it may say `unreachable`. The black triangles are the dead ends
# where it turned round.

# %%
building, _ = generate_building(
    DEMO_BUILDING["seed"], **{k: v for k, v in DEMO_BUILDING.items() if k != "seed"})
demo_sim = Simulation(building, planner="fixed", engine="planar", max_decisions=400)
turned = []
while not demo_sim.done():
    step = demo_sim.step()
    if step.reason and "dead_end" in step.reason:
        turned.append(step.pose[:2])
demo_result = demo_sim.result()
xy = np.array([[r["x"], r["y"]] for r in demo_sim.trajectory])
fig, ax = plt.subplots(figsize=(9, 6))
figures.draw_scene(ax, demo_sim.scene)
ax.plot(*xy.T, color="tab:red", lw=1.5, label="fixed T")
if turned:
    ax.plot(*np.array(turned).T, "^", color="k", ms=7, label="dead end: turned round")
ax.legend(loc="upper right")
ax.set_title(f"fixed T in the demo's building: {demo_result['status']} after "
             f"{demo_result['decisions']} decisions, {demo_result['path_length_m']:.1f} m")
plt.show()
print(demo_result["unreachable_reason"])
assert demo_result["status"] == "unreachable"

# %% [markdown]
# It follows the walls of the two rooms it can reach once each way and says `unreachable`.
# When the turn round at a dead end kept the old direction of following (a move backwards,
# which the follower otherwise treats as a manoeuvre), the next choice drove into the same
# pocket again: 50 decisions in the pocket between the block and the north wall, four loops
# of the rooms, and the verdict after 521 decisions.

# %% [markdown]
# ## 5. A shape between: out of a rubble pocket
#
# Where a followed side closes on itself, the robot plans its own motion through what its
# scan shows (planner/README.md, "A route through the scan where a side closes"), first in
# its current, travelling and narrow shapes. On generated building 8125 the T starts in a
# pocket of rubble whose one way out only "d" fits, and no T -> d sweep has room anywhere
# in it: "d" is 2.56 m long. A change T -> C (2.31 x 0.88 m) and then C -> d sweeps less
# at each step, so when the three shapes hold no route the robot plans with **every shape
# it may take**. The diamonds mark its changes of shape.

# %%
pocket, _ = generate_building(8125)
pocket_sim = Simulation(pocket, planner="shape-shifting", engine="planar", max_decisions=25)
pocket_result = pocket_sim.run()
rows = pocket_sim.trajectory
xy = np.array([[r["x"], r["y"]] for r in rows])
shapes_seen = [r["configuration"] for r in rows]
changes = [k for k in range(1, len(rows)) if shapes_seen[k] != shapes_seen[k - 1]]
fig, ax = plt.subplots(figsize=(9, 6))
figures.draw_scene(ax, pocket_sim.scene)
ax.plot(*xy.T, color="tab:green", lw=1.5, label="shape-shifting")
if changes:  # the changes are made in place, one after the other
    ax.plot(*xy[changes].T, "D", color="tab:orange", ms=7, label="change of shape")
    ax.annotate(" -> ".join([shapes_seen[changes[0] - 1]] + [shapes_seen[k] for k in changes]),
                xy[changes[0]], xytext=(-10, -22), textcoords="offset points", fontsize=9)
ax.set_xlim(0, 8)
ax.set_ylim(0, 5)
ax.legend(loc="upper right")
ax.set_title(f"building 8125, the first {pocket_result['decisions']} decisions")
plt.show()
print("changes of shape:", " ".join(f"{shapes_seen[k - 1]}->{shapes_seen[k]}"
                                    for k in changes))
assert [shapes_seen[k] for k in changes][:2] == ["C", "d"]
assert xy[:, 0].max() > 3.3  # out of the pocket (its rubble ends at x = 3.2 m)

# %% [markdown]
# Planned with the three shapes only, the scan held no route and the run ended
# `unreachable` after 32 decisions, still in the pocket. (A few metres on, the "d"
# deadlocks and the memory's rule 1 takes it back to where it changed: run on with
# `max_decisions=60` and look.) Rule 2 of the memory holds for such
# routes too: a route changing into another shape near a place the robot returned to, and
# driving in that shape back into the passage it came out of, is planned again without the
# change ("the robot does not reconfigure but chooses the other path"); a change there that
# leads through another gap is that other path, and is kept.

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** How many of the fixed robot's direction changes reached $\varphi$ (the
# reversals the detector counts)? Compute it from `turn_f` and `params`.

# %%
def check_reversals(answer):
    """Exercise 1: the number of direction changes |delta alpha_i| >= phi of the fixed run."""
    if answer is None:
        print("check_reversals: not answered yet")
        return
    expected = int(np.sum(np.abs(turn_f) >= params.deadlock_angle_deg))
    assert int(answer) == expected, (
        f"{answer}: count the points of the left plot on or above the dashed line")
    print("check_reversals: correct")


answer = None  # your answer
check_reversals(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = int(np.count_nonzero(np.abs(turn_f) >= params.deadlock_angle_deg))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = int(np.count_nonzero(np.abs(turn_f) >= params.deadlock_angle_deg))
check_reversals(answer)

# %% [markdown]
# **Exercise 2.** What is $D_{block}$ of the fixed run, in metres? Take the first deadlock's
# transition (`reason == "DL"`) from `fixed_record.transitions`.

# %%
def check_d_block(answer):
    """Exercise 2: D_block = |q - G| at the fixed run's first deadlock, m."""
    if answer is None:
        print("check_d_block: not answered yet")
        return
    first = next(t for t in fixed_record.transitions if t.reason == "DL")
    expected = float(np.hypot(*(np.asarray(first.position) - np.asarray(scenario.goal))))
    assert abs(float(answer) - expected) < 1e-6, (
        f"{answer} m: the distance from the deadlock's position to the goal G")
    print("check_d_block: correct")


answer = None  # your answer
check_d_block(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# first = next(t for t in fixed_record.transitions if t.reason == "DL")
# answer = math.dist(first.position, scenario.goal)
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
first = next(t for t in fixed_record.transitions if t.reason == "DL")
answer = math.dist(first.position, scenario.goal)
check_d_block(answer)

# %% [markdown]
# ## What to try next
#
# - Make the detector stricter: `params.replace(deadlock_reversals=2)` (two reversals within
#   `deadlock_window` moves) and rerun the fixed robot: does it deadlock later?
# - Follow the other side: `params.replace(follow_side="right")` (or `"left"`); how long is
#   the path now?
# - Change $D_{fo}$ and $\xi$ (`params.replace(D_fo=0.6, xi=0.15)`) and look at the middle
#   plot.
# - Next notebook: the Reconfiguration Memory, for when a change of shape led into a dead
#   end.
