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
# # 8. The oracle and the baselines: the simulation loop, Bug2 and APF
#
# `amoeba_bullet.simulation.Simulation` ties one scene, one robot, one scanner and one
# planner into the loop
# `Scene -> World -> Scanner -> Observation -> Planner -> Decision -> Robot -> physics ->
# trajectory record -> result`. It has two engines that run the same planner object on the
# same scene file:
#
# - `engine="planar"`: the planner package's kinematic 2-D world (fast; notebooks 4-7);
# - `engine="bullet"`: PyBullet physics, the multi-layer laser of notebook 2, the tracks
#   driving the robot to each q_i and the joint motors actuating each reconfiguration.
#
# This notebook teaches `sim.step()` and its records, `sim.run()` and its result dict, the
# figures of `amoeba_bullet.figures` (the path of the paper's Fig. 9 and the distance to
# the goal of its **Fig. 10(b)**, $D_{rG}$ against the decision index), a short physics run,
# and the yardstick and the baselines every claim is measured against: the **oracle** (a
# grid search's shortest path, which may reconfigure, so its length is a lower bound for a
# path $\sum_i |q_i - q_{i-1}|$) and two classic local planners, **Bug2** and an artificial
# potential field (**APF**). With $L = \sum_i |q_i - q_{i-1}|$ a reached run's path length
# and $L^*$ the oracle's, every planner is measured by
#
# $$\frac{L}{L^*} \ge 1 \quad \text{(up to the grid's resolution)},$$
#
# and APF steps along the force of an attractive and a repulsive potential, with $d_j$ the
# clearance of the footprint $R_X$ from $p_j$ and $d_0$ the range of influence,
#
# $$F(q) = \frac{G - q}{|G - q|} + k_{rep} \sum_{j:\, d_j < d_0}
# \frac{1/d_j - 1/d_0}{d_j^2}\, \frac{q - p_j}{|q - p_j|},$$
#
# whose local minima (in front of a wall facing the goal) are its known weakness. Notebook 9
# repeats runs over many seeds.

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, Markdown, display

from amoeba_bullet import figures
from amoeba_bullet.simulation import Simulation
from amoeba_bullet.summary import markdown_table, summarise
from planner import PLANNER_NAMES

out_dir = Path(tempfile.mkdtemp(prefix="amoeba-notebook-"))  # figures go here

# %% [markdown]
# ## One step at a time
#
# A `Simulation` takes a `Scene`, a scene file or a preset name, a planner name
# (`planner.PLANNER_NAMES`), a seed (it seeds the planner's generator and the scanner
# noise), the engine and budgets. Each `sim.step()` is one sense-plan-act cycle and returns a
# `StepRecord`: pose before the decision, configuration, planner state, the target q_i, the
# reason for a state change, how many points p_j were seen, how far the robot moved.

# %%
sim = Simulation("narrow-passage", planner="shape-shifting", engine="planar", seed=1)
print("start", sim.start, "goal", sim.goal)
for _ in range(8):
    rec = sim.step()
    print(f"{rec.index:2d} ({rec.pose[0]:5.2f}, {rec.pose[1]:5.2f}) {rec.configuration:2s} "
          f"{rec.state:20s} -> ({rec.target_xy[0]:5.2f}, {rec.target_xy[1]:5.2f}) "
          f"p_j={rec.n_points:3d} moved {rec.moved_m:.2f} m  reason={rec.reason}")

# %% [markdown]
# `sim.run()` steps until the run ends (goal reached, timeout, stuck, or tipped over in
# physics) and returns the result as a dict: the fields of `result.json` that the CLI
# writes.

# %%
result = sim.run()
for key in ("status", "path_length_m", "straight_line_m", "oracle_length_m", "decisions",
            "sim_time_s", "boundary_following_decisions", "memory_returns",
            "min_clearance_m", "final_configuration", "state_counts"):
    print(f"{key:30s} {result[key]}")
print("reconfigurations:")
for r in result["reconfigurations"]:
    print(f"   decision {r['decision']:3d} at {r['xy']}: {r['from']} -> {r['to']} ok={r['ok']}")

# %% [markdown]
# `oracle_length_m` is the length of a grid search's shortest path that may reconfigure:
# a yardstick for the local planner's path length.
#
# ## The figures
#
# `figures.path_figure` draws the scene, the path coloured by planner state, the
# reconfigurations and deadlocks; `figures.distance_figure` the distance to the goal against
# decisions (the paper's Fig. 10(b)). Both write PNG files; we show them with
# `IPython.display.Image`.

# %%
path_png = figures.path_figure(sim.scene, result, sim.trajectory, out_dir / "path.png")
distances = [r.distance_to_goal_m for r in sim.decisions]
dist_png = figures.distance_figure(distances, out_dir / "distance.png",
                                   title="narrow-passage, shape-shifting, planar, seed 1")
