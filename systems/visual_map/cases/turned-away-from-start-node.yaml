# Kept case (docs/visual-map.md, sweep failures): "turned away from the start node". Start 41 of
# `visnav sweep visual-map --starts 200 --set perception.map=MAP` (MAP as in
# retrieved-not-localised.yaml). Retrieval names node 1 (237 F-inliers), 0.56 m behind the robot;
# servoing back to it turns the robot right to -100 deg, facing the y = -5 wall from where no node
# localises (the fallback tries them all): lost at 3.4 s. Fixed by perception.skip_start_behind
# (the route starts at the next node, ahead); the scenario test checks both ways.
# Reproduces start 41 of a sweep of visual-map (not localised in the map)
name: visual-map-start-41
description: Hybrid visual map - explore a textured room, then park at a goal node from a kidnapped start
system: visual-map
run:
  dt: 0.1
  max_time: 120
  seed: 42
  settle_steps: 5
  video: false
sweep:
  x: [-3, 2]
  y: [-3.5, -2.5]
  theta_deg: [-30, 30]
  starts: 200
  why: a kidnapped start anywhere along the explored route's far side (docs/visual-map.md)
world:
  floor_size_m: 12
  floor_texture: solid
  walls: false
  planes:
    - {centre: [5, -3.75, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [5, -1.25, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [5, 1.25, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [5, 3.75, 1.25], yaw_deg: 180, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, -3.75, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, -1.25, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, 1.25, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-5, 3.75, 1.25], yaw_deg: 0, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-3.75, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-1.25, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [1.25, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [3.75, 5, 1.25], yaw_deg: -90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-3.75, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [-1.25, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [1.25, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
    - {centre: [3.75, -5, 1.25], yaw_deg: 90, size: [2.5, 2.5], texture: random, tile_m: 2.5}
camera:
  width: 320
  height: 240
  fx: 250
  fy: 250
  noise_sigma: 1.0
  supersample: 2
  mount: {position: [0.0, 0.0, 0.5], pitch_deg: 0}
robot:
  wheel_radius: 0.1
  axle_length: 0.4
  max_wheel_speed: 8.0
  max_wheel_accel: 10.0
  start: {x: 1.0194134870845009, y: -2.7598784239165042, theta_deg: -20.892945904225673}
  odometry: {wheel_speed_sigma: 0.01}
safety:
  max_v: 0.3
  max_omega: 0.8
  max_accel_v: 0.5
  max_accel_omega: 3.0
  watchdog_timeout_s: 0.8
perception:
  max_features: 800
  contrast_threshold: 0.02
  ratio: 0.9
  overlap_threshold: 0.2
  edge_min_inliers: 30
  retrieval_min_inliers: 25
  localise_min_inliers: 20
  advance_min_inliers: 40
  reprojection_px: 3.0
  map: runs/visual-map-seed1/map.yml
controller:
  type: visual-map
  goal_node: 8
  explore:
    start: {x: -3.0, y: -3.0, theta_deg: 0}
    waypoints: [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0], [-3.0, 0.0]]
    dt: 0.2
    max_v: 0.3
    lookahead_m: 0.6
  lambda: 1.0
  dead_zone_m: 0.015
  heading_tolerance_deg: 1.0
  reach_m: 0.3
  fix_gain: 0.5
