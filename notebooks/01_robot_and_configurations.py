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
# # 1. The robot AMOEBA-I and its nine configurations
#
# AMOEBA-I is a three-module shape-shifting rescue robot: a centre module carrying the
# control platform and the laser range sensor, and a front and a rear module, each tracked,
# linked to the centre one by an arm with two joints. By turning the four arm joints the
# robot takes one of nine configurations. The path planning method of the paper uses two of
# them most: **"T"**, the ordinary travelling shape (modules side by side), and **"d"**,
# the in-line shape that passes a narrow space where "T" cannot.
#
# The paper shows the robot in its **Fig. 1** and the two configurations in **Fig. 2**; the
# binary codes of **Table I** (the Reconfiguration Memory's C_mi: "T" = 00, "d" = 01) name
# the shapes. The planner sees a configuration X only as its rectangle $R_X$ of length $l_X$
# and width $b_X$; the method needs only $b_d < b_T$, so that "d" fits where "T" does not.
#
# This notebook teaches:
#
# 1. the robot model: the one parameter set `RobotGeometry` and the URDF generated from it;
# 2. the nine configurations: names, binary codes (used by the Reconfiguration Memory),
#    joint angles, and the footprint rectangles R_X computed by forward kinematics;
# 3. actuating a reconfiguration "T" -> "d" in PyBullet physics with the joint motors, and
#    plotting the joint angles against time;
# 4. rendering the robot headless with PyBullet's TinyRenderer;
# 5. driving: `drive_to`, `turn_to` and the raw track command `set_twist`.
#
# Everything runs headless (PyBullet `DIRECT` mode) and is deterministic.

# %%
import base64
import io
import math

import imageio.v2 as imageio
import matplotlib.pyplot as plt
import numpy as np
import pybullet as p
from IPython.display import HTML, display
from matplotlib.patches import Polygon, Rectangle

from amoeba_bullet.configurations import default_catalogue
from amoeba_bullet.robot import Robot
from amoeba_bullet.robot_model import ARM_JOINTS, MODULES, URDF_PATH, RobotGeometry
from amoeba_bullet.world import World

# %% [markdown]
# ## 1. The robot model
#
# The paper gives no dimensions. The project states every size, mass and limit once, in the
# frozen dataclass `RobotGeometry`; the URDF in `urdf/amoeba_i.urdf` is generated from it
# (`python -m amoeba_bullet.robot_model` regenerates it). Lengths are metres, masses
# kilograms, angles radians.

# %%
geometry = RobotGeometry()
for name in ("module_length", "module_width", "module_mass", "wheel_radius",
             "wheels_per_side", "arm_length", "arm_joint_limit", "arm_joint_speed",
             "laser_height"):
    print(f"{name:18s} {getattr(geometry, name)}")
print("arm joints:", ARM_JOINTS)
print("modules:   ", MODULES)
print("URDF:      ", URDF_PATH.relative_to(URDF_PATH.parents[1]))

# %% [markdown]
# The tracks are modelled by road wheels (spheres under velocity control), three per side on
# each module. Every link of the URDF:

# %%
urdf_text = URDF_PATH.read_text()
links = [line.split('"')[1] for line in urdf_text.splitlines() if "<link name=" in line]
wheels = [name for name in links if "_wheel_" in name]
print(len(links), "links, of which", len(wheels), "road wheels")
print([name for name in links if "_wheel_" not in name])

# %% [markdown]
# ## 2. The nine configurations
#
# `default_catalogue()` builds the catalogue from the committed URDF. Each configuration has
# a name, a binary code (the paper fixes "T" = 00 and "d" = 01; the others continue the
# binary count), four joint targets, and a footprint: the bounding rectangle of the
# collision boxes in the centre module's frame, computed by forward kinematics. That
# rectangle is the planner's simplified shape R_X (length along the robot's x axis, width
# along y, centre offset from the centre module's origin).

# %%
catalogue = default_catalogue()
print(f"{'name':4s} {'code':>5s}  {'joint angles (deg)':28s} {'length':>7s} {'width':>6s}"
      "  offset (m)")
