# The built-in default of `visnav run` and `make demo`: epipolar homing on rendered images.
# Nonholonomic epipolar visual servoing: the paper's simulation (section VI-A) in our frames.
# Paper (x lateral, z forward, phi) = (-2 m, -10 m, 5 deg) -> ours (x, y, theta) = (z, -x, -phi)
# = (-10 m, 2 m, -5 deg); goal at the origin facing +x. The robot is shown one image taken at
# the goal and homes on rendered images (SIFT, mutual matching, MAPSAC F, epipoles, GRIC).
# Perception off the control thread's critical path: KLT tracks every frame; SIFT detection and
# matching against the goal image in a worker thread, started every 5th frame and merged 2
# frames later (a fixed latency: runs are reproducible), replenishing the tracks; tracks
# inconsistent with the F / H of the tracks are dropped. Detection every frame in the control
# thread: --set perception.tracking.enabled=false.
name: default
description: Teach-by-showing homing by nonholonomic epipolar visual servoing (image mode)
system: epipolar-homing
run:
  dt: 0.1             # 10 Hz camera and control
  max_time: 90
  seed: 1
  settle_steps: 5
world:
  floor_size_m: 60
  floor_texture: grass
  floor_tile_m: 2
  walls: false
  planes:             # several textured planes at 4-16 m behind the goal (one would be planar)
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
  mount: {position: [0.0, 0.0, 0.5], pitch_deg: 0}   # on the rotation axis, as in the paper
robot:
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: -10.0, y: 2.0, theta_deg: -5}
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
  contrast_threshold: 0.02   # more (smaller) features: the far start sees the scene at half size
  max_features: 1500
  grid: [8, 6, 40]
  ratio: 0.8                 # mutual best plus Lowe's ratio (0.9 passed grass-tile repeats)
  sigma_px: 1.0
  min_matches: 12
  # 80 tracks (not 120) bound the control thread's KLT work, which a busy second core (the SIFT
  # worker) slows up to 2.5x: perceive p99 <= 2x its median (docs/epipolar-servoing.md)
  tracking: {enabled: true, asynchronous: true, latency_frames: 2, redetect_every: 5,
             min_tracks: 40, max_tracks: 80, merge_budget: 40, epipolar_filter: true}
controller:
  type: epipolar
  goal: {x: 0.0, y: 0.0, theta_deg: 0}
  distance_m: 10
  k_c: 0.6
  k_t: 0.5
  T_e: 8
  approach_v: 0.3
  scene_depth_m: 8
