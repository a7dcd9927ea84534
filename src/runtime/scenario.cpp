#include "visnav/runtime/scenario.hpp"

#include <filesystem>

#include "visnav/core/error.hpp"
#include "visnav/runtime/system.hpp"

namespace visnav::runtime {

const std::vector<std::pair<std::string, std::string>>& builtin_scenario_texts();

const std::vector<std::pair<std::string, std::string>>& builtin_scenarios() {
  return builtin_scenario_texts();
}

std::vector<Eigen::Vector2d> parse_waypoints(const ConfigNode& list) {
  require(list.is_sequence() && list.size() >= 2,
          "{}: 'waypoints' must be a list of at least two "
          "[x, y]",
          list.where());
  std::vector<Eigen::Vector2d> w;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto v = list.at(i).value<std::vector<double>>();
    require(v.size() == 2 && std::isfinite(v[0]) && std::isfinite(v[1]),
            "{}: waypoint {} must be [x, y] with finite numbers", list.where(), i);
    w.emplace_back(v[0], v[1]);
  }
  return w;
}

geometry::Pose2 parse_pose(const ConfigNode& n, const geometry::Pose2& fallback) {
  if (!n.defined()) return fallback;
  n.check_keys({"x", "y", "theta_deg"});
  return {n.number("x", fallback.x), n.number("y", fallback.y),
          geometry::deg2rad(n.number("theta_deg", geometry::rad2deg(fallback.theta), -360, 360))};
}

void parse_path_tracking(const ConfigNode& n, planning::SpeedProfileOptions& speed,
                         control::BacksteppingGains& gains) {
  speed.max_speed = n.number("max_v", speed.max_speed, 0.01, 10);
  speed.max_accel = n.number("max_accel", speed.max_accel, 0.01, 100);
  speed.max_lateral_accel = n.number("max_lateral_accel", speed.max_lateral_accel, 0.01, 100);
  gains.zeta = n.number("zeta", gains.zeta, 0.01, 10);
  gains.g = n.number("g", gains.g, 0.01, 1000);
}

namespace {

using geometry::deg2rad;

Eigen::Vector3d parse_vec3(const ConfigNode& n, const std::string& key, const Eigen::Vector3d& d) {
  const auto v = n.numbers(key, {d.x(), d.y(), d.z()}, 3);
  return {v[0], v[1], v[2]};
}

}  // namespace

robot::CameraMount parse_mount(const ConfigNode& m, const robot::CameraMount& fallback) {
  if (!m.defined()) return fallback;
  m.check_keys({"position", "pitch_deg", "yaw_deg"});
  robot::CameraMount c = fallback;
  c.position = parse_vec3(m, "position", c.position);
  c.pitch = deg2rad(m.number("pitch_deg", 0.0, -89, 89));
  c.yaw = deg2rad(m.number("yaw_deg", 0.0, -180, 180));
  return c;
}

