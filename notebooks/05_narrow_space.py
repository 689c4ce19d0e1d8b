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
# # 5. Accessibility to Narrow Space, eq. (8)
#
# Notebook 4 ended with every candidate of "T" abolished in front of a gap. This state of
# the paper's Fig. 3 is the shape-shifting robot's answer: for a candidate abolished in the
# current shape X **because both sides are blocked**, try the narrow shape Y (the paper's
# **Fig. 5**), which must keep the safe distance on its two sides together and find the
# region $A_d$ ahead of the candidate free of obstacle points:
#
# $$d_{XLk}(1) < d_s \;\text{and}\; d_{XRk}(1) < d_s \;\Rightarrow\; \text{try Y:}\quad
# d_{YLk}(1) + d_{YRk}(1) \ge d_s, \qquad A_d \cap \{p_j\} = \emptyset$$
#
# $$l_A \ge l_d + d_s, \qquad b_A \ge b_d \qquad (8)$$
#
# A candidate that passes is kept with $D_k = \frac{1}{2}(d_{YLk}(1) + d_{YRk}(1))$ in
# eq. (5); if it wins, the robot reconfigures where it stands (the environmental variation
# EV of Fig. 3) and changes back once the wider shape fits again (the reconfiguration end
# RE). This notebook teaches:
#
# 1. the test on one observation in front of the paper's **Fig. 9** gap: the sides
#    $d_{XL}, d_{XR}$, the shape Y, the region $A_d$ of eq. (8), the sweep envelope of the
#    change and the package's gap probes;
# 2. the whole Fig. 9 run for other gap widths (a slider in a running notebook);
# 3. "T" -> "d" -> "T" actuated by the joint motors in PyBullet, through the 0.70 m gap of
#    the `narrow-passage` scene.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np
import pybullet as p
from course_figures import draw_rect, draw_world
from matplotlib.patches import Polygon

from amoeba_bullet.robot import Robot
from amoeba_bullet.scene import Scene, load_into_bullet, resolve_scene
from amoeba_bullet.simulation import planner_catalogue
from amoeba_bullet.world import World
from planner import Footprint, PlannerParams, make_planner
from planner.geometry import side_clearances
from planner.narrow_space import gap_probes, narrow_space_options, region_size
from planner.planar_world import run_episode
from planner.reaching_goal import (
    append_candidates,
    generate_candidates,
    goal_cost,
    motion_admissible,
)
from planner.scenarios import SCENARIOS

# %% [markdown]
# ## 1. The test at the gap
#
# The planner's catalogue holds the URDF's footprints and reconfiguration envelopes (the
# same catalogue as notebook 1 and the simulation), restricted to the paper's two shapes
# "T" and "d". The world is the planar reading of Fig. 9: a wall with a 0.8 m gap on the
# line from start to goal.

# %%
catalogue = planner_catalogue(names=("T", "d"))
T, D = catalogue["T"], catalogue["d"]
params = PlannerParams()
scenario = SCENARIOS["fig9"]()
world = scenario.world()
goal = np.array(scenario.goal)
sweep = catalogue.sweep("T", "d")
print(f'"T" {T.length_m:.2f} x {T.width_m:.2f} m, "d" {D.length_m:.2f} x {D.width_m:.2f} m, '
      f'envelope swept by "T" -> "d" {sweep.length_m:.2f} x {sweep.width_m:.2f} m')
print(scenario.description)
assert sweep.width_m > T.width_m and sweep.length_m > D.length_m  # wider than both shapes
assert params.narrow_side_margin_m == 0.1  # the 0.1 m of the text below

# %% [markdown]
# The package adds `narrow_side_margin_m` = 0.1 m to $d_s$ in the "both sides blocked"
# test. With nine shapes it tries them in preference order (travelling first, then the
# widest) and takes the first that passes; it also requires each side > $d_s$ and the whole
# motion to be clear: the turn, the drive, and the reconfiguration at $q_{i-1}$, where the
# sweep envelope of the change (`catalogue.sweep("T", "d")`, printed above: the end modules
# swing out while the arms turn, so it is wider than both shapes) must keep $d_s$.
#
# That last check matters here. The step $\lambda$ is about half the distance to the
# nearest point, so an eq. (1) candidate reaches the gap's mouth, where "T" is blocked on
# both sides, only from close to the wall, and there the envelope at $q_{i-1}$ would reach
# into the wall. So the package also tests *gap probes* (`gap_probes`): one more candidate
# just inside each gap ahead that the narrow shape fits and the wide one does not. From a
# point on the gap's centre line, 1.5 m before the wall:

