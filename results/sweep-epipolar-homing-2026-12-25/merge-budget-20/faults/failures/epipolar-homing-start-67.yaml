# Reproduces start 67 of a sweep of epipolar-homing (converged)
name: epipolar-homing-start-67
description: Teach-by-showing homing by nonholonomic epipolar visual servoing (image mode)
system: epipolar-homing
run:
  dt: 0.1
  max_time: 90
  seed: 68
  settle_steps: 5
sweep:
  x: [-12, -4]
  y: [-3, 3]
  theta_deg: [-20, 20]
  starts: 200
  why: "4-12 m behind the goal, 3 m either side, heading within 20 deg: where a teach-by-showing user leaves the robot in a room (docs/epipolar-servoing.md)"
world:
  floor_size_m: 60
  floor_texture: grass
  floor_tile_m: 2
  walls: false
  planes:
    - {centre: [4.0, -1.3, 1.0], yaw_deg: 180, size: [2.4, 2.0], texture: random, tile_m: 2.4}
    - {centre: [6.5, 1.9, 1.2], yaw_deg: 200, size: [3.0, 2.4], texture: random, tile_m: 3.0}
    - {centre: [9.0, -3.2, 1.5], yaw_deg: 165, size: [4.0, 3.0], texture: random, tile_m: 4.0}
    - {centre: [12.0, 3.8, 1.8], yaw_deg: 190, size: [5.0, 3.6], texture: random, tile_m: 5.0}
    - {centre: [16.0, -0.5, 2.5], yaw_deg: 180, size: [12.0, 5.0], texture: random, tile_m: 6.0}
camera:
  width: 320
  height: 240
  fx: 300
  fy: 300
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.0, 0.0, 0.5], pitch_deg: 0}
robot:
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: -5.9831844491009862, y: -2.3688241434682715, theta_deg: 8.2097013501463181}
  odometry: {wheel_speed_sigma: 0.01}
safety:
  max_v: 0.4
  max_omega: 0.6
  max_accel_v: 0.5
  max_accel_omega: 1.5
  watchdog_timeout_s: 0.8
perception:
  mode: images
  features: sift
  contrast_threshold: 0.02
  max_features: 1500
  grid: [8, 6, 40]
  ratio: 0.8
  sigma_px: 1.0
  min_matches: 12
  tracking: {enabled: true, asynchronous: true, latency_frames: 2, redetect_every: 5, min_tracks: 40, max_tracks: 80, merge_budget: 20, epipolar_filter: true}
controller:
  type: epipolar
  goal: {x: 0.0, y: 0.0, theta_deg: 0}
  distance_m: 10
  k_c: 0.6
  k_t: 0.5
  T_e: 8
  approach_v: 0.3
  scene_depth_m: 8
faults:
  profile: standard
