#include "visnav/runtime/scenario.hpp"

#include <filesystem>
#include <functional>

#include "visnav/core/error.hpp"
#include "visnav/runtime/system.hpp"

namespace visnav::runtime {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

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

const nlohmann::ordered_json& waypoints_schema() {
  static const nlohmann::ordered_json s = {
      {"type", "array"},
      {"items",
       {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}}},
      {"minItems", 2}};
  return s;
}

const ConfigTable<geometry::Pose2>& pose_keys() {
  static const auto t = ConfigTable<geometry::Pose2>()
                            .number("x", &geometry::Pose2::x, -kInf, kInf, "m", "position x")
                            .number("y", &geometry::Pose2::y, -kInf, kInf, "m", "position y")
                            .degrees("theta_deg", &geometry::Pose2::theta, -360, 360,
                                     "heading, from the x axis, counter-clockwise");
  return t;
}

const ConfigTable<planning::SpeedProfileOptions>& speed_profile_keys() {
  using O = planning::SpeedProfileOptions;
  static const auto t =
      ConfigTable<O>()
          .number("max_v", &O::max_speed, 0.01, 10, "m/s", "top speed along the path")
          .number("max_accel", &O::max_accel, 0.01, 100, "m/s^2", "tangential acceleration limit")
          .number("max_lateral_accel", &O::max_lateral_accel, 0.01, 100, "m/s^2",
                  "v^2 kappa limit: slows the robot in curves");
  return t;
}

const ConfigTable<control::BacksteppingGains>& backstepping_keys() {
  using G = control::BacksteppingGains;
  static const auto t =
      ConfigTable<G>()
          .number("zeta", &G::zeta, 0.01, 10, "", "damping of the backstepping tracker")
          .number("g", &G::g, 0.01, 1000, "", "gain of the backstepping tracker");
  return t;
}

const ConfigTable<robot::CameraMount>& mount_keys() {
  using M = robot::CameraMount;
  static const auto t =
      ConfigTable<M>()
          .numbers("position", &M::position, 3, -kInf, kInf, "m",
                   "optical centre in the base frame (x forward, y left, z up)")
          .degrees("pitch_deg", &M::pitch, -89, 89, "tilt, positive down towards the floor")
          .degrees("yaw_deg", &M::yaw, -180, 180, "pan, positive to the left");
  return t;
}

