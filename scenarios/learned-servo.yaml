# Neural Network Vision-Based Visual Servoing ... KSU-IMR (sections IV-V): two colour squares (red
# behind, blue 0.2 m nearer) give 8 image points; the epipolar rotation to the goal view is removed
# first, then an ANN_MLP trained on simulated views of this camera drives the robot to the pose at
# which the goal image was taken. Without controller.model the network is trained on first use
# (about 20 s) into the cache folder; `visnav train learned-servo` does the same explicitly.
name: learned-servo
description: Learned (ANN_MLP) visual servo on two colour squares, rotation removed first by epipolar geometry
system: learned-servo
run:
  dt: 0.05            # 20 Hz camera and control
  max_time: 40
  seed: 1
sweep:                # the starts a user would try: `visnav sweep learned-servo` draws from these
  x: [0.5, 1.5]
  y: [-0.4, 0.4]
  theta_deg: [-10, 10]
  face: [2.9, 0.0]    # the middle of the two squares: a user points the robot at the target
  starts: 200
  why: "0.3-1.3 m behind the goal, up to 0.4 m aside, facing the target within 10 deg: both squares in view (docs/learned-servoing.md)"
world:
  floor_texture: grass
  walls: true
  wall_texture: checker
  room_size_m: 9
  posters:
    - {centre: [3.0, 0.2, 0.3], yaw_deg: 180, side_m: 0.2, border_m: 0.05, colour_bgr: [0, 0, 220]}
    - {centre: [2.8, -0.2, 0.3], yaw_deg: 180, side_m: 0.2, border_m: 0.05, colour_bgr: [220, 0, 0]}
camera:
  width: 320
  height: 240
  fx: 300
  fy: 300
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.1, 0.0, 0.3], pitch_deg: 0}
robot:
  wheel_radius: 0.09
  axle_length: 0.26
  max_wheel_speed: 8.0
  max_wheel_accel: 20.0
  start: {x: 0.8, y: 0.2, theta_deg: 12}
  odometry: {wheel_speed_sigma: 0.02}
safety:
  max_v: 0.3
  max_omega: 0.8
  max_accel_v: 0.8
  max_accel_omega: 2.0
  watchdog_timeout_s: 0.3
perception:
  min_area_px: 20
controller:
  type: learned
  goal: {x: 1.8, y: 0.0, theta_deg: 0}
  model: ""           # empty: the cached default model, trained on first use
  align_first: true
  align_tol_deg: 2
  k_v: 0.5
  k_heading: 1.5
  lookahead: 0.6
  max_heading_deg: 25  # the view window (border_margin_px) keeps the squares in view, not this
  reverse_v: 0.2
  position_tol_m: 0.02
  heading_tol_deg: 1   # the controller settles to 1 deg on its estimate: success is 2 deg true
  convergence_frames: 5
  training:
    samples: 6000
    seed: 1
    hidden: [24, 24]
    method: rprop
    max_epochs: 2000
    behind_min_m: -0.15
    behind_max_m: 1.3
    lateral_m: 0.4
    heading_deg: 30
    pixel_noise: 0.3