namespace {

Eigen::Vector2d parse_vec2(const ConfigNode& n, const std::string& key, const Eigen::Vector2d& d) {
  const auto v = n.numbers(key, {d.x(), d.y()}, 2);
  return {v[0], v[1]};
}

void parse_outdoor(const ConfigNode& n, sim::OutdoorSceneOptions& o) {
  if (!n.defined()) return;
  n.check_keys({"seed", "min_xy", "max_xy", "slope", "roughness_m", "obstacles",
                "corridor_half_width_m", "corridor_amplitude_m", "corridor_period_m", "ball",
                "ball_xy"});
  o.seed = static_cast<std::uint64_t>(n.integer("seed", static_cast<int>(o.seed), 0));
  o.min_xy = parse_vec2(n, "min_xy", o.min_xy);
  o.max_xy = parse_vec2(n, "max_xy", o.max_xy);
  require((o.max_xy - o.min_xy).minCoeff() > 1.0,
          "{}: 'outdoor.max_xy' must exceed 'min_xy' by more than 1 m each way", n.where());
  o.slope = n.number("slope", o.slope, -1, 1);
  o.roughness_m = n.number("roughness_m", o.roughness_m, 0, 1);
  o.random_obstacles = n.integer("obstacles", o.random_obstacles, 0, 10000);
  o.corridor_half_width_m = n.number("corridor_half_width_m", o.corridor_half_width_m, 0, 100);
  o.corridor_amplitude_m = n.number("corridor_amplitude_m", o.corridor_amplitude_m, 0, 100);
  o.corridor_period_m = n.number("corridor_period_m", o.corridor_period_m, 0.1, 1e4);
  o.ball = n.get<bool>("ball", o.ball);
  o.ball_xy = parse_vec2(n, "ball_xy", o.ball_xy);
}

void parse_motion(const ConfigNode& n, sim::Motion& m) {
  if (!n.defined()) return;
  n.check_keys({"velocity", "amplitude", "period_s", "start_s", "stop_s"});
  m.velocity = parse_vec2(n, "velocity", m.velocity);
  m.amplitude = parse_vec2(n, "amplitude", m.amplitude);
  for (int k = 0; k < 2; ++k)
    require(std::abs(m.velocity[k]) <= 100 && std::abs(m.amplitude[k]) <= 1000,
            "{}: motion velocity must be within +-100 m/s and amplitude within +-1000 m",
            n.where());
  m.period_s = n.number("period_s", m.period_s, 0, 1e5);
  m.start_s = n.number("start_s", m.start_s, 0, 1e5);
  if (n.has("stop_s")) m.stop_s = n.number("stop_s", 0.0, 0, 1e5);
  require(m.amplitude.isZero(0.0) || m.period_s > 0,
          "{}: a motion 'amplitude' needs 'period_s' > 0", n.where());
  require(m.stop_s > m.start_s, "{}: motion 'stop_s' must be after 'start_s'", n.where());
}

void parse_world(const ConfigNode& n, WorldConfig& w) {
  if (!n.defined()) return;
  n.check_keys({"type", "outdoor", "floor_size_m", "floor_texture", "floor_tile_m", "walls",
                "room_size_m", "wall_height_m", "wall_texture", "posters", "boxes", "planes",
                "texture_seed"});
  w.type = n.choice("type", w.type, {"room", "outdoor"});
  require(w.type == "outdoor" || !n.has("outdoor"),
          "{}: 'world.outdoor' needs 'world.type: outdoor'", n.where());
  parse_outdoor(n.child("outdoor"), w.outdoor);
  w.floor_size_m = n.number("floor_size_m", w.floor_size_m, 0.5, 1000);
  w.floor_texture =
      n.choice("floor_texture", w.floor_texture, {"grass", "checker", "random", "solid"});
  w.floor_tile_m = n.number("floor_tile_m", w.floor_tile_m, 0.01, 100);
  w.walls = n.get<bool>("walls", w.walls);
  w.room_size_m = n.number("room_size_m", w.room_size_m, 0.5, 1000);
  w.wall_height_m = n.number("wall_height_m", w.wall_height_m, 0.1, 100);
  w.wall_texture =
      n.choice("wall_texture", w.wall_texture, {"brick", "random", "checker", "solid"});
  w.texture_seed = n.integer("texture_seed", w.texture_seed);
  if (n.has("posters")) {
    const ConfigNode list = n.child("posters");
    require(list.is_sequence(), "{}: 'world.posters' must be a list", list.where());
    w.posters.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const ConfigNode p = list.at(i);
      p.check_keys({"centre", "yaw_deg", "side_m", "border_m", "colour_bgr", "motion"});
      PosterConfig c;
      c.centre = parse_vec3(p, "centre", c.centre);
      c.yaw = deg2rad(p.number("yaw_deg", geometry::rad2deg(c.yaw), -360, 360));
      c.side_m = p.number("side_m", c.side_m, 0.01, 10);
      c.border_m = p.number("border_m", c.border_m, 0, 10);
      const auto col = p.numbers("colour_bgr", {0, 0, 220}, 3);
      for (int k = 0; k < 3; ++k) {
        require(col[k] >= 0 && col[k] <= 255, "{}: colour_bgr values must be 0..255", p.where());
        c.colour_bgr[k] = static_cast<int>(col[k]);
      }
      parse_motion(p.child("motion"), c.motion);
      w.posters.push_back(c);
    }
  }
  if (n.has("boxes")) {
    const ConfigNode list = n.child("boxes");
    require(list.is_sequence(), "{}: 'world.boxes' must be a list", list.where());
    w.boxes.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const ConfigNode b = list.at(i);
      b.check_keys({"centre", "size", "yaw_deg", "texture"});
      BoxConfig c;
      c.centre = parse_vec3(b, "centre", c.centre);
      c.size = parse_vec3(b, "size", c.size);
      require(c.size.minCoeff() > 0, "{}: box size must be positive", b.where());
      c.yaw = deg2rad(b.number("yaw_deg", 0.0, -360, 360));
      c.texture = b.choice("texture", c.texture, {"brick", "random", "checker", "solid"});
      w.boxes.push_back(c);
    }
  }
  if (n.has("planes")) {
    const ConfigNode list = n.child("planes");
    require(list.is_sequence(), "{}: 'world.planes' must be a list", list.where());
    w.planes.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const ConfigNode p = list.at(i);
      p.check_keys({"centre", "yaw_deg", "size", "texture", "tile_m"});
      PlaneConfig c;
      c.centre = parse_vec3(p, "centre", c.centre);
      c.yaw = deg2rad(p.number("yaw_deg", geometry::rad2deg(c.yaw), -360, 360));
      const auto size = p.numbers("size", {c.width_m, c.height_m}, 2);
      require(size[0] > 0 && size[1] > 0, "{}: plane size must be positive", p.where());
      c.width_m = size[0];
      c.height_m = size[1];
      c.texture = p.choice("texture", c.texture, {"brick", "random", "checker", "solid", "grass"});
      c.tile_m = p.number("tile_m", c.tile_m, 0.01, 1000);
      w.planes.push_back(c);
    }
  }
}

