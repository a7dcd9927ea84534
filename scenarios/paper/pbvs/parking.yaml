# Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS Towards IBVS, section 1.3.5,
# the first experiment (Figs. 1.3-1.4): PBVS parking with four scene features, EKF localisation
# (section 1.3.1), the five switched Lyapunov laws (section 1.3.3) with the camera's semi-aperture
# Delta = pi/6 (half_fov_deg 30) and the switching threshold Delta_j = pi/8 (threshold_deg 22.5),
# as the paper; the camera's pinhole above the middle of the wheel axis (mount x = y = 0), as the
# paper. The EKF's P0 (0.5 m, 0.5 m, 1 rad; 0.2 m per feature), as section 1.3.1. The 10 Hz loop:
# the paper's EKF rate of the second experiment (T = 0.1 s); the first gives none.
# Ours, because the paper leaves them out: the features are four colour posters of known height
# (the paper tracks four scene features with XVision), their layout 2-2.4 m ahead of the goal,
# the 320x240 camera with f = 250 px (a half view of 32.6 deg > Delta), the start 2.5 m behind
# the goal and 1.2 m to its side looking at the posters (the paper's start is shown in Fig. 1.4
# only), the speeds, Q (docs/pbvs-fov.md, "EKF"), the dead zone rho_D (not given) and the final
# IBVS on the goal image that makes the final image match the goal image (Fig. 1.4: "the bottom
# right image should be compared with the target image"), the lambda of the laws.
name: paper-pbvs-parking
description: "PBVS towards IBVS, section 1.3.5, experiment 1: PBVS parking under the FOV constraint (Delta = pi/6, Delta_j = pi/8)"
system: pbvs-fov
run:
  dt: 0.1             # 10 Hz camera, EKF and control: the EKF period T = 0.1 s of section 1.3.5
  max_time: 90
  seed: 1
world:
  floor_texture: checker
  walls: true
  wall_texture: checker
  room_size_m: 9
  posters:            # facing the goal (yaw 180 deg); centres at the heights the EKF is told
    - {centre: [2.0, 0.4, 0.12], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [0, 220, 220]}
    - {centre: [2.4, 0.15, 0.72], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [220, 60, 0]}
    - {centre: [2.2, -0.2, 0.12], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [220, 0, 220]}
    - {centre: [2.0, -0.4, 0.72], yaw_deg: 180, side_m: 0.2, border_m: 0.04, colour_bgr: [0, 200, 0]}
camera:
  width: 320
  height: 240
  fx: 250             # half aperture atan(160/250) = 32.6 deg > Delta = 30 deg
  fy: 250
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.0, 0.0, 0.4], pitch_deg: 0}
robot:
  wheel_radius: 0.09
  axle_length: 0.26
  max_wheel_speed: 8.0
  max_wheel_accel: 20.0
  start: {x: -2.5, y: 1.2, theta_deg: -14.3}
  odometry: {wheel_speed_sigma: 0.02}
safety:
  max_v: 0.3
  max_omega: 0.8
  max_accel_v: 0.8
  max_accel_omega: 20.0   # the switched laws slide along the FOV border by changing omega at once
  watchdog_timeout_s: 0.5
perception:
  min_area_px: 12
  features:
    - {hsv: [20, 120, 80, 40, 255, 255], height_m: 0.12}     # yellow
    - {hsv: [100, 120, 80, 125, 255, 255], height_m: 0.72}   # blue
    - {hsv: [140, 120, 80, 165, 255, 255], height_m: 0.12}   # magenta
    - {hsv: [50, 120, 80, 75, 255, 255], height_m: 0.72}     # green
controller:
  type: pbvs
  goal: {x: 0.0, y: 0.0, theta_deg: 0}
  lambda: 1.0
  half_fov_deg: 30      # Delta = pi/6
  threshold_deg: 22.5   # Delta_j = pi/8
  dead_zone_m: 0.05     # rho_D: then the IBVS on the four features matches the goal image
  finish: ibvs          # (the PBVS alone cannot close the last lateral decimetres in the FOV)
  ibvs:
    handover_lateral_m: 0.01  # hand over within 1 cm of the goal's line (docs/pbvs-fov.md, "The limit cycle")
  ekf:
    pixel_sigma: 0.5
    sigma_xy0_m: 0.5
    sigma_theta0_deg: 57.3   # one radian
    sigma_feature0_m: 0.2
    q_xy_m: 0.002
    q_theta_deg: 0.1
