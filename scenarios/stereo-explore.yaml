# Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments, sections 3-5: a field
# of boxes and cylinders the robot has never seen, generated from run.seed (change it with
# --seed), and a red ball out of the camera's view at the start. The robot knows only its stereo
# pair, its wheels and one sample image of the ball: it maps with stereo (visual odometry, ground
# plane, local grids, global map), goes to the next frontier by A* with clearance, a B-spline and
# backstepping, and stops when it sees the ball in both images.
name: stereo-explore
description: Explore an unknown field with stereo until the red ball is found (frontiers, A*, backstepping)
system: stereo-exploration
run:
  dt: 0.2             # 5 Hz camera and control
  max_time: 150
  seed: 1
  settle_steps: 3
sweep:                # `visnav sweep stereo-explore`: 40 fields, run k's drawn from run.seed = 1 + k
  x: [0, 0]
  y: [0, 0]
  theta_deg: [0, 0]
  starts: 40
  why: "40 unknown fields: each its obstacle layout and ball position, drawn from its seed"
world:
  type: outdoor
  outdoor:
    min_xy: [-10, -10]
    max_xy: [14, 10]
    obstacles: 22
    corridor_half_width_m: 0   # obstacles anywhere (the start is kept clear)
camera:
  width: 640
  height: 480
  fx: 400
  fy: 400
  noise_sigma: 1.0
  supersample: 1
  mount: {position: [0.1, 0.0, 0.6], pitch_deg: 7}
robot:
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: 0.0, y: 0.0, theta_deg: 0}
  odometry: {wheel_speed_sigma: 0.02}
safety:
  max_v: 0.35
  max_omega: 0.6
  max_accel_v: 0.5
  max_accel_omega: 1.5
  watchdog_timeout_s: 1.0
perception:
  baseline_m: 0.12
  max_disparity: 64
  # SGBM's own sub-pixel fit: with the mapper's equiangular re-fit the scenario test's seed 1
  # timed out (2026-12-24, not analysed; docs/stereo-navigation.md "Maps")
  subpixel: sgbm
controller:
  type: exploration
  area_min: [-6, -7]     # the search area, metres from the start (x ahead, y left)
  area_max: [10, 7]
  clearance_m: 0.45      # robot radius 0.25 m + 0.2 m margin
  max_v: 0.3
  replan_period_s: 3
  start_turn_s: 16       # a full turn on the spot first (0.4 rad/s): the ball starts out of view
  ball_min_range_m: 4
  ball_max_range_m: 7
  ball_min_bearing_deg: 60   # the camera sees +-38.7 deg: the ball starts out of view