void parse_camera(const ConfigNode& n, CameraConfig& c) {
  if (!n.defined()) return;
  n.check_keys({"width", "height", "fx", "fy", "cx", "cy", "hfov_deg", "distortion", "mount",
                "noise_sigma", "supersample", "latency_frames", "mipmaps"});
  auto& K = c.intrinsics;
  const int old_w = K.width, old_h = K.height;
  K.width = n.integer("width", K.width);
  K.height = n.integer("height", K.height);
  require(K.width > 0 && K.height > 0 && K.width <= 8192 && K.height <= 8192,
          "{}: camera size {}x{} is impossible (expected 1..8192 pixels each way)", n.where(),
          K.width, K.height);
  if (K.width != old_w || K.height != old_h) {
    // Keep the field of view when only the size changes.
    K = K.scaled(K.width, K.height);
  }
  if (n.has("hfov_deg")) {
    const double hfov = deg2rad(n.number("hfov_deg", 60, 1, 170));
    K.fx = K.fy = 0.5 * K.width / std::tan(0.5 * hfov);
  }
  K.fx = n.number("fx", K.fx, 1e-3, 1e6);
  K.fy = n.number("fy", K.fy, 1e-3, 1e6);
  K.cx = n.number("cx", 0.5 * K.width - 0.5, -1e5, 1e5);
  K.cy = n.number("cy", 0.5 * K.height - 0.5, -1e5, 1e5);
  const auto d = n.numbers("distortion", {0, 0, 0, 0, 0}, 5);
  for (int i = 0; i < 5; ++i) c.distortion.k[i] = d[i];
  c.mount = parse_mount(n.child("mount"), c.mount);
  c.noise_sigma = n.number("noise_sigma", c.noise_sigma, 0, 100);
  c.supersample = n.integer("supersample", c.supersample, 1, 4);
  c.latency_frames = n.integer("latency_frames", c.latency_frames, 0, 100);
  c.mipmaps = n.get<bool>("mipmaps", c.mipmaps);
}

void parse_robot(const ConfigNode& n, Scenario& s) {
  if (!n.defined()) return;
  n.check_keys(
      {"wheel_radius", "axle_length", "max_wheel_speed", "max_wheel_accel", "start", "odometry"});
  auto& d = s.drive;
  d.wheel_radius = n.number("wheel_radius", d.wheel_radius, 1e-3, 10);
  d.axle_length = n.number("axle_length", d.axle_length, 1e-3, 10);
  d.max_wheel_speed = n.number("max_wheel_speed", d.max_wheel_speed, 1e-3, 1e4);
  d.max_wheel_accel = n.number("max_wheel_accel", d.max_wheel_accel, 1e-3, 1e5);
  s.start = parse_pose(n.child("start"), s.start);
  if (n.has("odometry")) {
    const ConfigNode o = n.child("odometry");
    o.check_keys({"wheel_speed_sigma", "slip_left", "slip_right", "radius_error"});
    s.odometry.wheel_speed_sigma = o.number("wheel_speed_sigma", 0.0, 0, 1);
    s.odometry.slip_left = o.number("slip_left", 0.0, -0.99, 0.99);
    s.odometry.slip_right = o.number("slip_right", 0.0, -0.99, 0.99);
    s.odometry.radius_error = o.number("radius_error", 0.0, -0.5, 0.5);
  }
}

