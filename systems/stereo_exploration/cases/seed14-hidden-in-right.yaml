# Kept case (2026-12-24, branch explore, commit a5191f7): stereo-explore clean sweep start 13
# (run.seed 14), timed out at 150 s. The ball (7.0 m, 83 deg right of the start heading, 7 cm
# inside the search area's edge) is seen in the first turn in both images, but the pair's blob
# areas differ (ratio 0.3-0.85: "partly hidden in one view") on all but one frame (19.2 s,
# ratio 0.90, 6.9 m: an approach). At the standoff (3.4-4.7 m, ball 7-10 deg off the heading)
# the left image sees it and the right one does not (object_in_right 0): it is never confirmed,
# and the exploration moves on. Not fixed (docs/stereo-navigation.md, 2026-12-24).
# Reproduces start 13 of a sweep of stereo-explore (timed out)
name: stereo-explore-start-13
description: Explore an unknown field with stereo until the red ball is found (frontiers, A*, backstepping)
system: stereo-exploration
run:
  dt: 0.2
  max_time: 150
  seed: 14
  settle_steps: 3
  video: false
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
  start_turn_s: 16
  ball_min_range_m: 4
  ball_max_range_m: 7
  ball_min_bearing_deg: 60