namespace {

using geometry::deg2rad;

constexpr int kIntMax = std::numeric_limits<int>::max();
const std::vector<std::string> kTextures{"brick", "random", "checker", "solid"};

const ConfigTable<RunConfig>& run_keys() {
  using R = RunConfig;
  static const auto t =
      ConfigTable<R>()
          .number("dt", &R::dt, 1e-4, 10, "s", "control period (one camera frame per step)")
          .number("max_time", &R::max_time, 1e-3, 1e5, "s", "the run ends as timed out after this")
          .integer("seed", &R::seed, 0, kIntMax, "", "seed of every random draw of the run")
          .flag("video", &R::video, "write video.avi")
          .integer("settle_steps", &R::settle_steps, 0, 10000, "steps",
                   "steps at zero command after convergence, before the run ends")
          .number("lost_timeout_s", &R::lost_timeout_s, 0, 1e4, "s",
                  "the run ends as lost after this long without the target")
          .flag("save_frames", &R::save_frames,
                "save every camera frame losslessly into frames/, for `visnav drive` replays");
  return t;
}

const ConfigTable<SuccessLimits>& success_keys() {
  using L = SuccessLimits;
  static const auto t =
      ConfigTable<L>()
          .number("position_m", &L::position_m, 0, 100, "m",
                  "servoing: the true final position within this of the goal")
          .default_from("the system's: 0.05 (epipolar homing: 0.10, the paper's)")
          .number("heading_deg", &L::heading_deg, 0, 180, "deg",
                  "servoing: the true final heading within this of the goal's")
          .default_from("the system's: 2")
          .number("object_m", &L::object_m, 0, 100, "m",
                  "exploration: the object the system reports within this of the true one")
          .number("min_occupied_iou", &L::min_occupied_iou, 0, 1, "",
                  "mapping: intersection over union of the map's occupied cells and the truth's")
          .number("max_drift_percent", &L::max_drift_percent, 0, 100, "%",
                  "mapping: the visual odometry's final position error, % of the path");
  return t;
}

const ConfigTable<SweepDefaults>& sweep_keys() {
  using D = SweepDefaults;
  auto domain = [](const ConfigNode& n, const D& d) {
    for (const auto& r : {d.x, d.y, d.theta_deg})
      require(r[0] <= r[1], "{}: a sweep range must be [low, high]", n.where());
  };
  static const auto t =
      ConfigTable<D>()
          .numbers("x", &D::x, 2, -1e5, 1e5, "m", "start x range [low, high]")
          .numbers("y", &D::y, 2, -1e5, 1e5, "m", "start y range [low, high]")
          .numbers("theta_deg", &D::theta_deg, 2, -360, 360, "deg", "start heading range")
          .numbers("face", &D::face, 2, -1e5, 1e5, "m",
                   "theta_deg is relative to the heading that faces this point (default: absolute)")
          .integer("starts", &D::starts, 1, 10'000'000, "", "random starts of `visnav sweep`")
          .text("why", &D::why, "why these are the starts a user of the system would try")
          .check([domain](const ConfigNode& n, const D& d) { domain(n, d); })
          .check([](const ConfigNode& n, const D&) {
            const bool any = n.has("x") || n.has("y") || n.has("theta_deg") || n.has("face");
            require(!any || (n.has("x") && n.has("y") && n.has("theta_deg")),
                    "{}: a sweep domain needs x, y and theta_deg", n.where());
          });
  return t;
}

const ConfigTable<sim::Sun>& sun_keys() {
  using S = sim::Sun;
  static const auto t =
      ConfigTable<S>()
          .flag("shadows", &S::shadows,
                "light the scene by the sun: obstacles cast shadows (false: unlit, as before)")
          .number("azimuth_deg", &S::azimuth_deg, -360, 360, "deg",
                  "direction towards the sun, from +x towards +y")
          .number("elevation_deg", &S::elevation_deg, 1, 90, "deg", "the sun above the horizon")
          .number("ambient", &S::ambient, 0, 1, "", "brightness in shadow (fraction of lit)")
          .number("map_cell_m", &S::map_cell_m, 0.005, 1, "m", "shadow map resolution")
          .number("bias_m", &S::bias_m, 0, 1, "m",
                  "a point this near its occluder is lit (against self-shadowing)");
  return t;
}

const ConfigTable<sim::OutdoorSceneOptions>& outdoor_keys() {
  using O = sim::OutdoorSceneOptions;
  static const auto t =
      ConfigTable<O>()
          .integer("seed", &O::seed, 0, kIntMax, "", "seed of the terrain and the obstacles")
          .numbers("min_xy", &O::min_xy, 2, -1e5, 1e5, "m", "ground extent, lower corner")
          .numbers("max_xy", &O::max_xy, 2, -1e5, 1e5, "m", "ground extent, upper corner")
          .number("slope", &O::slope, -1, 1, "m/m", "ground rise per metre along +x")
          .number("roughness_m", &O::roughness_m, 0, 1, "m", "amplitude of the undulations")
          .integer("obstacles", &O::random_obstacles, 0, 10000, "",
                   "boxes and cylinders placed at random outside the corridor")
          .number("corridor_half_width_m", &O::corridor_half_width_m, 0, 100, "m",
                  "kept free of obstacles either side of the corridor (0: none)")
          .number("corridor_amplitude_m", &O::corridor_amplitude_m, 0, 100, "m",
                  "the corridor's line: amplitude sin(2 pi x / period)")
          .number("corridor_period_m", &O::corridor_period_m, 0.1, 1e4, "m",
                  "period of the corridor's line")
          .flag("ball", &O::ball, "a red ball of radius 0.25 m at ball_xy")
          .numbers("ball_xy", &O::ball_xy, 2, -1e5, 1e5, "m", "where the ball lies")
          .section("sun", &O::sun, sun_keys(), "the renderer's sun and its cast shadows")
          .check([](const ConfigNode& n, const O& o) {
            require((o.max_xy - o.min_xy).minCoeff() > 1.0,
                    "{}: 'outdoor.max_xy' must exceed 'min_xy' by more than 1 m each way",
                    n.where());
          });
  return t;
}

const ConfigTable<sim::Motion>& motion_keys() {
  using M = sim::Motion;
  static const auto t =
      ConfigTable<M>()
          .numbers("velocity", &M::velocity, 2, -100, 100, "m/s", "constant drift in x, y")
          .numbers("amplitude", &M::amplitude, 2, -1000, 1000, "m",
                   "sinusoidal oscillation in x, y")
          .number("period_s", &M::period_s, 0, 1e5, "s", "period of the oscillation")
          .number("start_s", &M::start_s, 0, 1e5, "s", "the motion starts at this time")
          .number("stop_s", &M::stop_s, 0, 1e5, "s", "and stops at this one (default: never)")
          .check([](const ConfigNode& n, const M& m) {
            require(m.amplitude.isZero(0.0) || m.period_s > 0,
                    "{}: a motion 'amplitude' needs 'period_s' > 0", n.where());
            require(m.stop_s > m.start_s, "{}: motion 'stop_s' must be after 'start_s'",
                    n.where());
          });
  return t;
}

const ConfigTable<PosterConfig>& poster_keys() {
  using P = PosterConfig;
  static const auto t =
      ConfigTable<P>()
          .numbers("centre", &P::centre, 3, -1e5, 1e5, "m", "centre of the coloured square")
          .degrees("yaw_deg", &P::yaw, -360, 360, "direction the poster faces (its normal)")
          .number("side_m", &P::side_m, 0.01, 10, "m", "side of the coloured square")
          .number("border_m", &P::border_m, 0, 10, "m", "white border around it")
          .numbers("colour_bgr", &P::colour_bgr, 3, 0, 255, "", "colour of the square, BGR")
          .section("motion", &P::motion, motion_keys(), "a moving target (default: static)");
  return t;
}

const ConfigTable<BoxConfig>& box_keys() {
  using B = BoxConfig;
  static const auto t =
      ConfigTable<B>()
          .numbers("centre", &B::centre, 3, -1e5, 1e5, "m", "centre of the box")
          .numbers("size", &B::size, 3, 0, 1e5, "m", "extent along its x, y, z")
          .degrees("yaw_deg", &B::yaw, -360, 360, "rotation about the vertical")
          .choice("texture", &B::texture, kTextures, "surface texture")
          .check([](const ConfigNode& n, const B& b) {
            require(b.size.minCoeff() > 0, "{}: box size must be positive", n.where());
          });
  return t;
}

const ConfigTable<PlaneConfig>& plane_keys() {
  using P = PlaneConfig;
  static const auto t =
      ConfigTable<P>()
          .numbers("centre", &P::centre, 3, -1e5, 1e5, "m", "centre of the plane")
          .degrees("yaw_deg", &P::yaw, -360, 360, "direction the textured side faces")
          .custom(
              "size",
              {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2},
               {"maxItems", 2}},
              "m", "width and height",
              [](const ConfigNode& n, const std::string& key, P& p) {
                const auto size = n.numbers(key, {p.width_m, p.height_m}, 2);
                require(size[0] > 0 && size[1] > 0, "{}: plane size must be positive",
                        n.where());
                p.width_m = size[0];
                p.height_m = size[1];
              },
              [](const P& p) { return nlohmann::ordered_json{p.width_m, p.height_m}; })
          .choice("texture", &P::texture, {"brick", "random", "checker", "solid", "grass"},
                  "surface texture")
          .number("tile_m", &P::tile_m, 0.01, 1000, "m", "one texture repetition per this");
  return t;
}