for cfg in catalogue:
    fp = cfg.footprint
    angles = " ".join(f"{a:6.1f}" for a in np.degrees(cfg.joint_vector()))
    print(f"{cfg.name:4s} {cfg.code:>5s}  {angles:28s} {fp.length_m:7.3f} {fp.width_m:6.3f}"
          f"  ({fp.offset_m[0]:+.3f}, {fp.offset_m[1]:+.3f})")

# %% [markdown]
# "T" is 1.08 m wide and 0.67 m long; "d" is only 0.32 m wide (one module) but 2.56 m long.
# So $b_d < b_T$, as the paper requires: "d" passes gaps "T" cannot (the cell below checks
# these numbers against the catalogue).

# %%
fp_T, fp_d = catalogue["T"].footprint, catalogue["d"].footprint
assert (round(fp_T.width_m, 2), round(fp_T.length_m, 2)) == (1.08, 0.67)
assert (round(fp_d.width_m, 2), round(fp_d.length_m, 2)) == (0.32, 2.56)
assert fp_d.width_m < fp_T.width_m  # b_d < b_T

# %% [markdown]
# `catalogue.part_outlines(q)` gives the top-view corner polygon of every hull and arm box
# at arm angles `q`. Drawing them for the nine joint vectors, with the footprint rectangle
# dashed (the robot's heading is +x, the centre module's origin is the cross):

# %%
colours = {"centre_module": "tab:orange", "front_module": "tab:blue",
           "rear_module": "tab:green", "front_arm": "0.4", "rear_arm": "0.4",
           "control_platform": "tab:purple"}
fig, axes = plt.subplots(3, 3, figsize=(10, 10))
for ax, cfg in zip(axes.ravel(), catalogue, strict=True):
    for link, corners in catalogue.part_outlines(cfg.joint_vector()).items():
        ax.add_patch(Polygon(corners, closed=True, facecolor=colours.get(link, "0.7"),
                             edgecolor="k", lw=0.6, alpha=0.85))
    fp = cfg.footprint
    ax.add_patch(Rectangle((fp.offset_m[0] - fp.length_m / 2, fp.offset_m[1] - fp.width_m / 2),
                           fp.length_m, fp.width_m, fill=False, ls="--", ec="crimson"))
    ax.plot(0, 0, "k+", ms=10)
    ax.annotate("", xy=(0.35, 0), xytext=(0, 0), arrowprops={"arrowstyle": "->"})
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-1.0, 1.0)
    ax.set_aspect("equal")
    ax.set_title(f'"{cfg.name}" (code {cfg.code}): {fp.length_m:.2f} x {fp.width_m:.2f} m',
                 fontsize=10)
fig.suptitle("Top views of the nine configurations (dashed: footprint $R_X$)")
fig.tight_layout()
plt.show()

# %% [markdown]
# Going from one configuration to another is not a straight line in joint space: a folded
# end module could sweep through the centre module. `catalogue.transition(q, name)` returns
# self-collision-free joint waypoints (the arm that unfolds moves first; if needed, the
# robot passes through the in-line shape "d").

# %%
for start, goal in (("T", "d"), ("d", "T"), ("T", "Tm")):
    waypoints = catalogue.transition(catalogue[start].joint_vector(), goal)
    print(f"{start} -> {goal}:", [np.round(np.degrees(w)).tolist() for w in waypoints])

# %% [markdown]
# ## 3. A reconfiguration in physics
#
# `World()` opens a headless PyBullet client (`world.client` is its id; every PyBullet call
# below passes it) with gravity, a fixed time step (printed below) and a floor plane. `Robot(world,
# configuration="T")` loads the URDF and places the joints in "T" once, before the first
# step. After that, shapes change only through `robot.reconfigure(name)`, which drives the
# four arm joints with their (torque and speed limited) motors while the simulation steps.
#
# `robot.on_control` is a list of callbacks called at every control update (60 Hz); we use
# one to log the arm angles against simulated time.

