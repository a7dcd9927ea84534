# Kept case (2026-12-24, fix-stereo): stereo-explore clean sweep start 11 (run.seed 12) on commit d64e9a6:
# timed out after 150 s with the unseen-depth fix (passed before it): not analysed.
# Analysed 2026-12-24 (branch explore): the ball is 6.7 m behind the start (164 deg), the robot
# turned 1 s and explored ahead; seen from 12.7 m at 95 s, its standoff point (in the unknown,
# depth metres off) was never a cell A* may end on, so each approach was dropped; timed out.
# Fixed: the approach drives to the reachable point of the line of sight nearest the standoff
# (ExplorationOptions::min_approach_m); with start_turn_s=16 it is found at 125.4 s, 0.22 m off.
# Reproduces start 11 of a sweep of stereo-explore (timed out)
name: stereo-explore-start-11
description: Explore an unknown field with stereo until the red ball is found (frontiers, A*, backstepping)
system: stereo-exploration
run:
  dt: 0.2
  max_time: 150
  seed: 12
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