void parse_faults(const ConfigNode& n, Scenario& s) {
  if (!n.defined()) return;
  n.check_keys({"drop_probability", "drop_burst_frames", "latency_spike_probability",
                "latency_spike_frames", "blur_probability", "blur_px", "noise_burst_probability",
                "noise_burst_sigma", "command_loss_probability"});
  auto& c = s.camera_faults;
  c.drop_probability = n.number("drop_probability", c.drop_probability, 0, 0.99);
  c.drop_burst_frames = n.integer("drop_burst_frames", c.drop_burst_frames, 1, 10000);
  c.latency_spike_probability =
      n.number("latency_spike_probability", c.latency_spike_probability, 0, 0.99);
  c.latency_spike_frames = n.integer("latency_spike_frames", c.latency_spike_frames, 1, 1000);
  c.blur_probability = n.number("blur_probability", c.blur_probability, 0, 0.99);
  c.blur_px = n.number("blur_px", c.blur_px, 1, 200);
  c.noise_burst_probability =
      n.number("noise_burst_probability", c.noise_burst_probability, 0, 0.99);
  c.noise_burst_sigma = n.number("noise_burst_sigma", c.noise_burst_sigma, 0, 255);
  s.robot_faults.command_loss_probability =
      n.number("command_loss_probability", s.robot_faults.command_loss_probability, 0, 0.99);
}

void parse_safety(const ConfigNode& n, robot::SafetyFilter::Options& o) {
  if (!n.defined()) return;
  n.check_keys({"max_v", "max_omega", "max_accel_v", "max_accel_omega", "watchdog_timeout_s"});
  o.max_v = n.number("max_v", o.max_v, 1e-6, 100);
  o.max_omega = n.number("max_omega", o.max_omega, 1e-6, 100);
  o.max_accel_v = n.number("max_accel_v", o.max_accel_v, 1e-6, 1000);
  o.max_accel_omega = n.number("max_accel_omega", o.max_accel_omega, 1e-6, 1000);
  o.watchdog_timeout_s = n.number("watchdog_timeout_s", o.watchdog_timeout_s, 1e-3, 1000);
}

}  // namespace

Scenario parse_scenario(const ConfigNode& root) {
  root.check_keys({"name", "description", "system", "run", "world", "camera", "robot", "safety",
                   "faults", "perception", "controller"});
  Scenario s;
  s.source = root.file();
  s.name = root.get<std::string>("name", std::filesystem::path(root.file()).stem().string());
  s.description = root.get<std::string>("description", "");
  s.system = root.get<std::string>("system", s.system);
  const SystemInfo& system = find_system(s.system, root.where("system"));
  const ConfigNode run = root.child("run");
  if (run.defined()) {
    run.check_keys({"dt", "max_time", "seed", "video", "settle_steps", "success_feature_px",
                    "lost_timeout_s", "save_frames"});
    s.run.dt = run.number("dt", s.run.dt, 1e-4, 10);
    s.run.max_time = run.number("max_time", s.run.max_time, 1e-3, 1e5);
    s.run.seed = run.integer("seed", s.run.seed, 0);
    s.run.video = run.get<bool>("video", s.run.video);
    s.run.settle_steps = run.integer("settle_steps", s.run.settle_steps, 0, 10000);
    s.run.lost_timeout_s = run.number("lost_timeout_s", s.run.lost_timeout_s, 0, 1e4);
    s.run.success_feature_px = run.number("success_feature_px", s.run.success_feature_px, 0, 1e4);
    s.run.save_frames = run.get<bool>("save_frames", s.run.save_frames);
  }
  parse_world(root.child("world"), s.world);
  parse_camera(root.child("camera"), s.camera);
  parse_robot(root.child("robot"), s);
  parse_safety(root.child("safety"), s.safety);
  parse_faults(root.child("faults"), s);
  s.safety.drive = s.drive;
  s.perception_node = root.child("perception");
  s.controller_node = root.child("controller");
  s.config = system.parse(s);
  return s;
}

ConfigNode load_scenario_node(const std::string& path, const std::vector<std::string>& overrides) {
  ConfigNode root;
  if (path.empty()) {
    const auto& builtins = builtin_scenarios();
    auto it = std::find_if(builtins.begin(), builtins.end(),
                           [](const auto& b) { return b.first == "default"; });
    require(it != builtins.end(), "no built-in default scenario");
    root = ConfigNode::load_string(it->second, "<built-in default>");
  } else if (!std::filesystem::exists(path)) {
    // A bare name picks a built-in scenario ("ibvs-colour-left").
    const auto& builtins = builtin_scenarios();
    auto it = std::find_if(builtins.begin(), builtins.end(),
                           [&](const auto& b) { return b.first == path; });
    if (it == builtins.end())
      fail("{}: no such file (and no built-in scenario of that name)", path);
    root = ConfigNode::load_string(it->second, "<built-in " + path + ">");
  } else {
    root = ConfigNode::load_file(path);
  }
  for (const auto& o : overrides) root.apply_override(o);
  return root;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario s = parse_scenario(load_scenario_node(path, overrides));
  if (path.empty()) s.source = "<built-in default>";
  return s;
}

}  // namespace visnav::runtime
