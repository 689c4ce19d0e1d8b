# A Fig. 9-like test scene: a straight line from start to goal meets a 0.70 m gap that only
# the narrow configuration "d" (0.32 m wide) fits; "T" (1.08 m wide) must detour through the
# 1.50 m doorway at the top. A slab on posts (underside 0.6 m) is an overhang the robot
# passes under; rocks.obj holds two convex concrete chunks.
name: narrow-passage
description: wall with a d-only gap on the direct line and a T doorway as a detour
size: [14.0, 8.0]
boundary: {height: 1.5, thickness: 0.2}
start: {xy: [2.0, 4.0], yaw_deg: 0.0}
goal: {xy: [12.0, 4.0], yaw_deg: 0.0}
walls:
  - {points: [[7.0, 0.2], [7.0, 3.65]], thickness: 0.2, height: 1.5}
  - {points: [[7.0, 4.35], [7.0, 5.9]], thickness: 0.2, height: 1.5}
  - {points: [[7.0, 7.4], [7.0, 7.8]], thickness: 0.2, height: 1.5}
boxes:
  - {center: [4.0, 1.5, 0.1], size: [0.41, 0.2, 0.2], yaw_deg: 20.0, tag: cinder_block}
  - {center: [4.6, 6.2, 0.025], size: [1.8, 0.1, 0.05], yaw_deg: -35.0, tag: lumber}
  - {center: [10.0, 2.0, 0.66], size: [2.0, 1.2, 0.12], yaw_deg: 0.0, tag: overhang_slab}
  - {center: [9.15, 1.55, 0.3], size: [0.2, 0.2, 0.6], yaw_deg: 0.0, tag: post}
  - {center: [9.15, 2.45, 0.3], size: [0.2, 0.2, 0.6], yaw_deg: 0.0, tag: post}
  - {center: [10.85, 1.55, 0.3], size: [0.2, 0.2, 0.6], yaw_deg: 0.0, tag: post}
  - {center: [10.85, 2.45, 0.3], size: [0.2, 0.2, 0.6], yaw_deg: 0.0, tag: post}
meshes:
  - {file: rocks.obj, position: [0.0, 0.0, 0.0], yaw_deg: 0.0, scale: 1.0, tag: concrete, obstacles: hull}
