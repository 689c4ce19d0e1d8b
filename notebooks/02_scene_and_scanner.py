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
# # 2. Scenes and the laser scanner
#
# The planner of the paper sees the world only through the laser range sensor on the
# robot's control platform (the paper's **Fig. 1**): the detected points $p_j$, $j = 1..n$,
# on the outline of obstacles (its **Fig. 4**). Everything the method computes starts from
# them, first the distance to the nearest one, $\min_j |q_{i-1} - p_j|$, which sets the step
# length $\lambda$ of eq. (2). A beam $j$ at azimuth $\beta_j$ and elevation $\epsilon$ that
# hits at range $r_j$ from the sensor at $(x, y, h)$ with heading $\psi$ gives the point
#
# $$p_j = \begin{pmatrix} x + r_j \cos\epsilon \cos(\psi + \beta_j) \\
# y + r_j \cos\epsilon \sin(\psi + \beta_j) \\ h + r_j \sin\epsilon \end{pmatrix},$$
#
# kept as an obstacle point when its height lies in the robot body's band. This notebook
# follows the data from a scene file to those points:
#
# 1. scene files: presets, `Scene.load`, the collapsed-building generator
#    `generate_building(seed)`, and the two top-down views the planar planner uses
#    (`scene.obstacle_polygons()`, `scene.occupancy_grid()`);
# 2. loading a scene into PyBullet with `load_into_bullet(client, scene)`;
# 3. the laser scanner `LaserScanner` / `ScannerParams`: a planar scan and a multi-layer
#    scan, and `scan.planar_points`, which are the planner's $p_j$.
#
# Notebook 3 accumulates these scans into point clouds. All lengths are metres; the world
# frame is the floor frame (floor corner at the origin, z up, floor top at z = 0).

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
import pybullet as p
from matplotlib.patches import Polygon

from amoeba_bullet.robot import Robot
from amoeba_bullet.scanner import LaserScanner, ScannerParams
from amoeba_bullet.scene import (
    DEFAULT_Z_BAND,
    Scene,
    generate_building,
    load_into_bullet,
    preset_names,
    resolve_scene,
)
from amoeba_bullet.world import World

# %% [markdown]
# ## 1. Scene files
#
# A scene is a YAML file: the floor size, optional boundary walls, start and goal poses,
# walls along polylines, boxes and meshes. Presets are committed under `assets/scenes/`;
# `resolve_scene` accepts a preset name or a file path.

# %%
print("presets:", preset_names())
path = resolve_scene("narrow-passage")
print(path.name)
print("\n".join(path.read_text().splitlines()[:14]))

# %%
scene = Scene.load(path)
print(f"{scene.name}: {scene.size[0]} x {scene.size[1]} m, start {scene.start.xy}, "
      f"goal {scene.goal.xy}")
print(f"{len(scene.walls)} walls, {len(scene.boxes)} boxes, {len(scene.meshes)} mesh file(s)")
print("boxes:", [b.tag for b in scene.boxes])

# %% [markdown]
# The planar planner never sees 3-D geometry. `scene.obstacle_polygons(z_band)` cuts every
# obstacle with the robot body's height band (default `DEFAULT_Z_BAND`, 0.03 to 0.45 m) and
# returns convex 2-D outlines; `scene.occupancy_grid(resolution_m)` rasterises them into a
# boolean grid (row j, column i covers `origin + ([i, i+1], [j, j+1]) * resolution`). The
# slab on four posts (underside at 0.6 m) is above the band: only its posts are obstacles,
# the robot drives under the slab.

# %%
assert DEFAULT_Z_BAND == (0.03, 0.45)  # the band of the text
slab = next(b for b in scene.boxes if b.tag == "overhang_slab")
assert abs(slab.center[2] - slab.size[2] / 2 - 0.6) < 1e-9  # its underside at 0.6 m
assert np.allclose([slab.center[0] - slab.size[0] / 2, slab.center[0] + slab.size[0] / 2,
                    slab.center[1] - slab.size[1] / 2, slab.center[1] + slab.size[1] / 2],
                   [9.0, 11.0, 1.4, 2.6])  # x 9 to 11 m, y 1.4 to 2.6 m