# %%
pose_b = (2.5, 0.0, 0.0)
wall_x = min(float(np.min(np.asarray(poly)[:, 0])) for poly in scenario.polygons)
assert abs(wall_x - pose_b[0] - 1.5) < 1e-9  # 1.5 m before the wall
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

# %%
assert n_eq1 == params.candidate_count == 16 and ok_b[:n_eq1].all()  # the eq. (1) ones pass,
assert (names[n_eq1:] == "d").any() and not ok_b[n_eq1:].any()  # a probe only in "d"
assert names[best_b] == "d"  # and it wins

# %% [markdown]
# The 16 eq. (1) candidates stay in the open and are admissible in "T". The probe just
# inside the gap is blocked on both sides for "T" (negative d_XL, d_XR) but passes for "d"
# (orange): an environmental variation. It also has the lowest f, so the robot changes into
# "d" where it stands (the dotted envelope keeps d_s from the wall) and drives into the gap,
# as the shape-shifting robot of the runs above does. It changes back ("RE") as soon
# as "T" placed at the current pose has a clearance >= d_s + `change_back_margin_m`: our
# reading of the garbled change-back condition "d_YL >= d_s and d_YR >= b_d" (room on both
# sides for the wider shape).

# %% [markdown]
# ## 2. The gap width
#
# The whole Fig. 9 run for another gap width: at 0.8 m only "d" passes, at 1.8 m "T"
# passes too and no reconfiguration is needed (checked below; a slider in a running
# notebook, these two fixed widths headless).

# %%
try:
    import ipywidgets as widgets
except ImportError:
    widgets = None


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


# %% [markdown]
# ## 3. "T" -> "d" -> "T" in physics
#
# The planner decides; the robot's joint motors carry the change out. In the
# `narrow-passage` scene (notebook 2) a wall at x = 7 m has a 0.70 m gap on the line from
# start to goal. The robot stands in "T" in front of it, changes into "d" with
# `robot.reconfigure("d")`, drives through with `robot.drive_to`, and changes back into
# "T" behind the wall. A control callback logs the pose, the configuration and every
# contact of the robot with the scene.

# %%
bullet_scene = Scene.load(resolve_scene("narrow-passage"))
world_b = World(floor=False)
handle = load_into_bullet(world_b.client, bullet_scene)
world_b.floor_id = handle.floor_id
robot = Robot(world_b, start_xy=(5.5, 4.2), start_yaw=0.0, configuration="T")
world_b.step(48)  # settle on the road wheels
log, touched = [], set()
phase = "T"  # what the robot is doing, logged with every pose


def log_motion(r):
    """Every control update (60 Hz): time, pose, phase; bodies touched other than the floor."""
    log.append((r.world.sim_time_s, *r.pose(), phase))
    for contact in p.getContactPoints(bodyA=r.body, physicsClientId=r.cid):
        if contact[2] not in (r.body, handle.floor_id):
            touched.add(handle.tags[handle.body_ids.index(contact[2])])


def snapshot(size=(320, 200)):
    """A TinyRenderer image of the gap, seen from above."""
    view = p.computeViewMatrixFromYawPitchRoll([7.2, 4.0, 0.0], 5.5, 0.0, -70.0, 0.0, 2,
                                               physicsClientId=world_b.client)
    proj = p.computeProjectionMatrixFOV(55.0, size[0] / size[1], 0.05, 30.0,
                                        physicsClientId=world_b.client)
    rgba = p.getCameraImage(size[0], size[1], view, proj, renderer=p.ER_TINY_RENDERER,
                            physicsClientId=world_b.client)[2]
    return np.reshape(rgba, (size[1], size[0], 4))[:, :, :3]


robot.on_control.append(log_motion)
frames = [("in \"T\" before the wall", snapshot())]
phase = "T -> d"
to_d = robot.reconfigure("d")
width_d = robot.measured_footprint().width_m
frames.append(("in \"d\"", snapshot()))
phase = "driving in d"
through = robot.drive_to((9.0, 4.0))
frames.append(("through the gap", snapshot()))
phase = "d -> T"
to_t = robot.reconfigure("T")
frames.append(("back in \"T\"", snapshot()))
robot.on_control.clear()
print("T -> d:", to_d)
print("drive: ", through)
print("d -> T:", to_t)
print(f'measured width in "d" {width_d:.2f} m; now at x = {robot.pose()[0]:.2f} m in '
      f'{robot.configuration}, {world_b.sim_time_s:.1f} s simulated; '
      f'touched: {touched or "nothing"}')