# %%
world = World()
cid = world.client
robot = Robot(world, start_xy=(0.0, 0.0), configuration="T")
world.step(48)  # let the robot settle on its road wheels
print("spawned in", robot.configuration, "pose", np.round(robot.pose(), 3))
print(f"physics at {1 / world.params.time_step_s:.0f} Hz, control updates at "
      f"{robot.drive_params.control_rate_hz:.0f} Hz")
assert robot.drive_params.control_rate_hz == 60  # the 60 Hz of the text


def render(world, target, distance=2.8, yaw=35.0, pitch=-40.0, size=(400, 300)):
    """An RGB image (H, W, 3) of the world from a camera orbiting ``target``, TinyRenderer."""
    view = p.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2,
                                               physicsClientId=world.client)
    proj = p.computeProjectionMatrixFOV(55.0, size[0] / size[1], 0.05, 50.0,
                                        physicsClientId=world.client)
    _, _, rgba, _, _ = p.getCameraImage(size[0], size[1], view, proj,
                                        renderer=p.ER_TINY_RENDERER,
                                        physicsClientId=world.client)
    return np.reshape(rgba, (size[1], size[0], 4))[:, :, :3]


image_T = render(world, [0.0, 0.0, 0.1])

log_t, log_q, frames = [], [], []
FILM_EVERY = 48  # control updates between two frames (0.8 s at 60 Hz)


def log_and_film(r):
    """Log the arm angles at every control update; film a small frame every FILM_EVERY."""
    if len(log_t) % FILM_EVERY == 0:
        frames.append(render(r.world, [0.0, 0.0, 0.1], size=(160, 120)))
    log_t.append(r.world.sim_time_s)
    log_q.append(r.arm_angles().copy())


robot.on_control.append(log_and_film)
result = robot.reconfigure("d")
frames.append(render(world, [0.0, 0.0, 0.1], size=(160, 120)))
print(result)
print("now in", robot.configuration)

# %%
joint_log = np.array(log_q)
fig, ax = plt.subplots(figsize=(8, 3.5))
for i, joint in enumerate(ARM_JOINTS):
    ax.plot(log_t, np.degrees(joint_log[:, i]), label=joint, lw=2, ls="-" if i % 2 else "--")
ax.set_xlabel("simulated time (s)")
ax.set_ylabel("joint angle (deg)")
ax.set_title('Reconfiguration "T" -> "d" with the joint motors')
ax.grid(alpha=0.3)
ax.legend()
plt.show()
rate = np.abs(np.diff(joint_log, axis=0)).max() * robot.drive_params.control_rate_hz
print(f"fastest joint motion {rate:.2f} rad/s (limit {geometry.arm_joint_speed} rad/s)")

# %% [markdown]
# The front arm unfolds first, then the rear one. Each joint moves at about its speed limit
# (0.6 rad/s; the set-points move at 95 % of it), so 90 degrees take about 2.75 s per arm:
# the whole change lasts about 5.5 s of simulated time (checked here). The film, one frame
# every 0.8 s of simulated time:

# %%
t_reconfigure = result.duration_s
assert result.reached and abs(t_reconfigure - 5.5) < 0.3, t_reconfigure
per_arm_s = (math.pi / 2) / (0.95 * geometry.arm_joint_speed)
assert geometry.arm_joint_speed == 0.6 and abs(per_arm_s - 2.75) < 0.01  # the text's numbers
frame_s = FILM_EVERY / robot.drive_params.control_rate_hz
fig, axes = plt.subplots(1, len(frames), figsize=(1.6 * len(frames), 1.5))
for i, (ax, frame) in enumerate(zip(axes, frames, strict=True)):
    ax.imshow(frame)
    ax.set_title(f"{min(i * frame_s, t_reconfigure):.1f} s", fontsize=8)
    ax.axis("off")
fig.suptitle('"T" -> "d" in physics, frame by frame', fontsize=10)
plt.show()

# %% [markdown]
# The same frames as an animation (a GIF, embedded as HTML so that the book and the
# repository's notebook viewer show it too):