const ConfigTable<WorldConfig>& world_keys() {
  using W = WorldConfig;
  static const auto t =
      ConfigTable<W>()
          .choice("type", &W::type, {"room", "outdoor"},
                  "room (floor, walls, posters, boxes, planes) or outdoor terrain")
          .section("outdoor", &W::outdoor, outdoor_keys(), "the terrain of type outdoor")
          .number("floor_size_m", &W::floor_size_m, 0.5, 1000, "m", "side of the square floor")
          .choice("floor_texture", &W::floor_texture, {"grass", "checker", "random", "solid"},
                  "floor texture")
          .number("floor_tile_m", &W::floor_tile_m, 0.01, 100, "m",
                  "one floor texture repetition per this")
          .flag("walls", &W::walls, "four walls around the room")
          .number("room_size_m", &W::room_size_m, 0.5, 1000, "m", "side of the square room")
          .number("wall_height_m", &W::wall_height_m, 0.1, 100, "m", "height of the walls")
          .choice("wall_texture", &W::wall_texture, kTextures, "wall texture")
          .list("posters", &W::posters, poster_keys(), "coloured square targets")
          .list("boxes", &W::boxes, box_keys(), "textured boxes (obstacles)")
          .list("planes", &W::planes, plane_keys(), "vertical textured planes (walls, panels)")
          .integer("texture_seed", &W::texture_seed, std::numeric_limits<int>::min(), kIntMax,
                   "", "seed of the procedural textures")
          .check([](const ConfigNode& n, const W& w) {
            require(w.type == "outdoor" || !n.has("outdoor"),
                    "{}: 'world.outdoor' needs 'world.type: outdoor'", n.where());
          });
  return t;
}