assert ScannerParams().sensor_height_m == 0.42  # the sensor height of the text
walls = scene.walls  # three parts of the wall at x = 7 m, bottom to top
gaps = [walls[i + 1].points[0][1] - walls[i].points[-1][1] for i in range(len(walls) - 1)]
assert np.allclose(gaps, [0.70, 1.50])  # the gap and the doorway of the text below
polygons = scene.obstacle_polygons()
grid, origin, resolution = scene.occupancy_grid(resolution_m=0.05)
print(f"z band {DEFAULT_Z_BAND} m: {len(polygons)} polygons; grid {grid.shape}, "
      f"{resolution} m cells, {grid.mean():.1%} occupied")


def draw_polygons(ax, polys, scene, colour="0.35"):
    for poly in polys:
        ax.add_patch(Polygon(poly, closed=True, facecolor=colour, edgecolor="0.2", lw=0.5))
    ax.plot(*scene.start.xy, "o", ms=9, mfc="w", mec="k", label="start")
    ax.plot(*scene.goal.xy, "*", ms=14, color="gold", mec="k", label="goal")
    ax.set_xlim(0, scene.size[0])
    ax.set_ylim(0, scene.size[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
draw_polygons(axes[0], polygons, scene)
axes[0].set_title("obstacle_polygons()")
axes[0].legend(loc="upper left", fontsize=8)
axes[1].imshow(grid, origin="lower", cmap="Greys", interpolation="nearest",
               extent=(origin[0], origin[0] + grid.shape[1] * resolution,
                       origin[1], origin[1] + grid.shape[0] * resolution))
axes[1].set_title("occupancy_grid(0.05)")
axes[1].set_xlabel("x (m)")
plt.show()

# %% [markdown]
# The wall at x = 7 m has a 0.70 m gap on the straight line from start to goal: only the
# in-line configuration "d" (0.32 m wide) fits through it with the safe distance on both
# sides; "T" (1.08 m wide) must take the 1.5 m doorway at the top.
#
# ### The collapsed-building generator
#
# `generate_building(seed, **params)` makes a reproducible rescue scene: a grid of rooms
# joined by doorways (both shapes fit), "d"-only gaps and gaps nothing fits, with rubble,
# overhead slabs and collapsed walls. It returns the `Scene` and metadata describing every
# gap and which configurations can reach the goal.

# %%
building, meta = generate_building(3)
print(f"{building.name}: {building.size} m, start {building.start.xy}, goal {building.goal.xy}")
print("goal reachable by:", meta.reachable_by)
for gap in meta.gaps:
    print(f"  {gap['kind']:8s} at ({gap['center'][0]:5.2f}, {gap['center'][1]:5.2f}), "
          f"{gap['width_m']:.2f} m wide, fits {gap['fits']}")

# %%
gap_colours = {"doorway": "tab:green", "d_gap": "tab:orange", "narrow": "tab:red"}
fig, ax = plt.subplots(figsize=(10, 6.2))
draw_polygons(ax, building.obstacle_polygons(), building)
for gap in meta.gaps:
    ax.plot(*gap["center"], "o", ms=11, color=gap_colours[gap["kind"]], mec="k")
for kind, colour in gap_colours.items():
    ax.plot([], [], "o", color=colour, mec="k", label=kind)
ax.legend(loc="upper right", fontsize=8)
ax.set_title("generate_building(3): gaps by kind")
plt.show()

# %% [markdown]
# Who can reach the goal is a property of the building, which the generator checks with
# the oracle of notebook 8 (a search over the robot's motion model): `meta.reachable_by`
# lists the shapes that reach it alone ("T", "d") and "any" when a robot that may change
# shape does:

# %%
alone = [name for name in meta.reachable_by if name != "any"]
print(f"reached by a single shape: {alone or 'none'}; by a shape-shifting robot: "
      f"{'any' in meta.reachable_by or bool(alone)}")

# %% [markdown]
# Another seed gives another building; the same seed always gives the same one.
#
# ## 2. Loading a scene into PyBullet
#
# `load_into_bullet(client_id, scene)` creates the floor (a box with its top at z = 0) and
# every static obstacle; boxes and walls become box primitives, meshes concave triangle
# meshes. The `World` is opened without its own floor plane, since the scene brings one.

# %%
world = World(floor=False)
cid = world.client
handle = load_into_bullet(cid, scene)
world.floor_id = handle.floor_id
print(len(handle.body_ids), "obstacle bodies; tags:", sorted(set(handle.tags)))
start_yaw = math.radians(scene.start.yaw_deg)
robot = Robot(world, start_xy=scene.start.xy, start_yaw=start_yaw, configuration="T")
world.step(48)


def render(client, target, distance, yaw, pitch, size=(480, 300)):
    """RGB image (H, W, 3) from a camera orbiting ``target``, PyBullet's TinyRenderer."""
    view = p.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2,
                                               physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(55.0, size[0] / size[1], 0.05, 60.0,
                                        physicsClientId=client)
    _, _, rgba, _, _ = p.getCameraImage(size[0], size[1], view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.reshape(rgba, (size[1], size[0], 4))[:, :, :3]


fig, ax = plt.subplots(figsize=(9, 5.6))
ax.imshow(render(cid, [7.0, 4.0, 0.0], 11.0, -30.0, -50.0))
ax.set_title("narrow-passage in PyBullet, robot at the start in \"T\"")
ax.axis("off")
plt.show()

# %% [markdown]
# ## 3. The laser scanner
#
# `LaserScanner(client_id, params, mount=(body, link))` casts rays with PyBullet's
# `rayTestBatch` from the mount link's frame (x forward, y left, z up). `ScannerParams`
# sets the beams per layer, the layers and their elevations, the range limits, the noise and
# the body band. The robot's own links are looked through, never reported.
#
# A single planar layer at the sensor height (0.42 m):

# %%
planar_scanner = LaserScanner(cid, ScannerParams(beams=360, layers=1, range_max_m=10.0),
                              mount=(robot.body, robot.laser_link))
scan = planar_scanner.scan(time_s=world.sim_time_s)
print(f"ranges {scan.ranges.shape}, {scan.n_points} hits, "
      f"{len(scan.planar_points)} planar points p_j")
print("nearest return per 45-degree sector (m):",
      np.round(scan.sector_min_ranges(8), 2).tolist())

# %%
fig = plt.figure(figsize=(12, 4.6))
ax_polar = fig.add_subplot(1, 2, 1, projection="polar")
ranges = np.where(scan.hit[0], scan.ranges[0], np.nan)
ax_polar.plot(np.radians(scan.azimuth_deg), ranges, ".", ms=3)
ax_polar.set_title("planar scan: range (m) against azimuth\n(0 = robot forward)")
ax_top = fig.add_subplot(1, 2, 2)
draw_polygons(ax_top, polygons, scene, colour="0.8")
ax_top.plot(*scan.planar_points.T, ".", ms=3, color="tab:red", label="p_j")
ax_top.legend(loc="upper left", fontsize=8)
ax_top.set_title("scan.planar_points over the obstacle polygons")
plt.show()

# %% [markdown]
# The planar points lie on the obstacle outlines: these are exactly what the planner
# receives as `Observation.obstacle_points`.
#
# A **multi-layer** scan sees what a single layer misses: rubble lower than the sensor and
# the overhead slab. Each hit is a 3-D world point; only hits whose height lies in the body
# band become planar points p_j, so the floor and the slab's underside are not obstacles.
# The simulation loop uses 10 layers from 45 degrees down to level (shallower beams pass
# over rubble close to the robot); here 10 layers from 20 degrees down to 15 up, to see
# the slab. Range noise is Gaussian and applied only when a `numpy.random.Generator`
# is passed, so a seed reproduces it.
#
# A scanner needs no robot: without a mount, `scan(pose=(x, y, yaw_deg))` casts from that
# floor pose at `sensor_height_m` (0.42 m). We look at the slab from beside its posts.

# %%
layered = ScannerParams(beams=360, layers=10, vertical_fov_deg=(-20.0, 15.0),
                        range_max_m=10.0, noise_std_m=0.01)
free_scanner = LaserScanner(cid, layered)
sensor_pose = (8.3, 2.0, 0.0)  # x m, y m, yaw deg
multi = free_scanner.scan(rng=np.random.default_rng(0), pose=sensor_pose)
z = multi.points_world[:, 2]
z_lo, z_hi = multi.z_band_m
print(f"elevations {np.round(layered.elevations_deg(), 1).tolist()} deg")
print(f"{multi.n_points} hits: {np.sum(z < z_lo)} on the floor, "
      f"{np.sum((z >= z_lo) & (z <= z_hi))} in the body band (p_j), {np.sum(z > z_hi)} above it")
again = free_scanner.scan(rng=np.random.default_rng(0), pose=sensor_pose)
print("same seed, same noisy ranges:", np.array_equal(again.ranges, multi.ranges))

# %%
fig, axes = plt.subplots(1, 2, figsize=(13, 4.4))
sc = axes[0].scatter(multi.points_world[:, 0], multi.points_world[:, 1], c=z, s=2,
                     cmap="viridis", vmin=0.0, vmax=1.5)
fig.colorbar(sc, ax=axes[0], label="z (m)")
axes[0].set_title("multi-layer scan: every hit, coloured by height")
draw_polygons(axes[1], polygons, scene, colour="0.8")
axes[1].plot(*multi.planar_points.T, ".", ms=2, color="tab:red", label="p_j (in band)")
axes[1].plot(*sensor_pose[:2], "s", color="tab:blue", ms=6, label="sensor")
axes[1].legend(loc="upper left", fontsize=8)
axes[1].set_title("the planar points of the same scan")
for ax in axes:
    ax.set_xlim(0, scene.size[0])
    ax.set_ylim(0, scene.size[1])
    ax.set_aspect("equal")
plt.show()

# %% [markdown]
# On the left, the slab (x 9 to 11 m, y 1.4 to 2.6 m) shows up at about 0.6 m and the walls
# up to their top; on the right only the posts, walls and rubble in the band remain.

# %%
world.close()

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** How many cells of the 5 cm occupancy grid of `narrow-passage` are free
# (not occupied)? Compute it from `grid`.

# %%
def check_free_cells(answer):
    """Exercise 1: the number of free cells of narrow-passage's 0.05 m occupancy grid."""
    if answer is None:
        print("check_free_cells: not answered yet")
        return
    cells, _, _ = Scene.load(resolve_scene("narrow-passage")).occupancy_grid(resolution_m=0.05)
    expected = int(np.count_nonzero(~cells))
    assert int(answer) == expected, (
        f"{answer} is not it: the grid has {cells.size} cells, True where occupied")
    print("check_free_cells: correct")


answer = None  # your answer
check_free_cells(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = int(np.count_nonzero(~grid))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = int(np.count_nonzero(~grid))
check_free_cells(answer)

# %% [markdown]
# **Exercise 2.** Of the hits of the multi-layer scan `multi`, how many become planar points
# $p_j$ (their height inside the body band)? Count them from `multi.points_world` and
# `multi.z_band_m`, not from `multi.planar_points`.

# %%
def check_planar_points(answer):
    """Exercise 2: the number of the multi-layer scan's hits in the body band."""
    if answer is None:
        print("check_planar_points: not answered yet")
        return
    assert int(answer) == len(multi.planar_points), (
        f"{answer} is not it: {multi.n_points} hits in all, some on the floor, some above")
    print("check_planar_points: correct")


answer = None  # your answer
check_planar_points(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# z = multi.points_world[:, 2]
# answer = int(np.count_nonzero((z >= multi.z_band_m[0]) & (z <= multi.z_band_m[1])))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
z = multi.points_world[:, 2]
answer = int(np.count_nonzero((z >= multi.z_band_m[0]) & (z <= multi.z_band_m[1])))
check_planar_points(answer)


# %% [markdown]
# ## What to try next
#
# - Generate other buildings (`generate_building(seed, rooms=(4, 2), rubble_density=0.4)`)
#   and find one whose goal both shapes can reach (`meta.reachable_by`). The CLI writes
#   one with its top-down picture: `amoeba-bullet scene --help`.
# - Write your own scene YAML (walls, boxes, a mesh), `Scene.load` it and check it with
#   `scene.obstacle_polygons()` before driving into it.
# - Change the body band (`scene.obstacle_polygons(z_band=(0.03, 0.8))`): the slab turns
#   into an obstacle, as for a taller robot.
# - Add noise (`ScannerParams(noise_std_m=0.05)`) and see how the planar points spread.
#   `amoeba-bullet scan --help` does the same from the command line.
# - Next notebook: many scans along a drive, as one point cloud.
