# Set-Point Control of a Mobile Robot with Real-Time Visual Servoing, section 3.1.2: before the
# servoing, a smooth trajectory planned on a map along the control line in the middle of the
# corridor. The robot starts at the far end of an L-shaped corridor (1.2 m wide, walls of boxes),
# where the red square (at the end of the second leg, around the corner) cannot be seen. The known
# layout is rasterised into a 5 cm grid; A* on the costmap (0.3 m hard clearance, inflation cost
# rising towards the walls, so the cheapest line is the corridor's middle) and a B-spline give
# the path, tracked by backstepping on wheel odometry. Once the approach's end is reached and the
# target is detected, the colour servo takes over (app/corridor_approach.hpp).
name: ibvs-colour-corridor
description: Planned approach along a corridor (A*, B-spline, backstepping), then the colour servo
system: ibvs-colour
run:
  dt: 0.05            # 20 Hz camera and control
  max_time: 80
  seed: 1
world:
  floor_texture: grass
  walls: true
  wall_texture: checker   # plain grey walls: a red brick wall would look like the target
  room_size_m: 16
  posters:
    - {centre: [5.0, 5.48, 0.3], yaw_deg: -90, side_m: 0.2, border_m: 0.05}
  boxes:              # corridor walls, 0.1 m thick and 1 m high; inner faces 0.6 m from the middle
    - {centre: [-1.05, 0.0, 0.5], size: [0.1, 1.4, 1.0], texture: checker}     # first leg's end
    - {centre: [2.325, -0.65, 0.5], size: [6.75, 0.1, 1.0], texture: checker}  # first leg, right
    - {centre: [1.675, 0.65, 0.5], size: [5.45, 0.1, 1.0], texture: checker}   # first leg, left
    - {centre: [5.65, 2.45, 0.5], size: [0.1, 6.3, 1.0], texture: checker}     # second leg, right
    - {centre: [4.35, 3.1, 0.5], size: [0.1, 4.9, 1.0], texture: checker}      # second leg, left
    - {centre: [5.0, 5.55, 0.5], size: [1.4, 0.1, 1.0], texture: checker}      # behind the target
camera:
  width: 320
  height: 240
  fx: 300
  fy: 300
  distortion: [-0.2, 0.05, 0, 0, 0]   # a typical webcam's barrel distortion (k1, k2)
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.1, 0.0, 0.3], pitch_deg: 0}
robot:                # the X80SV: 18 cm wheels
  wheel_radius: 0.09
  axle_length: 0.26
  max_wheel_speed: 8.0
  max_wheel_accel: 20.0
  start: {x: 0.0, y: 0.0, theta_deg: 0}
  odometry: {wheel_speed_sigma: 0.02}
safety:
  max_v: 0.4
  max_omega: 1.0
  max_accel_v: 0.8
  max_accel_omega: 2.0
  watchdog_timeout_s: 0.3
perception:
  # Zhang calibration of this camera from rendered chessboards (scripts/make-colour-calibration):
  # every frame is undistorted with it before segmenting, and the system uses its intrinsics.
  calibration: ../data/calibration/colour-webcam.yaml
  hsv_ranges: [[0, 120, 60, 10, 255, 255], [170, 120, 60, 180, 255, 255]]
  min_area_px: 20
controller:
  type: ibvs
  goal: {x: 5.0, y: 4.68, theta_deg: 90}   # camera 0.7 m in front of the square
  depth: measured     # the paper's on-board range finder
  range_noise_m: 0.005
  gain_at_zero: 1.2
  gain_at_infinity: 0.4
  slope_at_zero: 30
  convergence_px: 0.5
  convergence_frames: 5
  # The approach ends near the corridor's axis, turned by the tracking error (0.6 deg, 2.4 cm to
  # the side here); the plain law drifts sideways from a turned start (Brockett, see
  # ibvs-colour-lateral), so the servo turns to centre the target first (1.0 cm at the goal
  # against 1.9 cm without).
  align_first_px: 1
  approach:
    end: [5.0, 2.5]             # on the second leg's middle line, 2.9 m from the target
    resolution_m: 0.05
    clearance_m: 0.3            # robot radius 0.2 m + 0.1 m margin
    cost_decay: 3.0
    control_spacing_m: 0.5      # B-spline on the A* path (the middle line), not across the corridor
    max_v: 0.3
    max_accel: 0.3
    max_lateral_accel: 0.3
    robot_radius_m: 0.2
    handover_tolerance_m: 0.15
    detect_frames: 3