const ConfigTable<CameraConfig>& camera_keys() {
  using C = CameraConfig;
  const nlohmann::ordered_json size = {{"type", "integer"}, {"minimum", 1}, {"maximum", 8192}};
  const nlohmann::ordered_json pixel = {{"type", "number"}, {"minimum", -1e5}, {"maximum", 1e5}};
  static const auto t =
      ConfigTable<C>()
          // Read together: a new size keeps the field of view.
          .custom("width", size, "px", "image width (a new size keeps the field of view)",
                  [](const ConfigNode& n, const std::string&, C& c) {
                    auto& K = c.intrinsics;
                    const int w = n.integer("width", K.width), h = n.integer("height", K.height);
                    require(w > 0 && h > 0 && w <= 8192 && h <= 8192,
                            "{}: camera size {}x{} is impossible (expected 1..8192 pixels each "
                            "way)",
                            n.where(), w, h);
                    if (w != K.width || h != K.height) K = K.scaled(w, h);
                  },
                  [](const C& c) { return nlohmann::ordered_json(c.intrinsics.width); })
          .custom("height", size, "px", "image height (read with width)",
                  [](const ConfigNode&, const std::string&, C&) {},
                  [](const C& c) { return nlohmann::ordered_json(c.intrinsics.height); })
          .custom("hfov_deg", {{"type", "number"}, {"minimum", 1}, {"maximum", 170}}, "deg",
                  "horizontal field of view: sets fx = fy",
                  [](const ConfigNode& n, const std::string& key, C& c) {
                    if (!n.has(key)) return;
                    const double hfov = deg2rad(n.number(key, 60, 1, 170));
                    c.intrinsics.fx = c.intrinsics.fy = 0.5 * c.intrinsics.width / std::tan(0.5 * hfov);
                  })
          .number("fx", [](C& c) -> double& { return c.intrinsics.fx; }, 1e-3, 1e6, "px",
                  "focal length in x")
          .number("fy", [](C& c) -> double& { return c.intrinsics.fy; }, 1e-3, 1e6, "px",
                  "focal length in y")
          .custom("cx", pixel, "px", "principal point x",
                  [](const ConfigNode& n, const std::string& key, C& c) {
                    c.intrinsics.cx = n.number(key, 0.5 * c.intrinsics.width - 0.5, -1e5, 1e5);
                  })
          .default_from("the image centre, (width - 1) / 2")
          .custom("cy", pixel, "px", "principal point y",
                  [](const ConfigNode& n, const std::string& key, C& c) {
                    c.intrinsics.cy = n.number(key, 0.5 * c.intrinsics.height - 0.5, -1e5, 1e5);
                  })
          .default_from("the image centre, (height - 1) / 2")
          .numbers("distortion", [](C& c) -> auto& { return c.distortion.k; }, 5, -kInf, kInf, "",
                   "Brown-Conrady k1, k2, p1, p2, k3 (OpenCV order)")
          .section("mount", &C::mount, mount_keys(), "where the camera sits on the robot")
          .number("noise_sigma", &C::noise_sigma, 0, 100, "grey levels", "Gaussian pixel noise")
          .integer("supersample", &C::supersample, 1, 4, "", "rendering samples per pixel side")
          .integer("latency_frames", &C::latency_frames, 0, 100, "frames",
                   "frames delivered this many frames late")
          .flag("mipmaps", &C::mipmaps, "mip-mapped textures (no aliasing far away)");
  return t;
}

