# Set-Point Control of a Mobile Robot with Real-Time Visual Servoing: the target seen on the
# right (the robot curves right); the mirror image of ibvs-colour-left.
name: ibvs-colour-right
description: IBVS set-point control, colour target on the right (paper section 4.4)
system: ibvs-colour
run:
  dt: 0.05            # 20 Hz camera and control
  max_time: 40
  seed: 1
world:
  floor_texture: grass
  walls: true
  wall_texture: checker   # plain grey walls: a red brick wall would look like the target
  room_size_m: 9
  posters:
    - {centre: [3.0, -0.9, 0.3], yaw_deg: 149.1, side_m: 0.2, border_m: 0.05}
  boxes:
    - {centre: [3.0601, -0.9359, 0.25], size: [0.12, 0.4, 0.5], yaw_deg: 149.1, texture: solid}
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
  goal: {x: 2.3135, y: -0.4892, theta_deg: -30.9}
  depth: measured     # the paper's on-board range finder
  range_noise_m: 0.005
  gain_at_zero: 1.2
  gain_at_infinity: 0.4
  slope_at_zero: 30
  convergence_px: 0.5
  convergence_frames: 5
