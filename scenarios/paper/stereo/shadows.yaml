# "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments", Fig. 11-A: "although
# shadows covered some areas of environment and half of the image becomes darker than the other
# half ... the navigation algorithm performs robust and proper performance". The exploration of
# explore.yaml (seed 1's field) under a sun whose shadows the obstacles cast on the ground and on
# each other. The sun's direction and the shadows' darkness are ours (the paper gives neither):
# low (20 deg) from behind the start on the left, so shadows lie long ahead of the robot; shadow
# brightness 0.45 of the lit ground. The same section 5 exploration follows: the robot explores
# an unknown outdoor field with its stereo camera only, mapping as it goes, until it finds "the desired red ball" shown to it "by only a sample image" (section 4.3).
# The paper reports one run on its field and no numbers; the field here is ours, drawn from
# run.seed (22 boxes and cylinders in 24 m x 20 m, the ball 4-7 m away and out of view at the
# start), as in the stereo-explore scenario, so that the paper's method and ours meet the same
# fields. The configurations (`visnav reproduce stereo`) set the method: the scenario itself is
# our default (perception.object_histogram, perception.ground, perception.column_check).
name: paper-stereo-shadows
description: "Fig. 11-A: the exploration under a low sun, obstacles casting shadows on the ground"
system: stereo-exploration
run:
  dt: 0.2             # ours: 5 Hz (the paper gives no rate)
  max_time: 150       # ours
  seed: 1
  settle_steps: 3
world:
  type: outdoor       # section 5: "an unknown outdoor environment"
  outdoor:
    min_xy: [-10, -10]   # ours
    max_xy: [14, 10]
    obstacles: 22        # ours: the paper's field is not described beyond its Fig. 9 photo
    corridor_half_width_m: 0
    sun: {shadows: true, azimuth_deg: 150, elevation_deg: 20, ambient: 0.45}   # ours (above)
camera:                  # Bumblebee2 (section 2): 640x480 is one of its modes; f = 400 px (77 deg
  width: 640             # across) is ours, the paper gives no lens
  height: 480
  fx: 400
  fy: 400
  noise_sigma: 1.0       # ours
  supersample: 1
  mount: {position: [0.1, 0.0, 0.6], pitch_deg: 7}   # ours: the paper's Fig. 1 gives no numbers
robot:                   # a differential drive standing in for the tracked Melon (section 2)
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: 0.0, y: 0.0, theta_deg: 0}
  odometry: {wheel_speed_sigma: 0.02}   # ours: the safety filter's wheels (the loop uses stereo)
safety:                  # ours
  max_v: 0.35
  max_omega: 0.6
  max_accel_v: 0.5
  max_accel_omega: 1.5
  watchdog_timeout_s: 1.0
perception:
  baseline_m: 0.12       # Bumblebee2's 12 cm baseline
  max_disparity: 64      # ours
controller:
  type: exploration      # section 4: A* with a distance transform, backstepping (5)-(9)
  area_min: [-6, -7]     # ours: the search area, metres from the start
  area_max: [10, 7]
  clearance_m: 0.45      # ours: robot radius 0.25 m + 0.2 m (the paper: "a specific distance")
  max_v: 0.3             # ours
  replan_period_s: 3     # ours: the paper replans "iteratively ... in an online manner"
  ball_min_range_m: 4
  ball_max_range_m: 7
  ball_min_bearing_deg: 60   # ours: the ball starts out of the camera's view