# %%
buffer = io.BytesIO()
imageio.mimsave(buffer, frames, format="GIF", duration=0.4, loop=0)
gif = base64.b64encode(buffer.getvalue()).decode()
display(HTML(f'<img src="data:image/gif;base64,{gif}" alt="T to d in physics, animated">'))

# %% [markdown]
# The footprint measured in physics (from the link poses PyBullet reports) agrees with the
# one forward kinematics gave:

# %%
measured = robot.measured_footprint()
print(f"measured footprint {measured.length_m:.3f} x {measured.width_m:.3f} m; "
      f"catalogue {catalogue['d'].footprint.length_m:.3f} x "
      f"{catalogue['d'].footprint.width_m:.3f} m")

# %% [markdown]
# ## 4. Rendering the robot in two configurations
#
# `pybullet.getCameraImage(..., renderer=ER_TINY_RENDERER)` is the CPU renderer; it works
# without a display or GPU. The three module hulls are orange; the grey box on the centre
# module is the control platform, with the laser (blue) on top.

# %%
image_d = render(world, [0.0, 0.0, 0.1])
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for ax, img, name in zip(axes, (image_T, image_d), ("T", "d"), strict=True):
    ax.imshow(img)
    ax.set_title(f'configuration "{name}"')
    ax.axis("off")
plt.show()

# %% [markdown]
# ## 5. Driving
#
# The tracks are skid-steered: `robot.set_twist(v, w)` maps a body twist (forward speed
# m/s, yaw rate rad/s) to the speed of every road wheel of the current shape. Skid-steer
# turning in a physics engine is far from ideal kinematics, so `drive_to(xy)` and
# `turn_to(yaw)` close the loop on the measured pose. Here, back in "T": drive 2 m ahead,
# turn to face +y, then command a raw twist for two seconds.

# %%
robot.on_control.clear()  # stop logging joint angles
robot.reconfigure("T")
trace = []
robot.on_control.append(lambda r: trace.append(r.pose()))

drive = robot.drive_to((2.0, 0.0))
print("drive_to:", drive)
turn = robot.turn_to(math.pi / 2)
print("turn_to: ", turn)

x0, y0, yaw0 = robot.pose()
V, W, TWIST_S = 0.3, 0.3, 2.0  # 0.3 m/s forward, 0.3 rad/s to the left, for 2 s
steps = round(1.0 / (world.params.time_step_s * robot.drive_params.control_rate_hz))
t_end = world.sim_time_s + TWIST_S
robot.set_twist(V, W)
while world.sim_time_s < t_end - 1e-9:  # one control update at a time
    world.step(steps)
    trace.append(robot.pose())
robot.stop()
x1, y1, yaw1 = robot.pose()
ideal_m, ideal_rad = V * TWIST_S, W * TWIST_S  # arc length and angle of an ideal drive
turn_ratio = math.remainder(yaw1 - yaw0, 2 * math.pi) / ideal_rad
print(f"set_twist for {TWIST_S:.0f} s: moved {math.hypot(x1 - x0, y1 - y0):.2f} m "
      f"(ideal arc {ideal_m:.2f} m), turned {math.degrees(yaw1 - yaw0):.1f} deg "
      f"(ideal {math.degrees(ideal_rad):.1f} deg): {turn_ratio:.0%} of the ideal angle")

# %% [markdown]
# The open-loop twist shows why the followers close the loop: skid-steered tracks slip
# sideways while turning, so the robot does not follow the ideal differential drive's arc
# (the turned angle against the ideal one is printed above); `drive_to` and `turn_to`
# correct for it from the measured pose.

