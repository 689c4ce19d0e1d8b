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
# # 3. Point clouds: many scans, one map of points
#
# One scan (notebook 2) shows what the robot sees from one pose. Driving, the robot scans
# again and again; each scan's world points, expressed in the floor frame with the pose
# the robot had when it took it,
#
# $$P = \bigcup_{k} \{\, p_{k,j} \,\}, \qquad p_{k,j} = T_k\, s_{k,j},$$
#
# ($T_k$ the laser link's pose at scan $k$, $s_{k,j}$ the hit in the sensor frame) make one
# point cloud of the scene, the raw material of a map (the paper's planner uses only the
# latest scan's planar points $p_j$ of its **Fig. 4**; a mapping planner keeps them all).
# A voxel grid of side $v$ keeps one point per occupied cube,
#
# $$\text{cube}(p) = \left(\lfloor p_x / v \rfloor, \lfloor p_y / v \rfloor,
# \lfloor p_z / v \rfloor\right),$$
#
# the centroid of the points in it. This notebook teaches `pointcloud.accumulate_scans`,
# `voxel_downsample`, and `write_cloud` / `read_cloud` (PLY and PCD files, via open3d), on
# a drive in the `narrow-passage` scene.

# %%
import os
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from amoeba_bullet import pointcloud
from amoeba_bullet.robot import Robot
from amoeba_bullet.scanner import LaserScanner, ScannerParams
from amoeba_bullet.scene import Scene, load_into_bullet, resolve_scene
from amoeba_bullet.world import World

# %% [markdown]
# ## 1. A drive with a scanner
#
# The scene and the 10-layer scanner of notebook 2, the robot in "T" at the start.

# %%
scene = Scene.load(resolve_scene("narrow-passage"))
world = World(floor=False)
cid = world.client
handle = load_into_bullet(cid, scene)
world.floor_id = handle.floor_id
robot = Robot(world, start_xy=scene.start.xy, start_yaw=np.radians(scene.start.yaw_deg),
              configuration="T")
world.step(48)
layered = ScannerParams(beams=360, layers=10, vertical_fov_deg=(-20.0, 15.0),
                        range_max_m=10.0, noise_std_m=0.01)

# %% [markdown]
# ## 2. Accumulating the scans
#
# The robot drives from the start towards the gap in the wall while a scanner on its
# laser link runs at 2 Hz (a callback on
# `robot.on_control`, called at 60 Hz). `pointcloud.accumulate_scans` joins the world points
# into one `Cloud` (points (N, 3), `scan_index`, `time_s`); `voxel_downsample` keeps one
# point per cube (the centroid); `write_cloud` / `read_cloud` store it as binary PLY
# (float64, lossless) or PCD (float32) with the extra fields, via open3d.

# %%
scans = []
ticks = []


def scan_at_2_hz(r):
    """Called at every control update (60 Hz): scan at every 30th, 2 Hz."""
    ticks.append(1)
    if len(ticks) % 30 == 0:
        scans.append(multi_scanner.scan(time_s=r.world.sim_time_s))


multi_scanner = LaserScanner(cid, layered, mount=(robot.body, robot.laser_link))
robot.on_control.append(scan_at_2_hz)
t0 = world.sim_time_s
print(robot.drive_to((5.8, 4.0)))  # straight ahead, towards the gap in the wall
robot.on_control.clear()
print(f"{len(scans)} scans in {world.sim_time_s - t0:.1f} s of simulated time; "
      f"robot now at {np.round(robot.pose()[:2], 2).tolist()}")

cloud = pointcloud.accumulate_scans(scans)
small = pointcloud.voxel_downsample(cloud, voxel_m=0.05)
print(f"accumulated {len(cloud)} points; {len(small)} after a 5 cm voxel grid")

assert robot.drive_params.control_rate_hz == 60  # the 60 Hz of the text

# %% [markdown]
# ## 3. Files: PLY and PCD

# %%
with tempfile.TemporaryDirectory() as tmp:
    for name in ("cloud.ply", "cloud.pcd"):
        out = pointcloud.write_cloud(small, Path(tmp) / name)
        back = pointcloud.read_cloud(out)
        error = np.abs(back.points - small.points).max()
        print(f"{name}: {out.stat().st_size / 1024:.0f} KiB, {len(back)} points read back, "
              f"largest coordinate change {error:.1e} m, "
              f"scan_index kept: {np.array_equal(back.scan_index, small.scan_index)}")

