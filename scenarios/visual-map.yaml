# The hybrid visual map of "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS
# Towards IBVS" (section 1.3.4, second experiment): a 10 m x 10 m room whose walls are 16 textured
# panels (each its own texture, so SIFT tells them apart). The exploration drives a loop of about
# 21 m and adds a node whenever the view's overlap with the last node drops below the threshold;
# then the robot is kidnapped to robot.start, recognises its node by SIFT retrieval, plans the node
# path to the goal node and servos node to node with the PBVS law (docs/visual-map.md).
name: visual-map
description: Hybrid visual map - explore a textured room, then park at a goal node from a kidnapped start
system: visual-map
run:
  dt: 0.1             # 10 Hz camera and control
  max_time: 120
  seed: 1
  settle_steps: 5
sweep:                # the starts a user would try: `visnav sweep visual-map` draws from these
  x: [-3, 2]
  y: [-3.5, -2.5]
  theta_deg: [-30, 30]
  starts: 200
  why: "a kidnapped start anywhere along the explored route's far side, in the map the scenario's exploration builds once for the whole sweep (controller.explore.once_per_sweep; docs/visual-map.md)"
world:
  floor_size_m: 12
  floor_texture: solid
  walls: false
  planes:
    - {centre: [5, -3.75, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [5, -1.25, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [5, 1.25, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [5, 3.75, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, -3.75, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, -1.25, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, 1.25, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, 3.75, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-3.75, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-1.25, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [1.25, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [3.75, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-3.75, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-1.25, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [1.25, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [3.75, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
camera:
  width: 320
  height: 240
  fx: 250
  fy: 250
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.0, 0.0, 0.5], pitch_deg: 0}
robot:
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: 0.3, y: -3.3, theta_deg: 15}     # the kidnapped start (unknown to the robot)
  odometry: {wheel_speed_sigma: 0.01}
safety:
  max_v: 0.3
  max_omega: 0.8
  max_accel_v: 0.5
  max_accel_omega: 3.0
  watchdog_timeout_s: 0.8
perception:
  max_features: 800
  contrast_threshold: 0.02
  ratio: 0.9
  overlap_threshold: 0.2
  edge_min_inliers: 30
  retrieval_min_inliers: 25
  localise_min_inliers: 20
  advance_min_inliers: 40
  reprojection_px: 3.0
controller:
  type: visual-map
  goal_node: 8
  explore:
    start: {x: -3.0, y: -3.0, theta_deg: 0}
    waypoints: [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0], [-3.0, 0.0]]
    dt: 0.2
    max_v: 0.3
    lookahead_m: 0.6
  lambda: 1.0
  dead_zone_m: 0.015   # the PnP fix is good to about 1.5 cm: a 3 cm zone parked 4.1 cm off (median of 8)
  heading_tolerance_deg: 1.0
  reach_m: 0.3
  fix_gain: 0.5