# %%
trace = np.array(trace)
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(trace[:, 0], trace[:, 1], lw=2)
step = max(len(trace) // 15, 1)
ax.quiver(trace[::step, 0], trace[::step, 1], np.cos(trace[::step, 2]),
          np.sin(trace[::step, 2]), angles="xy", scale=18, width=0.004, color="tab:red")
ax.set_aspect("equal")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.set_title("Base trajectory: drive_to, turn_to, set_twist (arrows: heading)")
ax.grid(alpha=0.3)
plt.show()

# %%
world.close()

# %% [markdown]
# ## Exercises
#
# Each exercise: replace `None` by your answer and run the cell; the check says whether it
# is right. The solutions are folded under each exercise.
#
# **Exercise 1.** How wide is "d" (its footprint width $b_d$, in metres)? Read it from
# `catalogue`, do not type the number.

# %%
def check_d_width(answer):
    """Exercise 1: b_d, the width of "d"'s footprint in metres."""
    if answer is None:
        print("check_d_width: not answered yet")
        return
    expected = default_catalogue()["d"].footprint.width_m
    assert abs(float(answer) - expected) < 1e-3, (
        f"{answer} m is not the width of \"d\": look at catalogue['d'].footprint")
    print("check_d_width: correct")


answer = None  # your answer
check_d_width(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = catalogue["d"].footprint.width_m
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = catalogue["d"].footprint.width_m
check_d_width(answer)

# %% [markdown]
# **Exercise 2.** Which configuration has the widest footprint $R_X$ of all nine? Give its
# name. (It is not the travelling shape.)

# %%
def check_widest(answer):
    """Exercise 2: the name of the configuration whose footprint is widest."""
    if answer is None:
        print("check_widest: not answered yet")
        return
    widths = {cfg.name: cfg.footprint.width_m for cfg in default_catalogue()}
    assert answer in widths, f"{answer!r} is not one of the nine names {sorted(widths)}"
    best = max(widths, key=widths.get)
    assert answer == best, f'"{answer}" is {widths[answer]:.2f} m wide; another is wider'
    print("check_widest: correct")


answer = None  # your answer
check_widest(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = max(catalogue, key=lambda cfg: cfg.footprint.width_m).name
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = max(catalogue, key=lambda cfg: cfg.footprint.width_m).name
check_widest(answer)

# %% [markdown]
# **Exercise 3.** Predict, without physics, how long "T" -> "d" takes (in seconds): the two
# arms move one after the other, each of their joints turns 90 degrees, and the set-points
# move at 95 % of `geometry.arm_joint_speed`. The check compares with the physics.

# %%
def check_reconfiguration_time(answer):
    """Exercise 3: the duration of "T" -> "d", in seconds, within 0.3 s of the physics."""
    if answer is None:
        print("check_reconfiguration_time: not answered yet")
        return
    assert abs(float(answer) - t_reconfigure) < 0.3, (
        f"{answer} s; the motors took {t_reconfigure:.2f} s: two arms, one after the other")
    print("check_reconfiguration_time: correct")


answer = None  # your answer
check_reconfiguration_time(answer)

# %% [markdown]
# <details><summary>Solution</summary>
#
# ```python
# answer = 2 * (math.pi / 2) / (0.95 * geometry.arm_joint_speed)
# ```
#
# </details>

# %% tags=["solution", "hide-input"]
answer = 2 * (math.pi / 2) / (0.95 * geometry.arm_joint_speed)
check_reconfiguration_time(answer)

# %% [markdown]
# ## What to try next
#
# - Reconfigure into every other configuration (`robot.reconfigure("pL")`, `"C"`, `"S"`...)
#   and compare `robot.measured_footprint()` with `catalogue[name].footprint`. The CLI does
#   this for all nine: `amoeba-bullet configs --actuate --json`.
# - Change a size in `RobotGeometry` (say `arm_length`), write a URDF to a temporary file
#   with `amoeba_bullet.robot_model.write_urdf(path, geometry)` and build a
#   `ConfigurationCatalogue(path)`: how do the footprints change?
# - Put a box next to the robot (`p.createMultiBody` with a `GEOM_BOX` shape, passing
#   `physicsClientId`) and reconfigure into it: `result.reached` is False and
#   `result.reason` names what blocked the move.
# - Drive the robot in "d" and compare how well `turn_to` works for a 2.56 m long shape.
# - Next notebook: scenes and the laser scanner.