# %% [markdown]
# PLY stores float64 coordinates, so they come back unchanged; PCD stores the usual float32,
# which rounds them to about a micrometre. Both files open in PCL's `pcl_viewer` and open3d,
# the PLY in CloudCompare (its PCD reader is a plugin that not every build has).

# %% [markdown]
# ## 4. Looking at the cloud
#
# In a running notebook with plotly the downsampled cloud is an interactive 3-D view
# (turn it with the mouse); executed headless, and always below, matplotlib draws it.

# %%
keep = small.points[:, 2] > 0.05  # leave out the floor returns
if os.environ.get("AMOEBA_HEADLESS") != "1":
    try:
        import plotly.graph_objects as go
    except ImportError:
        go = None
    if go is not None:
        go.Figure(go.Scatter3d(x=small.points[keep, 0], y=small.points[keep, 1],
                               z=small.points[keep, 2], mode="markers",
                               marker={"size": 1.5, "color": small.points[keep, 2]})).show()

# %%
fig = plt.figure(figsize=(12, 5))
ax3d = fig.add_subplot(1, 2, 1, projection="3d")
ax3d.scatter(*small.points[keep].T, c=small.points[keep, 2], s=1, cmap="viridis")
ax3d.set_title("downsampled cloud (floor hidden)")
ax3d.set_xlabel("x (m)")
ax3d.set_ylabel("y (m)")
ax3d.set_zlabel("z (m)")
ax3d.view_init(elev=35, azim=-120)
ax2 = fig.add_subplot(1, 2, 2)
sc = ax2.scatter(small.points[keep, 0], small.points[keep, 1], c=small.scan_index[keep], s=1,
                 cmap="plasma")
fig.colorbar(sc, ax=ax2, label="scan_index")
ax2.set_aspect("equal")
ax2.set_title("top view, by the last scan that saw each voxel")
plt.show()

# %%
world.close()

# %% [markdown]
# ## Exercises
#
# Replace `None` by your answer and run the cell; the solutions are folded underneath.
#
# **Exercise 1.** How many points does the accumulated `cloud` keep on a 10 cm voxel grid?

# %%
def check_voxel_count(answer):
    """Exercise 1: the points of `cloud` after a 0.1 m voxel grid."""
    if answer is None:
        print("check_voxel_count: not answered yet")
        return
    expected = len(pointcloud.voxel_downsample(cloud, voxel_m=0.1))
    assert int(answer) == expected, (
        f"{answer}: the 5 cm grid kept {len(small)}; a coarser grid keeps fewer")
    print("check_voxel_count: correct")


answer = None  # your answer
check_voxel_count(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = len(pointcloud.voxel_downsample(cloud, voxel_m=0.1))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = len(pointcloud.voxel_downsample(cloud, voxel_m=0.1))
check_voxel_count(answer)

# %% [markdown]
# **Exercise 2.** How many scans went into `cloud`? Read it from the cloud's own fields,
# not from `scans`.

# %%
def check_scan_count(answer):
    """Exercise 2: the number of scans accumulated into `cloud`."""
    if answer is None:
        print("check_scan_count: not answered yet")
        return
    assert int(answer) == len(scans), (
        f"{answer}: every point carries the index of the scan that saw it (scan_index)")
    print("check_scan_count: correct")


answer = None  # your answer
check_scan_count(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = len(np.unique(cloud.scan_index))
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = len(np.unique(cloud.scan_index))
check_scan_count(answer)

# %% [markdown]
# ## What to try next
#
# - Scan at 5 Hz instead of 2 Hz (every 12th control update): how many more points, and
#   how many after the voxel grid?
# - Drive through the gap in "d" (notebook 5) while scanning, and look at the room behind
#   the wall in the cloud.
# - Write the cloud with `write_cloud(small, "cloud.ply")` and open it in CloudCompare or
#   with `open3d.visualization.draw_geometries`. `amoeba-bullet export-cloud --help` records
#   the scans of a whole simulated run.
# - Next notebook: the planning method, starting with Reaching The Goal.