display(Image(filename=str(path_png), width=720))
display(Image(filename=str(dist_png), width=560))

# %% [markdown]
# ## A short run in physics
#
# The same call with `engine="bullet"`: PyBullet loads the scene and the robot (headless),
# scans with 10 layers, drives the tracks closed-loop and actuates reconfigurations with the
# joint motors. Physics is much slower than the planar world, so we cap the run at
# `BULLET_DECISIONS` decisions (reaching the cap counts as a timeout). A reconfiguration can
# fail here (a module pressing against an obstacle, the joints not settling in time), and
# the result says why.

# %%
BULLET_DECISIONS = 4
with Simulation("narrow-passage", planner="shape-shifting", engine="bullet", seed=1,
                max_decisions=BULLET_DECISIONS) as bullet_sim:
    bullet_result = bullet_sim.run()
    bullet_trajectory = bullet_sim.trajectory
    bullet_steps = bullet_sim.decisions
print(f"status {bullet_result['status']} after {bullet_result['decisions']} decisions, "
      f"{bullet_result['sim_time_s']:.1f} s simulated in {bullet_result['wall_time_s']:.1f} s, "
      f"path {bullet_result['path_length_m']:.2f} m, "
      f"{bullet_result['contacts_with_scene']} contacts with the scene")
for r in bullet_result["reconfigurations"]:
    print(f"   reconfiguration {r['from']} -> {r['to']} at {r['xy']}: reached={r['reached']} "
          f"in {r['duration_s']:.1f} s, reason={r['reason']}")

planar_xy = np.array([[r["x"], r["y"]] for r in sim.trajectory])
bullet_xy = np.array([[r["x"], r["y"]] for r in bullet_trajectory])
fig, ax = plt.subplots(figsize=(9, 5))
figures.draw_scene(ax, sim.scene)
ax.plot(*planar_xy.T, lw=2, label="planar engine (whole run)")
ax.plot(*bullet_xy.T, lw=2, label=f"bullet engine ({len(bullet_steps)} decisions)")
ax.set_aspect("equal")
ax.legend(loc="upper left", fontsize=8)
ax.set_title("The same planner and seed in the two engines")
fig.savefig(out_dir / "engines.png", dpi=72)
plt.close(fig)
display(Image(filename=str(out_dir / "engines.png"), width=720))

# %% [markdown]
# The physical robot does not land exactly on each $q_i$ (track slip, closed-loop
# following), so the planner sees different scans and the two runs part ways. Whether the
# joint motors completed each change is in `reached` (above); had a module been blocked,
# the result would say `reached=False` and why, the robot would change back and the planner
# be told (`Observation.last_reconfiguration_ok`). The planar world moves no joints: it
# places the change's sweep envelope `FootprintCatalogue.sweep(a, b)` (printed below, wider
# than both shapes: the end modules swing out) where the change is made, and rejects the
# change (`reason="blocked"`, shape unchanged) when it overlaps an obstacle. A completed
# change in physics takes about as long as notebook 1 measured (checked here: 4.5-7 s).

# %%
envelope = sim.planner.catalogue.sweep("T", "d")
print(f'planar sweep envelope "T" -> "d": {envelope.length_m:.2f} x {envelope.width_m:.2f} m')
for r in bullet_result["reconfigurations"]:
    if r["reached"]:
        assert 4.5 < r["duration_s"] < 7.0, r  # two arms at ~0.57 rad/s, 90 degrees each

# %% [markdown]
# ## The oracle and the baselines
#
# `planner.PLANNER_NAMES` lists every planner the loop runs. Besides the paper's method
# (with and without its memory) and the same method locked in one shape ("fixed"): "bug2"
# (follow the line to the goal, go round obstacles on the way), "apf" (follow the force
# $F$ above; it reports `unreachable` after `progress_window` decisions without progress)
# and "oracle" (follow a grid search's shortest path, with the reconfigurations it needs).
# One run each on the same scene and seed, one panel each:

# %%
print(PLANNER_NAMES)
baseline_names = ("shape-shifting", "fixed", "bug2", "apf", "oracle")
baselines = {"shape-shifting": (result, planar_xy)}  # the run of the first sections
for name in baseline_names[1:]:
    with Simulation("narrow-passage", planner=name, engine="planar", seed=1,
                    max_decisions=150) as s:
        baselines[name] = (s.run(), np.array([[r["x"], r["y"]] for r in s.trajectory]))
fig, axes = plt.subplots(2, 3, figsize=(12, 5.6), sharex=True, sharey=True)
axes = axes.ravel()
axes[-1].axis("off")
for ax, (name, (res, xy)) in zip(axes[:len(baselines)], baselines.items(), strict=True):
    figures.draw_scene(ax, sim.scene)
    ax.plot(*xy.T, lw=1.8, color="tab:blue")
    ax.set_title(f"{name}\n{res['status']}, {res['path_length_m']:.1f} m", fontsize=9)
    ax.set_aspect("equal")
