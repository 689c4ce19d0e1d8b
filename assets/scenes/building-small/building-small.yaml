name: building-small
description: collapsed building, seed 3 (amoeba-bullet scene generate)
size: [12.0, 9.0]
boundary: {height: 1.8, thickness: 0.2}
start:
  xy: [3.06, 6.604]
  yaw_deg: 0.0
goal:
  xy: [9.312, 2.749]
  yaw_deg: 0.0
walls:
- points:
  - [6.0, 0.2]
  - [6.0, 0.9491]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.0, 1.7029]
  - [6.0, 4.6]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.0, 4.4]
  - [6.0, 5.7751]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.0, 7.3483]
  - [6.0, 8.8]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [0.2, 4.5]
  - [4.0419, 4.5]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [4.1926, 4.5]
  - [5.9, 4.5]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [6.1, 4.5]
  - [7.8733, 4.5]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
- points:
  - [9.3187, 4.5]
  - [11.8, 4.5]
  thickness: 0.2
  height: 1.5
  color: [0.72, 0.68, 0.62]
boxes:
- center: [11.2326, 6.3935, 0.6241]
  size: [1.8274, 1.2243, 0.12]
  yaw_deg: 180.0
  pitch_deg: 43.0794
  color: [0.55, 0.57, 0.62]
  tag: slab
- center: [10.1751, 6.8777, 0.6228]
  size: [2.3788, 1.0492, 0.12]
  yaw_deg: -5.1643
  color: [0.55, 0.57, 0.62]
  tag: overhang_slab
- center: [11.244, 7.1573, 0.2814]
  size: [0.2, 0.2, 0.5628]
  yaw_deg: -5.1643
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [11.1766, 6.4111, 0.2814]
  size: [0.2, 0.2, 0.5628]
  yaw_deg: -5.1643
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [9.1737, 7.3444, 0.2814]
  size: [0.2, 0.2, 0.5628]
  yaw_deg: -5.1643
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [9.1062, 6.5982, 0.2814]
  size: [0.2, 0.2, 0.5628]
  yaw_deg: -5.1643
  color: [0.45, 0.45, 0.48]
  tag: post
- center: [2.0508, 3.433, 0.5436]
  size: [2.2186, 0.9152, 0.12]
  yaw_deg: -90.0
  pitch_deg: 29.3405
  color: [0.55, 0.57, 0.62]
  tag: slab
- center: [4.4866, 1.7018, 0.05]
  size: [1.8881, 0.1, 0.05]
  yaw_deg: -127.3196
  roll_deg: 90.0
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [11.4443, 2.6268, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -2.5751
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.431, 7.6781, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 16.1938
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [4.0684, 2.0071, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -1.7325
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.8323, 4.2824, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 25.7586
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [9.2367, 7.669, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -20.7296
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.7046, 4.6146, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -79.2381
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [1.5661, 6.9732, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 96.4189
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [3.5634, 1.4237, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: -30.3473
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.6602, 7.1993, 0.05]
  size: [1.5548, 0.1, 0.05]
  yaw_deg: 102.2107
  roll_deg: 90.0
  color: [0.7, 0.52, 0.3]
  tag: lumber
- center: [7.9458, 7.9002, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 13.2918
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [2.1122, 7.9352, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -131.0621
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.2666, 6.7206, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 120.8373
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [4.1741, 0.9982, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -92.6843
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.9548, 2.1503, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 109.0415
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [3.9947, 2.4815, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: 138.0663
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [8.2926, 7.2176, 0.205]
  size: [0.2, 0.2, 0.41]
  yaw_deg: 160.3876
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [3.1172, 7.789, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -160.0724
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
- center: [10.6815, 3.2428, 0.1]
  size: [0.41, 0.2, 0.2]
  yaw_deg: -28.6069
  color: [0.58, 0.58, 0.56]
  tag: cinder_block
meshes:
- file: rubble.obj
  position: [0.0, 0.0, 0.0]
  yaw_deg: 0.0
  scale: 1.0
  color: [0.52, 0.5, 0.47]
  tag: concrete
  obstacles: hull