const ConfigTable<robot::DiffDriveParams>& drive_keys() {
  using D = robot::DiffDriveParams;
  static const auto t =
      ConfigTable<D>()
          .number("wheel_radius", &D::wheel_radius, 1e-3, 10, "m", "wheel radius")
          .number("axle_length", &D::axle_length, 1e-3, 10, "m",
                  "distance between the wheel contact points")
          .number("max_wheel_speed", &D::max_wheel_speed, 1e-3, 1e4, "rad/s", "wheel speed limit")
          .number("max_wheel_accel", &D::max_wheel_accel, 1e-3, 1e5, "rad/s^2",
                  "wheel acceleration limit");
  return t;
}

const ConfigTable<robot::OdometryNoise>& odometry_keys() {
  using O = robot::OdometryNoise;
  static const auto t =
      ConfigTable<O>()
          .number("wheel_speed_sigma", &O::wheel_speed_sigma, 0, 1, "",
                  "fractional noise of each wheel's measured speed")
          .number("slip_left", &O::slip_left, -0.99, 0.99, "",
                  "fraction of the left wheel's rotation lost to slip")
          .number("slip_right", &O::slip_right, -0.99, 0.99, "",
                  "fraction of the right wheel's rotation lost to slip")
          .number("radius_error", &O::radius_error, -0.5, 0.5, "",
                  "fractional error of the wheel radius the odometry assumes");
  return t;
}

const ConfigTable<Scenario>& robot_keys() {
  static const auto t =
      ConfigTable<Scenario>()
          .keys_of(&Scenario::drive, drive_keys())
          .section("start", &Scenario::start, pose_keys(), "the robot's pose at t = 0")
          .section("odometry", &Scenario::odometry, odometry_keys(), "wheel odometry errors");
  return t;
}

const ConfigTable<robot::SafetyFilter::Options>& safety_keys() {
  using O = robot::SafetyFilter::Options;
  static const auto t =
      ConfigTable<O>()
          .number("max_v", &O::max_v, 1e-6, 100, "m/s", "forward speed limit of every command")
          .number("max_omega", &O::max_omega, 1e-6, 100, "rad/s", "turn rate limit")
          .number("max_accel_v", &O::max_accel_v, 1e-6, 1000, "m/s^2", "acceleration limit")
          .number("max_accel_omega", &O::max_accel_omega, 1e-6, 1000, "rad/s^2",
                  "angular acceleration limit")
          .number("watchdog_timeout_s", &O::watchdog_timeout_s, 1e-3, 1000, "s",
                  "the robot stops when the newest observation is older than this");
  return t;
}

