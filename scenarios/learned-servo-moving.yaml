# The paper's simulation with a moving target (KSU-IMR, section V: "servoing to follow a scene of a
# target that is moving"): the same two colour squares and the same network as `learned-servo`
# (everything the model's cache key covers is identical, so both scenarios share one cached
# model), but from t = 2 s to 26 s the target drifts away (3 cm/s) and sideways (4 mm/s plus a
# 2 cm sway), 0.72 m in all, then stops. The goal is defined relative to the target, as the goal
# image is: the robot keeps servoing to the view it was shown (no feed-forward; the paper names
# none), lagging by about target speed / k_v = 6 cm while the target moves, and converges once it
# stops. Final errors in metrics.json are relative to the moved target; learned_servo.target has
# the tracking error. Lateral target speed must stay below ~v sin(max_heading) (5 mm/s here): the
# heading clamp that keeps the squares in view limits how fast the robot can move sideways.
name: learned-servo-moving
description: Learned (ANN_MLP) visual servo towards a moving target (the paper's simulation)
system: learned-servo
run:
  dt: 0.05            # 20 Hz camera and control
  max_time: 50
  seed: 1
world:
  floor_texture: grass
  walls: true
  wall_texture: checker
  room_size_m: 9
  posters:
    - {centre: [3.0, 0.2, 0.3], yaw_deg: 180, side_m: 0.2, border_m: 0.05, colour_bgr: [0, 0, 220],
       motion: {velocity: [0.03, 0.004], amplitude: [0, 0.02], period_s: 24, start_s: 2, stop_s: 26}}
    - {centre: [2.8, -0.2, 0.3], yaw_deg: 180, side_m: 0.2, border_m: 0.05, colour_bgr: [220, 0, 0],
       motion: {velocity: [0.03, 0.004], amplitude: [0, 0.02], period_s: 24, start_s: 2, stop_s: 26}}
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
  max_heading_deg: 10
  position_tol_m: 0.02
  heading_tol_deg: 2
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
