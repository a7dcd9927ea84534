# Neural Network Vision-Based Visual Servoing and Navigation for KSU-IMR Mobile Robot Using
# Epipolar Geometry, section V: the paper's learning problem and its network as the controller.
# From the paper: 8 feature points of the target scene, 3 values each, 24 inputs (section V-A);
# the inputs are the differential feature changes f_d - f_c of (16)-(19) and the outputs the
# differential changes in mobile posture (section V: "changes in features points, and the
# differentional changes in mobile robot body, do constitute a data set"), drawn "with different
# object posture and a desired location" (controller.training ranges: postures and goals);
# simulated patterns (the data are projections of the target, section V-A); a network with two
# hidden layers (four layers, section V-A) trained by backpropagation (section IV/V) on the
# sum-of-squares error (23); the network's output drives the robot (section V-B), through the
# gain K_p of (19) and the robot Jacobian (20), saturated. No epipolar rotation phase: the paper
# uses the epipolar geometry as the simulation's feature block (section V-B).
# Ours (the paper leaves them out): the target (two colour squares of 0.2 m at two depths, red
# behind and blue 0.2 m nearer: 8 non-coplanar corners), the 320x240 camera and its mount, the
# robot's size, the goal (1.8, 0, 0), the start, the third value per point (the apparent length
# of the square's vertical edge, an image measure of inverse depth; the paper's is not
# recoverable from its text), the ranges of postures and goals (ours: the learned-servo
# system's training region), the hidden layer sizes (24, 24), the learning rate and momentum
# (ANN_MLP's backprop, 0.001 and 0.1: ours), K_p (k_v 0.5, k_omega 1.0), the convergence rule
# (1 px RMS for 5 frames) and the stall rule (3 s: the run fails instead of waiting).
# `visnav reproduce learned` runs this scenario as written (config "paper") and with our
# controller (controller.type=learned, training.method=rprop: docs/learned-servoing.md).
name: paper-learned-servo
description: "KSU-IMR learned servo, section V: the paper's network (feature changes -> posture changes) as the controller"
system: learned-servo
run:
  dt: 0.05            # 20 Hz camera and control (ours)
  max_time: 40
  seed: 1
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
  type: network       # the paper's: the network is the controller
  goal: {x: 1.8, y: 0.0, theta_deg: 0}
  model: ""           # empty: trained on first use into the cache (visnav train --paper)
  # ours's keys, kept equal to learned-servo so config "ours" finds the same cached model
  align_first: true
  align_tol_deg: 2
  k_v: 0.5
  k_heading: 1.5
  lookahead: 0.6
  max_heading_deg: 25
  reverse_v: 0.2
  position_tol_m: 0.02
  heading_tol_deg: 1
  convergence_frames: 5
  network:
    k_v: 0.5          # K_p of (19), diagonal (ours)
    k_omega: 1.0
    convergence_px: 1.0
    stall_time_s: 3.0
  training:
    samples: 6000
    seed: 1
    hidden: [24, 24]  # two hidden layers (the paper); sizes ours
    method: backprop  # the paper's backpropagation
    max_epochs: 2000
    behind_min_m: -0.15
    behind_max_m: 1.3
    lateral_m: 0.4
    heading_deg: 30
    pixel_noise: 0.3