# %%
fig, axes = plt.subplots(1, len(frames), figsize=(3.2 * len(frames), 2.4))
for ax, (title, image) in zip(axes, frames, strict=True):
    ax.imshow(image)
    ax.set_title(title, fontsize=9)
    ax.axis("off")
plt.show()

lower, upper = bullet_scene.walls[0], bullet_scene.walls[1]  # the wall's two parts at x = 7 m
gap_m = upper.points[0][1] - lower.points[-1][1]
motion = np.array([row[1:4] for row in log])
shape = np.array([row[4] for row in log])
fig, ax = plt.subplots(figsize=(9, 3.6))
for poly in bullet_scene.obstacle_polygons():
    ax.add_patch(Polygon(poly, closed=True, facecolor="0.55", edgecolor="0.3"))
for name, colour in (("T -> d", "tab:orange"), ("driving in d", "tab:green"),
                     ("d -> T", "tab:purple")):
    ax.plot(*motion[shape == name, :2].T, ".", ms=3, color=colour, label=name)
draw_rect(ax, motion[-1, :2], motion[-1, 2], T, fill=False, ec="tab:blue")
draw_rect(ax, motion[0, :2], motion[0, 2], T, fill=False, ec="tab:blue", ls="--")
ax.set_xlim(4.0, 10.0)
ax.set_ylim(2.8, 5.2)
ax.set_aspect("equal")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.legend(loc="upper right", fontsize=8)
ax.set_title(f"the centre module's path through the {gap_m:.2f} m gap "
             "(dashed: T at the start, solid: T at the end)", fontsize=10)
plt.show()

# %% [markdown]
# Both changes completed (`reached`), the robot crossed the wall in "d" and stands in "T"
# behind it, touching nothing but the floor (checked below). "T" itself, 1.08 m wide, would
# not have passed the gap.

# %%
assert abs(gap_m - 0.70) < 1e-9, gap_m  # the 0.70 m of the text
assert width_d < gap_m < T.width_m
assert to_d.reached and to_t.reached and robot.configuration == "T"
assert robot.pose()[0] > 7.1 + T.length_m / 2  # behind the wall (x 6.9..7.1 m), in "T"
assert not touched, touched
world_b.close()

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** Eq. (8) gives lower bounds for the region $A_d$. What are the smallest
# $(l_A, b_A)$ it allows for "d", with the default $d_s$? Give a pair, in metres.

# %%
def check_region(answer):
    """Exercise 1: the smallest (l_A, b_A) of eq. (8) for "d", m."""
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
# **Exercise 2.** Which gap widths $w$ does "d" pass and "T" not, each keeping $d_s$ on both
# sides? Give the interval $(w_{min}, w_{max})$ in metres, from the catalogue and `params`.

# %%
def check_gap_interval(answer):
    """Exercise 2: the gap widths (m) with b_d + 2 d_s <= w < b_T + 2 d_s."""
    if answer is None:
        print("check_gap_interval: not answered yet")
        return
    low, high = (float(v) for v in answer)
    d_s = params.safe_distance_m
    expected = (D.width_m + 2 * d_s, T.width_m + 2 * d_s)
    assert np.allclose((low, high), expected), (
        f"({low}, {high}): a shape of width b passes a gap of width b + 2 d_s or more")
    print("check_gap_interval: correct")


answer = None  # your answer
check_gap_interval(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = (D.width_m + 2 * params.safe_distance_m, T.width_m + 2 * params.safe_distance_m)
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = (D.width_m + 2 * params.safe_distance_m, T.width_m + 2 * params.safe_distance_m)
check_gap_interval(answer)

# %% [markdown]
# ## What to try next
#
# - Move the slider (or call `gap_run`) between 1.2 and 1.6 m: "T" fits with $d_s$ on both
#   sides, but both its sides come within $d_s$ + `narrow_side_margin_m`: do the runs still
#   change into "d"?
# - Switch the gap probes off, `params.replace(gap_probes=False)`, and rerun the Fig. 9 run:
#   does the robot still find the gap with the eq. (1) candidates alone?
# - In physics, start the change closer to the wall (`start_xy=(6.0, 4.2)`): does the
#   swinging end module reach the wall? `to_d.reached` and `to_d.reason` say.
# - Next notebook: what the robot does when it cannot change shape, Boundary Following.
