# Reproduces start 32 of a sweep of stereo-mapping (converged)
# Kept (issue 24, commit af63abf): clean, occupied IoU 0.288 (limit 0.3; the smeared front faces), drift 0.31 %. docs/stereo-navigation.md, "stereo-mapping re-swept".
name: stereo-mapping-start-32
description: Stereo odometry, ground plane, local grids and the global map on a 20 m outdoor drive
system: stereo-mapping
run:
  dt: 0.2
  max_time: 80
  seed: 33
  settle_steps: 3
  video: false
sweep:
  x: [0, 0]
  y: [0, 0]
  theta_deg: [17.4, 17.4]
  starts: 40
  why: the 20 m corridor drive 40 times, each with its own image noise, odometry noise and RANSAC draws
world:
  type: outdoor
  outdoor:
    seed: 7
    obstacles: 60
    corridor_amplitude_m: 2.0
    corridor_period_m: 40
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
  start: {x: 0, y: 0, theta_deg: 17.399999999999999}
  odometry: {wheel_speed_sigma: 0.02}
safety:
  max_v: 0.4
  max_omega: 0.6
  max_accel_v: 0.5
  max_accel_omega: 1.5
  watchdog_timeout_s: 1.0
perception:
  baseline_m: 0.12
  max_disparity: 64
controller:
  type: waypoints
  route: corridor
  length_m: 20
  spacing_m: 1.0
  lookahead_m: 1.0
