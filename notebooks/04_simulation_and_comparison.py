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
# # 4. The sense-plan-act loop and comparing planners
#
# `amoeba_bullet.simulation.Simulation` ties one scene, one robot, one scanner and one
# planner into the loop
# `Scene -> World -> Scanner -> Observation -> Planner -> Decision -> Robot -> physics ->
# trajectory record -> result`. It has two engines that run the same planner object on the
# same scene file:
#
# - `engine="planar"`: the planner package's kinematic 2-D world (fast; notebook 3);
# - `engine="bullet"`: PyBullet physics, the multi-layer laser of notebook 2, the tracks
#   driving the robot to each q_i and the joint motors actuating each reconfiguration.
#
# This notebook teaches `sim.step()` and its records, `sim.run()` and its result dict, the
# figures of `amoeba_bullet.figures`, a short physics run, and a small comparison over seeds
# with `amoeba_bullet.summary`.

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, Markdown, display

from amoeba_bullet import figures
from amoeba_bullet.simulation import Simulation
from amoeba_bullet.summary import markdown_table, summarise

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
# scans with 8 layers, drives the tracks closed-loop and actuates reconfigurations with the
# joint motors. Physics is much slower than the planar world, so we cap the run at 12
# decisions (reaching the cap counts as a timeout). A reconfiguration can fail here (a
# module pressing against an obstacle, the joints not settling in time), and the result
# says why.

# %%
with Simulation("narrow-passage", planner="shape-shifting", engine="bullet", seed=1,
                max_decisions=12) as bullet_sim:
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
ax.legend(loc="upper left", fontsize=8)
ax.set_title("The same planner and seed in the two engines")
fig.savefig(out_dir / "engines.png", dpi=90)
plt.close(fig)
display(Image(filename=str(out_dir / "engines.png"), width=720))

# %% [markdown]
# The physical robot does not land exactly on each q_i (track slip, closed-loop following),
# so the planner sees different scans and the two runs part ways. Here the planner asks for
# "d" in front of the gap, as in the planar run, from a spot a little further up; the joint
# motors complete the change (`reached=True`, about 5.5 s), nothing touches the scene, and
# the robot drives through the gap in "d" until the 12-decision cap ends the run. Had a
# module been blocked, the result would say `reached=False` and why, the robot would change
# back and the planner be told (`Observation.last_reconfiguration_ok`). The planar world
# moves no joints: it places the change's sweep envelope `FootprintCatalogue.sweep(a, b)`
# (for "T" -> "d" 2.60 x 1.84 m, wider than both shapes: the end modules swing out) where
# the change is made, and rejects the change (`reason="blocked"`, shape unchanged) when it
# overlaps an obstacle. The planner asks only for changes whose envelope keeps d_s from the
# scan points.
#
# ## Comparing planners over seeds
#
# One run is one sample of a randomised method. `summarise(results)` groups result dicts
# by planner (success rate; path length and ratio to the oracle over the runs that reached
# the goal; reconfigurations and boundary-following decisions; mean and standard deviation)
# and `markdown_table` prints them. `figures.overlay_figure` overlays every path.

# %%
results, runs = [], []
for name in ("shape-shifting", "fixed"):
    for seed in range(4):
        with Simulation("narrow-passage", planner=name, engine="planar", seed=seed,
                        max_decisions=300) as s:
            results.append(s.run())
            runs.append((name, s.trajectory))
        r = results[-1]
        print(f"{name:15s} seed {seed}: {r['status']:8s} path {r['path_length_m']:6.1f} m, "
              f"{len(r['reconfigurations'])} reconfigurations")
display(Markdown(markdown_table(summarise(results))))

# %%
overlay_png = figures.overlay_figure(sim.scene, runs, out_dir / "overlay.png",
                                     title="narrow-passage, planar engine, seeds 0-3")
display(Image(filename=str(overlay_png), width=720))

# %% [markdown]
# Four seeds are far too few for a claim; they show the spread a local, randomised method
# has, and why a reproduction reports many seeds with their spread. Failures (timeouts)
# count in the success rate but not in the path lengths. In this scene the shape-shifting
# runs pass the gap in "d" and reach the goal in 10.0-10.6 m, close to the oracle's 10 m.
# The fixed "T" robot deadlocks at the wall and follows its boundary to the doorway at the
# top; which way it turns at the deadlock decides whether that costs 15-18 m or 43-53 m.
# Print the `deadlocks` of a fixed run to see where boundary following starts and ends: a
# purely local method has no notion of a detour it has not seen.
#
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
# ## What to try next
#
# - Add `"shape-shifting-no-memory"`, `"bug2"`, `"apf"` and `"oracle"` to the comparison, and
#   more seeds.
# - Run on a generated building: `Simulation(generate_building(7)[0], ...)` (see notebook 2),
#   or the presets `building-small` and `building-s7`.
# - Pass planner parameters with the paper's symbols: `params={"c3": 24, "d_s": 0.12}`, and
#   scanner noise with `noise_std_m=0.02`.
# - Let the physics run longer (raise `max_decisions`) and record the scans with
#   `record_points=True` (the `export-cloud` command writes them as a point cloud).
# - Compare the trajectories' `time_s` in the two engines: the planar world charges travel at
#   0.5 m/s and 3 s per reconfiguration; physics measures both.