const ConfigTable<sim::CameraFaults>& camera_fault_keys() {
  using F = sim::CameraFaults;
  static const auto t =
      ConfigTable<F>()
          .number("drop_probability", &F::drop_probability, 0, 0.99, "",
                  "per delivered frame: a burst of dropped frames follows")
          .integer("drop_burst_frames", &F::drop_burst_frames, 1, 10000, "frames",
                   "frames lost per burst (its shortest, with drop_burst_max_frames)")
          .integer("drop_burst_max_frames", &F::drop_burst_max_frames, 0, 10000, "frames",
                   "the longest burst, lengths uniform in between (0: fixed length)")
          .check([](const ConfigNode& n, const F& f) {
            require(f.drop_burst_max_frames == 0 || f.drop_burst_max_frames >= f.drop_burst_frames,
                    "{}: 'faults.drop_burst_max_frames' = {} is below drop_burst_frames = {}",
                    n.where(), f.drop_burst_max_frames, f.drop_burst_frames);
          })
          .number("latency_spike_probability", &F::latency_spike_probability, 0, 0.99, "",
                  "per frame: a latency spike starts")
          .integer("latency_spike_frames", &F::latency_spike_frames, 1, 1000, "frames",
                   "a spike delivers frames this many frames old")
          .number("blur_probability", &F::blur_probability, 0, 0.99, "",
                  "per frame: horizontal motion blur")
          .number("blur_px", &F::blur_px, 1, 200, "px", "length of the blur")
          .number("noise_burst_probability", &F::noise_burst_probability, 0, 0.99, "",
                  "per frame: a burst of Gaussian noise")
          .number("noise_burst_sigma", &F::noise_burst_sigma, 0, 255, "grey levels",
                  "sigma of the noise burst");
  return t;
}

const ConfigTable<sim::Faults>& fault_keys() {
  using F = sim::Faults;
  // Keys are read in table order: `profile` first, so the keys given next to it override it.
  static const auto t =
      ConfigTable<F>()
          .named("profile", std::identity(), sim::fault_profiles(),
                 "a named set of all the faults below (standard: README.md, Faults); the keys "
                 "given next to it override its values")
          .keys_of(&F::camera, camera_fault_keys())
          .number("command_loss_probability",
                  [](F& f) -> double& { return f.robot.command_loss_probability; }, 0, 0.99, "",
                  "per command: lost (the robot keeps the last one)")
          .number("outlier_match_fraction", &F::outlier_match_fraction, 0, 1, "",
                  "of the matches handed to a robust estimator, made wrong (epipolar-homing, "
                  "visual-map, stereo odometry)");
  return t;
}

const ConfigTable<Scenario>& scenario_keys() {
  using S = Scenario;
  const nlohmann::ordered_json any_section = {{"type", "object"}};
  static const auto t =
      ConfigTable<S>()
          .custom("name", {{"type", "string"}}, "", "the run's name",
                  [](const ConfigNode& n, const std::string& key, S& s) {
                    s.name = n.get<std::string>(
                        key, std::filesystem::path(n.file()).stem().string());
                  })
          .default_from("the file's name")
          .text("description", &S::description, "one line on what the scenario shows")
          .custom("system", {{"type", "string"}}, "", "the system that runs (`visnav systems`)",
                  [](const ConfigNode& n, const std::string& key, S& s) {
                    s.system = n.get<std::string>(key, s.system);
                    find_system(s.system, n.where(key));  // names the known ones otherwise
                  },
                  [](const S& s) { return nlohmann::ordered_json(s.system); })
          .section("run", &S::run, run_keys(), "the run: time step, length, seed, outputs")
          .custom("success", success_keys().schema(), "",
                  "what the run must reach, judged on the simulator's truth",
                  [](const ConfigNode& n, const std::string& key, S& s) {
                    s.success = find_system(s.system).success;
                    success_keys().read(n.child(key), s.success);
                  })
          .custom("sweep", sweep_keys().schema(), "",
                  "the starts a user would try: `visnav sweep`'s default domain",
                  [](const ConfigNode& n, const std::string& key, S& s) {
                    const ConfigNode c = n.child(key);
                    sweep_keys().read(c, s.sweep);
                    s.sweep.has_domain = c.has("x");
                    s.sweep.facing = c.has("face");
                  })
          .section("world", &S::world, world_keys(), "the simulated world")
          .section("camera", &S::camera, camera_keys(), "the camera and its calibration")
          .section("robot", std::identity(), robot_keys(), "the robot's drive and start")
          .section("safety", &S::safety, safety_keys(), "the safety filter on every command")
          .section("faults", &S::faults, fault_keys(),
                   "injected camera, robot and matching faults")
          .custom("perception", any_section, "", "the system's perception (its keys below)",
                  [](const ConfigNode& n, const std::string& key, S& s) {
                    s.perception_node = n.child(key);
                  })
          .custom("controller", any_section, "", "the system's controller (its keys below)",
                  [](const ConfigNode& n, const std::string& key, S& s) {
                    s.controller_node = n.child(key);
                  });
  return t;
}

}  // namespace

