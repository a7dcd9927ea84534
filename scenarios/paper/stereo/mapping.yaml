# "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments", section 3 (Figs. 3-6,
# 10-C): disparity, the point cloud by eq. (1), the local map, stereo visual odometry and the
# global map by eq. (4), judged against the simulator's truth (the paper shows its maps and gives
# no numbers). The drive is ours, as in the stereo-mapping scenario: 20 m along a winding
# corridor (amplitude 2 m) through 60 random boxes and cylinders on gently uneven ground, a
# pure-pursuit follower on wheel odometry (the paper's robot explores; here the route is fixed
# so that the map and the odometry are measured on the same path for both methods). The
# configurations (`visnav reproduce stereo`) set the method (perception.ground,
# perception.column_check); the scenario itself is our default.
name: paper-stereo-mapping
description: The paper's mapping half (section 3, Figs. 3-6, 10-C) on a 20 m outdoor drive
system: stereo-mapping
run:
  dt: 0.2             # ours: 5 Hz (the paper gives no rate): 8 cm between frames at 0.4 m/s
  max_time: 80        # ours
  seed: 1
  settle_steps: 3
world:
  type: outdoor
  outdoor:
    seed: 7             # ours: the field (the paper's is its Fig. 9 photo)
    obstacles: 60
    corridor_amplitude_m: 2.0
    corridor_period_m: 40
camera:               # Bumblebee2 (section 2) in its 640x480 mode; f = 400 px is ours
  width: 640
  height: 480
  fx: 400
  fy: 400
  noise_sigma: 1.0     # ours
  supersample: 1
  mount: {position: [0.1, 0.0, 0.6], pitch_deg: 7}   # ours: the paper's Fig. 1 gives no numbers
robot:                # a differential drive standing in for the tracked Melon (ours)
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: 0.0, y: 0.0, theta_deg: 17.4}   # along the corridor: atan(2 pi 2 / 40)
  odometry: {wheel_speed_sigma: 0.02}
safety:               # ours
  max_v: 0.4
  max_omega: 0.6
  max_accel_v: 0.5
  max_accel_omega: 1.5
  watchdog_timeout_s: 1.0
perception:
  baseline_m: 0.12    # Bumblebee2's 12 cm baseline
  max_disparity: 64   # ours
controller:           # ours: the fixed route (above)
  type: waypoints
  route: corridor
  length_m: 20
  spacing_m: 1.0
  lookahead_m: 1.0
