# Kept case (2026-12-24, fix-stereo): stereo-explore clean sweep start 21 (run.seed 22) on commit d64e9a6:
# ended 'stuck' at 104.6 s with the unseen-depth fix (commit d64e9a6; passed before it): frontiers left without a reachable goal. Not analysed.
# Analysed 2026-12-24 (branch explore): ball 4.1 m away, 64 deg right of the start heading; the
# robot turned 1 s only and explored; at (-3, 0.06) all 29 frontiers were unreachable: the way it
# came by had become unseen-obstacle band (unknown cells within 0.5 m of a face seen later)?
# Not the cause: with the driven path's clearance not planned as unseen obstacle it is stuck
# exactly the same (104.6 s); cause not found. With start_turn_s=16 (the scenario's now) the
# ball is found at 29.8 s, 0.11 m off, before it gets there.
# Reproduces start 21 of a sweep of stereo-explore (stuck)
name: stereo-explore-start-21
description: Explore an unknown field with stereo until the red ball is found (frontiers, A*, backstepping)
system: stereo-exploration
run:
  dt: 0.2
  max_time: 150
  seed: 22
  settle_steps: 3
sweep:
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
    corridor_half_width_m: 0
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
  start: {x: 0, y: 0, theta_deg: 0}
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
  subpixel: sgbm   # as the scenario since 12b2fc9 (these cases were kept before it)
controller:
  type: exploration
  area_min: [-6, -7]
  area_max: [10, 7]
  clearance_m: 0.45
  max_v: 0.3
  replan_period_s: 3
  ball_min_range_m: 4
  ball_max_range_m: 7
  ball_min_bearing_deg: 60