Scenario parse_scenario(const ConfigNode& root) {
  Scenario s;
  s.source = root.file();
  scenario_keys().read(root, s);
  s.safety.drive = s.drive;
  s.config = find_system(s.system).parse(s);
  return s;
}

nlohmann::ordered_json scenario_schema(const std::string& system) {
  static const Scenario defaults;
  nlohmann::ordered_json schema = scenario_keys().schema(defaults);
  auto& props = schema["properties"];
  const auto sections = [&](const SystemInfo& info, nlohmann::ordered_json& into) {
    const nlohmann::ordered_json own =
        info.schema ? info.schema()
                    : nlohmann::ordered_json{{"perception", {{"type", "object"}}},
                                             {"controller", {{"type", "object"}}}};
    for (const char* key : {"perception", "controller"}) {
      nlohmann::ordered_json p = own.at(key);
      p["description"] = fmt::format("the {} of {}", key, info.name);
      into[key] = std::move(p);
    }
  };
  if (!system.empty()) {
    const SystemInfo& info = find_system(system);
    props["system"]["const"] = info.name;
    sections(info, props);
  } else {
    props["system"]["enum"] = nlohmann::ordered_json::array();
    nlohmann::ordered_json cases = nlohmann::ordered_json::array();
    for (const SystemInfo& info : systems()) {
      props["system"]["enum"].push_back(info.name);
      nlohmann::ordered_json then = {{"properties", nlohmann::ordered_json::object()}};
      sections(info, then["properties"]);
      cases.push_back({{"if", {{"properties", {{"system", {{"const", info.name}}}}},
                               {"required", {"system"}}}},
                       {"then", then}});
      // An absent `system` is the default one.
      if (info.name == defaults.system)
        cases.push_back({{"if", {{"not", {{"required", {"system"}}}}}}, {"then", then}});
    }
    schema["allOf"] = std::move(cases);
  }
  nlohmann::ordered_json out = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                                {"title", system.empty() ? "visnav scenario"
                                                         : "visnav scenario of " + system}};
  out.update(schema);
  return out;
}

std::string scenario_keys_markdown() {
  const nlohmann::ordered_json schema = scenario_keys().schema(Scenario());
  std::string out =
      "<!-- Generated by `visnav schema --markdown` from the parser's tables; "
      "tests/runtime/schema_test checks that it matches. Do not edit. -->\n"
      "# Scenario keys\n\n"
      "Every key a scenario file may hold: its type, range, unit, default and meaning. An unknown "
      "key is an error naming the file, the line and the nearest valid key; `visnav schema` "
      "prints the same as a JSON Schema for editors.\n\n## The scenario\n\n";
  nlohmann::ordered_json top = schema;
  for (auto& [name, p] : top["properties"].items())
    if (p.contains("properties")) p = {{"type", "object"}, {"description", p["description"]}};
  out += config_key_table(top) + "\n";
  for (const auto& [name, p] : schema["properties"].items())
    if (p.contains("properties"))
      out += fmt::format("## `{}`: {}\n\n{}\n", name, p.value("description", ""),
                         config_key_table(p, name + "."));
  for (const SystemInfo& info : systems()) {
    if (!info.schema) continue;
    const nlohmann::ordered_json own = info.schema();
    out += fmt::format("## System `{}`\n\n{} ([{}]({})).\n\n", info.name, info.description,
                       info.docs, info.docs.substr(info.docs.find('/') + 1));
    for (const char* key : {"perception", "controller"})
      out += fmt::format("### `{}`\n\n{}\n", key,
                         config_key_table(own.at(key), std::string(key) + "."));
  }
  return out;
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
