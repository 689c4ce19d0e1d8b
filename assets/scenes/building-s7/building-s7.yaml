name: building-s7
description: collapsed building, seed 7 (amoeba-bullet scene generate)
size: [20.0, 12.0]
boundary: {height: 1.8, thickness: 0.2}
start:
  xy: [4.815, 9.503]
  yaw_deg: 0.0
goal:
  xy: [17.698, 7.529]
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
  - [6.6667, 7.4117]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.6667, 8.9732]
  - [6.6667, 11.8]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.6667, 7.4117]
  - [6.6667, 7.802]
  thickness: 0.2
  height: 0.2647
  color: [0.62, 0.58, 0.52]
  tag: broken_wall
- points:
  - [6.6667, 7.802]
  - [6.6667, 8.1924]
  thickness: 0.2
  height: 0.3503
  color: [0.62, 0.58, 0.52]
  tag: broken_wall
- points:
  - [6.6667, 8.1924]
  - [6.6667, 8.5828]
  thickness: 0.2
  height: 0.377
  color: [0.62, 0.58, 0.52]
  tag: broken_wall
- points:
  - [6.6667, 8.5828]
  - [6.6667, 8.9732]
  thickness: 0.2
  height: 0.3991
  color: [0.62, 0.58, 0.52]
  tag: broken_wall
- points:
  - [13.3333, 5.9]
  - [13.3333, 7.9815]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.3333, 8.6017]
  - [13.3333, 11.8]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [0.2, 6.0]
  - [3.9912, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [5.3928, 6.0]
  - [6.5667, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.7667, 6.0]
  - [8.6895, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [8.8393, 6.0]
  - [13.2333, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [13.4333, 6.0]
  - [15.7761, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [17.5282, 6.0]
  - [19.8, 6.0]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
boxes:
- center: [7.6118, 3.2278, 0.5403]
  size: [2.0062, 1.3357, 0.12]
  yaw_deg: 0.0
  pitch_deg: 32.5912
  color: [0.55, 0.57, 0.62]
  tag: slab
- center: [4.4932, 2.6383, 0.59]
  size: [1.9101, 1.0615, 0.12]
  yaw_deg: 86.1746
  color: [0.55, 0.57, 0.62]
  tag: overhang_slab
- center: [4.167, 3.467, 0.265]
  size: [0.2, 0.2, 0.53]
  yaw_deg: 86.1746
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [4.9269, 3.4162, 0.265]
  size: [0.2, 0.2, 0.53]
  yaw_deg: 86.1746
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [4.0596, 1.8605, 0.265]
  size: [0.2, 0.2, 0.53]
  yaw_deg: 86.1746
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [4.8194, 1.8097, 0.265]
  size: [0.2, 0.2, 0.53]
  yaw_deg: 86.1746
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [2.43, 5.0693, 0.6191]
  size: [2.072, 1.2025, 0.12]
  yaw_deg: -90.0
  pitch_deg: 36.6983
  color: [0.55, 0.57, 0.62]
  tag: slab
- center: [15.4822, 10.1084, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 90.477
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.2021, 2.3546, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 110.1741
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [18.4017, 1.8664, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -36.6208
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [6.5822, 10.8364, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -58.0824
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [5.2764, 3.8383, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 58.0289
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.6506, 0.7904, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 79.937
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [19.0062, 1.2336, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 54.2907
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [9.6873, 8.912, 0.025]
  size: [1.4454, 0.1, 0.05]
  yaw_deg: -89.0012
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [10.7674, 1.7544, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 119.806
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [15.2151, 10.3759, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 107.8333
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.7699, 1.5351, 0.025]
  size: [2.1551, 0.1, 0.05]
  yaw_deg: -167.9979
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [14.1116, 10.6356, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -67.597
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [11.3666, 8.0817, 0.025]
  size: [0.6842, 0.1, 0.05]
  yaw_deg: 149.3841
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [6.8852, 9.8224, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -12.5772
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [5.1384, 3.5759, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 157.1915
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [14.9079, 9.9514, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 33.5622
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [19.3324, 1.8222, 0.025]
  size: [1.5317, 0.1, 0.05]
  yaw_deg: 91.9646
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [9.213, 1.298, 0.05]
  size: [1.609, 0.1, 0.05]
  yaw_deg: -45.5917
  roll_deg: 90.0
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [14.8379, 9.7673, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -155.7085
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [5.3628, 3.781, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -130.7045
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.8748, 8.3225, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -117.4603
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [15.136, 10.4949, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 105.2786
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.1178, 2.0915, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 58.7911
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.2936, 9.2198, 0.025]
  size: [1.7224, 0.1, 0.05]
  yaw_deg: 162.8722
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [10.2257, 2.0164, 0.05]
  size: [0.7644, 0.1, 0.05]
  yaw_deg: 124.7838
  roll_deg: 90.0
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [19.0914, 2.4896, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 46.4054
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [14.7556, 11.2574, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -12.3159
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.5336, 8.6007, 0.025]
  size: [1.2022, 0.1, 0.05]
  yaw_deg: 52.9612
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [5.2228, 4.3225, 0.025]
  size: [1.8666, 0.1, 0.05]
  yaw_deg: 15.0115
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [17.4975, 2.1543, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -118.3395
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.5283, 6.3541, 0.025]
  size: [1.2571, 0.1, 0.05]
  yaw_deg: -129.1908
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [14.6966, 10.3219, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -161.139
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [11.4796, 1.5369, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -34.3626
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
meshes:
- file: rubble.obj
  position: [0.0, 0.0, 0.0]
  yaw_deg: 0.0
  scale: 1.0
  color: [0.52, 0.5, 0.47]
  tag: concrete
