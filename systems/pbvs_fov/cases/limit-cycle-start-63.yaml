# Kept failure (docs/pbvs-fov.md, "The limit cycle"): start 63 of the 100-start fault sweep
# (visnav sweep pbvs-fov --starts 100 --faults standard, 2026-12-23). With
# controller.turn_guard=none: the law 1 / law 5 limit cycle near the goal, 5 frames outside
# the 30 deg half view.
name: pbvs-fov-start-63
description: PBVS with EKF localisation and FOV switching (PBVS Towards IBVS, first experiment)
system: pbvs-fov
run:
  dt: 0.1
  max_time: 90
  seed: 64
sweep:
  x: [-3, -2]
  y: [0.6, 1.6]
  theta_deg: [-25, -5]
  starts: 200
  why: "ours (the paper defines no start region): around its first experiment's start, every feature in view (docs/pbvs-fov.md)"
world:
  floor_texture: checker
  walls: true
  wall_texture: checker
  room_size_m: 9
  posters:
    - {centre: [2.0, 0.4, 0.12], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [0, 220, 220]}
    - {centre: [2.4, 0.15, 0.72], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [220, 60, 0]}
    - {centre: [2.2, -0.2, 0.12], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [220, 0, 220]}
    - {centre: [2.0, -0.4, 0.72], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [0, 200, 0]}
camera:
  width: 320
  height: 240
  fx: 250
  fy: 250
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.0, 0.0, 0.4], pitch_deg: 0}
robot:
  wheel_radius: 0.09
  axle_length: 0.26
  max_wheel_speed: 8.0
  max_wheel_accel: 20.0
  start: {x: -2.0869979469771249, y: 0.87219073159796401, theta_deg: -15.950935368196701}
  odometry: {wheel_speed_sigma: 0.02}
safety:
  max_v: 0.3
  max_omega: 0.8
  max_accel_v: 0.8
  max_accel_omega: 20.0
  watchdog_timeout_s: 0.5
perception:
  min_area_px: 12
  features:
    - {hsv: [20, 120, 80, 40, 255, 255], height_m: 0.12}
    - {hsv: [100, 120, 80, 125, 255, 255], height_m: 0.72}
    - {hsv: [140, 120, 80, 165, 255, 255], height_m: 0.12}
    - {hsv: [50, 120, 80, 75, 255, 255], height_m: 0.72}
controller:
  type: pbvs
  goal: {x: 0.0, y: 0.0, theta_deg: 0}
  lambda: 1.0
  half_fov_deg: 30
  threshold_deg: 22.5
  dead_zone_m: 0.05
  finish: ibvs
  ekf:
    pixel_sigma: 0.5
    sigma_xy0_m: 0.5
    sigma_theta0_deg: 57.3
    sigma_feature0_m: 0.2
    q_xy_m: 0.002
    q_theta_deg: 0.1
faults:
  profile: standard
