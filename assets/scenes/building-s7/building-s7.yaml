name: building-s7
description: collapsed building, seed 7 (amoeba-bullet scene generate)
size: [20.0, 12.0]
boundary: {height: 1.8, thickness: 0.2}
start:
  xy: [5.42, 7.975]
  yaw_deg: 0.0
goal:
  xy: [15.217, 9.405]
  yaw_deg: 0.0
walls:
- points:
  - [6.6667, 0.2]
  - [6.6667, 0.7166]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.6667, 2.466]
  - [6.6667, 6.1]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.3333, 0.2]
  - [13.3333, 3.2279]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.3333, 4.9565]
  - [13.3333, 6.1]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.6667, 5.9]
  - [6.6667, 7.6686]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.6667, 8.3824]
  - [6.6667, 11.8]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.3333, 5.9]
  - [13.3333, 7.4839]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.3333, 8.1313]
  - [13.3333, 11.8]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [0.2, 6.0]
  - [2.6116, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [4.1896, 6.0]
  - [6.5667, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.7667, 6.0]
  - [12.5031, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [12.7097, 6.0]
  - [13.2333, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.4333, 6.0]
  - [16.204, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [17.9212, 6.0]
  - [19.8, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
boxes:
- center: [4.4124, 0.6849, 0.5666]
  size: [1.6285, 1.1574, 0.12]
  yaw_deg: 90.0
  pitch_deg: 44.0891
  color: [0.55, 0.57, 0.62]
  tag: slab
- center: [8.2099, 8.0772, 0.6095]
  size: [2.0113, 1.1484, 0.12]
  yaw_deg: 34.5658
  color: [0.55, 0.57, 0.62]
  tag: overhang_slab
- center: [8.6738, 8.912, 0.2748]
  size: [0.2, 0.2, 0.5495]
  yaw_deg: 34.5658
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [9.1552, 8.2133, 0.2748]
  size: [0.2, 0.2, 0.5495]
  yaw_deg: 34.5658
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [7.2646, 7.9411, 0.2748]
  size: [0.2, 0.2, 0.5495]
  yaw_deg: 34.5658
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [7.746, 7.2424, 0.2748]
  size: [0.2, 0.2, 0.5495]
  yaw_deg: 34.5658
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [2.4395, 11.3148, 0.6575]
  size: [1.7605, 1.0848, 0.12]
  yaw_deg: -90.0
  pitch_deg: 48.3283
  color: [0.55, 0.57, 0.62]
  tag: slab
- center: [1.0147, 8.2557, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -110.7131
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [9.8895, 8.4992, 0.025]
  size: [1.2604, 0.1, 0.05]
  yaw_deg: 66.1264
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [16.0475, 2.5491, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -29.1947
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [15.1644, 8.224, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 162.7342
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [7.6593, 9.1236, 0.025]
  size: [0.7357, 0.1, 0.05]
  yaw_deg: 152.1934
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [15.571, 3.3991, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -36.6208
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [7.9725, 9.1824, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -112.4988
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [2.9187, 3.3798, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 64.0345
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.964, 4.1745, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 96.0693
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [1.8711, 8.4845, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 58.4806
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.5357, 9.3371, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 119.806
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [17.0503, 8.0453, 0.025]
  size: [0.671, 0.1, 0.05]
  yaw_deg: -28.8825
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [11.0574, 4.0211, 0.025]
  size: [1.3081, 0.1, 0.05]
  yaw_deg: 79.7905
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [7.7796, 8.9828, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 93.7344
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.6586, 9.0446, 0.025]
  size: [0.6842, 0.1, 0.05]
  yaw_deg: 149.3841
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [5.1758, 4.6589, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -12.5772
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [1.0052, 7.5108, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 157.1915
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [9.3637, 8.6467, 0.025]
  size: [1.5676, 0.1, 0.05]
  yaw_deg: 79.3601
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [15.9796, 2.9638, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 33.5622
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.0488, 4.4372, 0.025]
  size: [1.3062, 0.1, 0.05]
  yaw_deg: 87.9452
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [8.012, 9.2061, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 117.6548
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [1.9921, 5.0066, 0.025]
  size: [0.6729, 0.1, 0.05]
  yaw_deg: 76.6407
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [16.9038, 2.1732, 0.025]
  size: [1.8501, 0.1, 0.05]
  yaw_deg: 59.306
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [0.6306, 7.9733, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -74.548
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.7499, 8.3955, 0.025]
  size: [1.4483, 0.1, 0.05]
  yaw_deg: 96.4479
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [3.7909, 3.6248, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 74.3504
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [15.8035, 2.9506, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -9.2347
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [15.7412, 8.0354, 0.05]
  size: [0.7644, 0.1, 0.05]
  yaw_deg: 124.7838
  roll_deg: 90.0
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [10.8936, 4.5966, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 46.4054
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [15.8273, 4.2699, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -12.3159
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [0.7146, 9.0909, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 26.0094
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [7.8257, 9.5635, 0.025]
  size: [1.2022, 0.1, 0.05]
  yaw_deg: 52.9612
  color: [0.7, 0.52, 0.3]
  tag: lumber
meshes:
- file: rubble.obj
  position: [0.0, 0.0, 0.0]
  yaw_deg: 0.0
  scale: 1.0
  color: [0.52, 0.5, 0.47]
  tag: concrete
  obstacles: hull
