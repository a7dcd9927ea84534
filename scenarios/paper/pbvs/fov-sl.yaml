# Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS Towards IBVS, section 1.4.2,
# the first experiment (Fig. 1.10): a start in region I whose shortest FOV-feasible path is SL,
# in the image a counter-clockwise rotation on the spot (a conic), a forward motion (the line
# through the principal point), a clockwise rotation (a conic), tracked by IBVS on one feature.
# As the paper: a 320x240 camera, one tracked feature, Omega from the fundamental matrix of the
# first frame and the goal image. Ours, because the paper leaves them out: the feature (the
# centre of a green 0.1 m square 0.25 m above the camera, whose height the robot knows), the
# scene (brick walls and boxes, for the fundamental matrix's features), f = 300 px, the start
# and the goal, the plan's Delta = 22 deg, the gains, the 10 Hz loop (the paper's ran at about
# 7 Hz: the paper configuration sets it). docs/fov-optimal-paths.md.
name: paper-pbvs-fov-sl
description: "PBVS towards IBVS, section 1.4.2, experiment 1: the shortest path SL (region I) tracked in the image"
system: fov-path-ibvs
run:
  dt: 0.1             # ours: 10 Hz (the chapter's loop ran at about 7 Hz: the paper configuration sets it)
  max_time: 60
  seed: 1
world:
  floor_texture: checker
  walls: true
  wall_texture: brick
  room_size_m: 9
  posters:
    - {centre: [3.0, 0.0, 0.55], yaw_deg: 180, side_m: 0.1, border_m: 0.03, colour_bgr: [0, 200, 0]}
  boxes:              # a backing for the poster and some relief for the fundamental matrix
    - {centre: [3.08, 0.0, 0.35], size: [0.12, 0.3, 0.7], yaw_deg: 0, texture: solid}
    - {centre: [3.7, 1.1, 0.4], size: [0.6, 0.6, 0.8], yaw_deg: 20, texture: brick}
    - {centre: [3.6, -1.3, 0.3], size: [0.5, 0.8, 0.6], yaw_deg: -15, texture: brick}
    - {centre: [4.1, 0.2, 0.6], size: [0.4, 0.4, 1.2], yaw_deg: 35, texture: brick}
camera:
  width: 320
  height: 240
  fx: 300
  fy: 300
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.0, 0.0, 0.3], pitch_deg: 0}   # on the rotation axis, as the chapter's model
robot:
  wheel_radius: 0.05
  axle_length: 0.3
  max_wheel_speed: 12.0
  max_wheel_accel: 20.0
  start: {x: 0.8, y: -0.25, theta_deg: -5.5}
  odometry: {wheel_speed_sigma: 0.01}
safety:
  max_v: 0.3
  max_omega: 0.8
  max_accel_v: 0.6
  max_accel_omega: 2.0
  watchdog_timeout_s: 0.5
perception:
  hue: [45, 75]
  min_saturation: 120
  min_value: 60
  min_area_px: 12
  max_features: 1500
  contrast_threshold: 0.02
  ratio: 0.9
  min_inliers: 20
controller:
  type: fov-ibvs
  goal: {x: 2.0, y: 0.0, theta_deg: 5.0}
  feature_height_m: 0.25     # known: the feature's height above the camera
  plan_half_fov_deg: 22      # the plan's Delta, inside the camera's 28.1 deg (poster half-width)
  gain_rotation: 2.0
  gain_image: 1.5
  max_image_speed_px: 40
  switch_px: 1.0
  rotation_switch_px: 0.5
  convergence_px: 0.5
  convergence_frames: 3