fig.tight_layout()
plt.show()
display(Markdown(markdown_table(summarise([res for res, _ in baselines.values()]))))

# %% [markdown]
# The oracle knows the whole map, the others only their scans. Among the runs that reached
# the goal, none is shorter than the oracle's length (checked below, with the 5 % a grid
# path can lose to the smooth one), and the fixed "T" robot, which must take the doorway,
# is longer than the shape-shifting one when both arrive.

# %%
oracle_m = baselines["oracle"][0]["oracle_length_m"]
for name, (res, _) in baselines.items():
    if res["status"] == "reached":
        assert res["path_length_m"] >= 0.95 * oracle_m, (name, res["path_length_m"], oracle_m)
print(f"oracle length {oracle_m:.2f} m")
fixed_res, shifting_res = baselines["fixed"][0], baselines["shape-shifting"][0]
if fixed_res["status"] == shifting_res["status"] == "reached":
    assert fixed_res["path_length_m"] > shifting_res["path_length_m"]

# %% [markdown]
# ## The same from the command line
#
# ```
# amoeba-bullet run --scene narrow-passage --planner shape-shifting --seed 1 \
#     --engine planar --out out/run1
# amoeba-bullet compare --scene narrow-passage --planners shape-shifting,fixed,bug2 \
#     --seeds 5 --engine planar --out out/cmp
# amoeba-bullet batch sweep.yaml --out out/sweep      # parameter sweeps, parallel, resumable
# amoeba-bullet demo --out out/demo                   # generated building, both robots, in physics
# ```
#
# `run` writes `result.json`, `trajectory.csv`, `path.png` and `distance.png`; `compare`
# the overlay and the summary table; `batch` appends every run to `results.jsonl`.

# %% [markdown]
# ## A planner with a map
#
# The paper's method sees one scan and forgets it. `shape-shifting-map` keeps what every
# scan showed in an occupancy grid of 5 cm cells (the pose is known): each cell holds the
# log-odds $l$ of being occupied, and a scan adds $l_{occ} = 0.85$ to the cell of each hit
# and $l_{free} = -0.4$ to every cell a beam crosses before it,
#
# $$l \leftarrow \mathrm{clamp}(l + l_{occ} \text{ or } l + l_{free}),\qquad
# \text{occupied} \iff l > 0,$$
#
# so unknown space counts as free until a scan shows it. On that map it plans with the
# oracle's own lattice over $(x, y, \theta, \text{shape})$: turns in place, straight drives,
# changes of shape where the sweep has room and, into a narrow shape, where the paper's
# region $A_d$ of eq. (8) holds no occupied cell, each change costing 2 m of path. Each
# step of the plan is still checked with the paper's local rule ($D_k > d_s$ against the
# current scan) before it is taken, so a wrong map never drives the robot into a wall; it
# plans again when the map blocks the plan ahead, and says `unreachable` when the map closes
# every route. It never sees the scene's true geometry.

# %%
with Simulation("narrow-passage", planner="shape-shifting-map", engine="planar", seed=1,
                max_decisions=150) as msim:
    map_result = msim.run()
    mapper = msim.planner
    occupancy = mapper.occupancy()  # (log-odds grid, origin, resolution)
    map_png = figures.path_figure(msim.scene, map_result, msim.trajectory,
                                  out_dir / "map_path.png", occupancy=occupancy)
print(f"{map_result['status']}: {map_result['path_length_m']:.2f} m (oracle "
      f"{map_result['oracle_length_m']:.2f} m), {map_result['decisions']} decisions, "
      f"{mapper.replans} plans, lattices used {sorted(mapper.oracles)}")
display(Image(filename=str(map_png), width=720))

# %% [markdown]
# A lattice is complete only at its resolution. When the plan's own lattice (16 headings,
# every planned footprint keeping $d_s$ + half a cell to the occupied cells, so that every
# point in such a cell is farther than $d_s$) finds no route, the planner tries finer ones
# before it says `unreachable` (`planner.map_planner.REFINEMENTS`): 32 headings, the
# oracle's own margin $d_s - r/2$ to the cells, and last the hits themselves. A wall's face
# may lie anywhere in its cell, so the cells can cost a gap up to a cell on each side; the
# grid therefore also keeps where in its cell each hit lay, on cells four times finer
# (`OccupancyGrid.hit_raster()`), and the last lattice keeps $d_s$ to those. At the
# doorway of this scene:

# %%
hits, fine_m = mapper.grid.hit_raster()
log_odds, (x0, y0), res = occupancy
fig, ax = plt.subplots(figsize=(7.0, 5.6))
figures.draw_scene(ax, msim.scene)  # the true walls, which the planner never sees
ny, nx = log_odds.shape
ax.imshow(np.where(log_odds > 0, 1.0, np.nan), origin="lower", cmap="Blues", vmin=0, vmax=1.6,
          alpha=0.75, interpolation="nearest", zorder=3,
          extent=(x0, x0 + nx * res, y0, y0 + ny * res))
jj, ii = np.nonzero(hits)
dots = ax.scatter(x0 + (ii + 0.5) * fine_m, y0 + (jj + 0.5) * fine_m, s=6, c="tab:red",
                  zorder=4, label=f"fine cells ({100 * fine_m:.2f} cm) holding a hit")
ax.set_xlim(6.75, 7.25)
ax.set_ylim(3.5, 4.5)
ax.set_aspect("equal")
ax.grid(True, lw=0.3)
ax.set_title(f"the doorway: occupied {100 * res:.0f} cm cells (blue) over the true walls "
             "(grey), and the hits (red)", fontsize=9)
ax.legend(handles=[dots], loc="center left", fontsize=8)
fig.tight_layout()
plt.show()
print(f"{int(mapper.grid.occupied.sum())} occupied cells, {int(hits.sum())} fine cells "
      f"with a hit")

# %% [markdown]
# In `amoeba-bullet run --planner shape-shifting-map` the run folder also keeps the map as
# `map.npz` and as a ROS map (`map.pgm` + `map.yaml`, map_server's format, which rviz and
# Nav2 load), and `path.png` draws it under the path. Its parameters are
# `MapPlannerParams` (`map_params={...}`, planner/README.md, "Mapping planner").

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** How far is the goal of `narrow-passage` from its start, in a straight line
# (m)? Compute it from `sim.start` and `sim.goal`; the result dict has it as
# `straight_line_m`, the length $\sum_i |q_i - q_{i-1}|$ of a path is compared with it.

# %%
def check_straight_length(answer):
    """Exercise 1: the start-goal distance of narrow-passage, m."""
    if answer is None:
        print("check_straight_length: not answered yet")
        return
    assert abs(float(answer) - result["straight_line_m"]) < 0.01, (
        f"{answer} m: measure from sim.start to sim.goal, x and y")
    print("check_straight_length: correct")


answer = None  # your answer
check_straight_length(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = float(np.hypot(sim.goal[0] - sim.start[0], sim.goal[1] - sim.start[1]))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = float(np.hypot(sim.goal[0] - sim.start[0], sim.goal[1] - sim.start[1]))
check_straight_length(answer)

# %% [markdown]
# **Exercise 2.** With which status did the oracle's run end? Read it from `baselines`.

# %%
def check_planner_status(answer):
    """Exercise 2: the status of the oracle's run in `baselines`."""
    if answer is None:
        print("check_planner_status: not answered yet")
        return
    expected = baselines["oracle"][0]["status"]
    assert answer == expected, f"{answer!r}: look at baselines['oracle'][0]"
    print("check_planner_status: correct")


answer = None  # your answer
check_planner_status(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = baselines["oracle"][0]["status"]
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = baselines["oracle"][0]["status"]
check_planner_status(answer)

# %% [markdown]
# **Exercise 3.** How many cells of the mapping planner's final map are occupied? Count
# them on `mapper.grid.occupied` (or from `occupancy`'s log-odds: occupied above 0).

# %%
def check_occupied_cells(answer):
    """Exercise 3: the occupied cells of the mapping planner's final map."""
    if answer is None:
        print("check_occupied_cells: not answered yet")
        return
    expected = int(np.count_nonzero(occupancy[0] > 0))
    assert int(answer) == expected, f"{answer}: count the cells whose log-odds is above 0"
    print("check_occupied_cells: correct")


answer = None  # your answer
check_occupied_cells(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = int(mapper.grid.occupied.sum())
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = int(mapper.grid.occupied.sum())
check_occupied_cells(answer)

# %% [markdown]
# ## What to try next
#
# - Add `"shape-shifting-no-memory"` to the baselines, and more seeds (notebook 9).
# - Run on a generated building: `Simulation(generate_building(7)[0], ...)` (see notebook 2),
#   or the presets `building-small` and `building-s7`.
# - Pass planner parameters with the paper's symbols: `params={"c3": 24, "d_s": 0.12}`, and
#   scanner noise with `noise_std_m=0.02`.
# - Let the physics run longer (raise `max_decisions`) and record the scans with
#   `record_points=True` (the `export-cloud` command writes them as a point cloud).
# - Compare the trajectories' `time_s` in the two engines: the planar world charges travel at
#   `planner.planar_world.PLANAR_SPEED_M_S` and `PLANAR_RECONFIGURATION_S` per
#   reconfiguration; physics measures both.
