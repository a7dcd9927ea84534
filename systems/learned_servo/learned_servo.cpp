#include "systems/learned_servo/learned_servo.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>

#include "visnav/control/ibvs.hpp"
#include "visnav/core/config_table.hpp"
#include "visnav/core/error.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/learning/goal_regressor.hpp"
#include "visnav/learning/model_cache.hpp"
#include "visnav/learning/onnx_regressor.hpp"
#include "visnav/learning/servo_perception.hpp"
#include "visnav/robot/diff_drive.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/vision/colour_target.hpp"

namespace visnav::systems {

namespace fs = std::filesystem;
using Type = LearnedServoConfig::Type;

namespace {

using C = LearnedServoConfig;

/// perception.assumed.mount's schema: its position defaults to camera.mount's, its angles to 0.
nlohmann::ordered_json assumed_mount_schema() {
  static const robot::CameraMount level;
  nlohmann::ordered_json schema = mount_keys().schema(level);
  auto& position = schema["properties"]["position"];
  position.erase("default");
  position["x-default"] = "camera.mount.position";
  return schema;
}

const ConfigTable<C>& assumed_keys() {
  static const auto t =
      ConfigTable<C>()
          // As before: a given mount starts from camera.mount's position, with level angles.
          .custom("mount", assumed_mount_schema(), "",
                  "the camera mount the analytic law believes (default: camera.mount)",
                  [](const ConfigNode& n, const std::string& key, C& c) {
                    const ConfigNode m = n.child(key);
                    if (!m.defined()) return;
                    c.assumed_mount.pitch = 0.0;
                    c.assumed_mount.yaw = 0.0;
                    mount_keys().read(m, c.assumed_mount);
                  })
          .number(
              "fx", [](C& c) -> double& { return c.assumed.fx; }, 1, 1e5, "px",
              "focal length in x the system believes")
          .default_from("camera.fx")
          .number(
              "fy", [](C& c) -> double& { return c.assumed.fy; }, 1, 1e5, "px",
              "focal length in y the system believes")
          .default_from("camera.fy")
          .number(
              "cx", [](C& c) -> double& { return c.assumed.cx; }, -1e5, 1e5, "px",
              "principal point x the system believes")
          .default_from("camera.cx")
          .number(
              "cy", [](C& c) -> double& { return c.assumed.cy; }, -1e5, 1e5, "px",
              "principal point y the system believes")
          .default_from("camera.cy");
  return t;
}

const ConfigTable<C>& perception_keys() {
  static const auto t =
      ConfigTable<C>()
          .integer("min_area_px", &C::min_area_px, 1, 1 << 24, "px",
                   "smallest blob taken for a colour square (pixel count)")
          .section("assumed", std::identity(), assumed_keys(),
                   "what the system believes the camera is (default: the scenario's camera)");
  return t;
}

const ConfigTable<control::LearnedController::Options>& learned_keys() {
  using O = control::LearnedController::Options;
  static const auto t =
      ConfigTable<O>()
          .flag("align_first", &O::align_first,
                "remove the epipolar rotation first (the paper's order)")
          .number("align_tol_deg", &O::align_tol_deg, 0.01, 90, "deg", "... until it is below this")
          .number("align_gain", &O::align_gain, 1e-3, 100, "1/s",
                  "omega = -align_gain * rotation while aligning")
          .number(
              "k_v", [](O& o) -> double& { return o.gains.k_v; }, 1e-3, 100, "1/s",
              "posture law: forward gain")
          .number(
              "k_heading", [](O& o) -> double& { return o.gains.k_heading; }, 1e-3, 100, "1/s",
              "posture law: heading gain")
          .number(
              "lookahead", [](O& o) -> double& { return o.gains.lookahead; }, 1e-3, 100, "",
              "posture law: carrot distance / remaining distance")
          .number(
              "max_heading_deg", [](O& o) -> double& { return o.gains.max_heading_deg; }, 0.1, 90,
              "deg", "posture law: largest heading towards the carrot")
          .number(
              "reverse_v", [](O& o) -> double& { return o.gains.reverse_v; }, 1e-3, 10, "m/s",
              "back-up speed when the lateral error is too large for the remaining distance")
          .number("position_tol_m", &O::position_tol_m, 1e-4, 10, "m",
                  "converged: predicted offset below this ...")
          .number("heading_tol_deg", &O::heading_tol_deg, 1e-3, 90, "deg",
                  "... and heading difference below this ...")
          .integer("convergence_frames", &O::convergence_frames, 1, 10000, "frames",
                   "... for this many frames in a row (also the IBVS law's)")
          .number("border_margin_px", &O::border_margin_px, 0, 1e4, "px",
                  "visibility guard: never turn a point in this margin out of the image (0: off)")
          .number("border_gain", &O::border_gain, 0, 100, "1/s",
                  "visibility guard: turn a point in the margin back at this gain")
          .flag("view_window", &O::view_window,
                "visibility guard: clamp the desired heading to the headings that keep the "
                "points out of the margins")
          .check([](const ConfigNode&, const O& o) { o.gains.validate(); });
  return t;
}

const ConfigTable<control::FeatureChangeController::Options>& network_keys() {
  using O = control::FeatureChangeController::Options;
  static const auto t =
      ConfigTable<O>()
          .number(
              "k_v", [](O& o) -> double& { return o.gains.k_v; }, 1e-3, 100, "1/s",
              "the gain matrix K_p of (19): v = k_v * the network's dx")
          .number(
              "k_omega", [](O& o) -> double& { return o.gains.k_omega; }, 1e-3, 100, "1/s",
              "... omega = k_omega * the network's dtheta (then saturated to safety's limits)")
          .number("convergence_px", &O::convergence_px, 1e-3, 1000, "px",
                  "converged below this RMS feature error (for controller.convergence_frames)")
          .number("stall_time_s", &O::stall_time_s, 0, 1e4, "s",
                  "fails (stalled) when the error has not improved for this long (0: never)");
  return t;
}

const ConfigTable<C>& training_keys() {
  static const auto t =
      ConfigTable<C>()
          .integer(
              "samples", [](C& c) -> int& { return c.data.samples; }, 10, 10000000, "",
              "training postures drawn")
          .integer(
              "seed", [](C& c) -> std::uint64_t& { return c.data.seed; }, 0,
              std::numeric_limits<int>::max(), "",
              "seed of the postures, the weights and the validation split")
          // Two integers, with the old message.
          .custom(
              "hidden",
              {{"type", "array"},
               {"items", {{"type", "integer"}, {"minimum", 1}, {"maximum", 4096}}},
               {"minItems", 2},
               {"maxItems", 2}},
              "", "units of the two hidden layers",
              [](const ConfigNode& n, const std::string& key, C& c) {
                const auto h =
                    n.numbers(key, {double(c.mlp.hidden[0]), double(c.mlp.hidden[1])}, 2);
                for (int k = 0; k < 2; ++k) {
                  require(h[k] >= 1 && h[k] <= 4096 && h[k] == std::floor(h[k]),
                          "{}: hidden layer sizes must be integers in [1, 4096]", n.where(key));
                  c.mlp.hidden[k] = static_cast<int>(h[k]);
                }
              },
              [](const C& c) { return nlohmann::ordered_json(c.mlp.hidden); })
          .named(
              "method", [](C& c) -> learning::TrainMethod& { return c.mlp.method; },
              {{"rprop", learning::TrainMethod::kRprop},
               {"backprop", learning::TrainMethod::kBackprop}},
              "ANN_MLP's training method")
          .integer(
              "max_epochs", [](C& c) -> int& { return c.mlp.max_epochs; }, 10, 1000000, "",
              "training epochs at most (early stopping on the validation error)")
          .number(
              "behind_min_m", [](C& c) -> double& { return c.data.behind_min_m; }, -100, 100, "m",
              "postures: least distance behind the goal (negative: ahead of it)")
          .number(
              "behind_max_m", [](C& c) -> double& { return c.data.behind_max_m; }, -100, 100, "m",
              "postures: largest distance behind the goal")
          .number(
              "lateral_m", [](C& c) -> double& { return c.data.lateral_m; }, 0, 100, "m",
              "postures: lateral offset, +-")
          .number(
              "heading_deg", [](C& c) -> double& { return c.data.heading_deg; }, 0, 90, "deg",
              "postures: heading offset, +-")
          .number(
              "pixel_noise", [](C& c) -> double& { return c.data.pixel_noise; }, 0, 100, "px",
              "Gaussian noise on the projected points (detection noise)")
          .check([](const ConfigNode&, const C& c) { c.data.validate(); });
  return t;
}

const ConfigTable<C>& controller_keys() {
  static const auto t =
      ConfigTable<C>()
          .named("type", &C::type,
                  {{"learned", Type::kLearned}, {"ibvs", Type::kIbvs}, {"network", Type::kNetwork}},
                  "learned: the network (goal pose) and the posture law; ibvs: the analytic law, "
                  "to compare; network: the paper's network (feature changes -> posture "
                  "changes) as the controller")
          .section("goal", &C::goal, pose_keys(), "the pose at which the goal image is taken")
          .text("model", &C::model,
                "the network's file, relative to the scenario: a .onnx file is a network "
                "trained elsewhere (float32 [1, 24] servo features -> [1, 3]: dx m, dy m, "
                "dtheta rad), any other an ANN_MLP model (empty: trained on first use into the "
                "cache)")
          .keys_of(&C::learned, learned_keys())
          .number("ibvs_gain", &C::ibvs_gain, 1e-3, 100, "1/s", "type ibvs: the law's gain")
          .number("ibvs_convergence_px", &C::ibvs_convergence_px, 1e-3, 1000, "px",
                  "type ibvs: converged below this RMS feature error")
          .number(
              "ibvs_stall_time_s", &C::ibvs_stall_time_s, 0, 1e4, "s",
              "type ibvs: fails (stalled) when the error has not improved for this long (0: never)")
          .section("network", &C::network, network_keys(),
                   "type network: the command (19)-(20) from the network's output")
          .section("training", std::identity(), training_keys(),
                   "the default model's training (its settings name the cached file)");
  return t;
}

std::string resolve_model(const Scenario& s, const std::string& model) {
  if (model.empty() || fs::path(model).is_absolute() || s.source.empty() || s.source.front() == '<')
    return model;
  return (fs::path(s.source).parent_path() / model).lexically_normal().string();
}

// FNV-1a over a description of everything that shapes the default model.
std::string model_key(const Scenario& s) {
  const LearnedServoConfig& c = system_config<LearnedServoConfig>(s);
  const learning::ServoGeometry g = learned_servo_geometry(s);
  std::string text = fmt::format(
      "v1 K {} {} {} {} {} {} T {} goal {} {} {} data {} {} {} {} {} {} {} {} mlp {} {} {} {}",
      s.camera.intrinsics.fx, s.camera.intrinsics.fy, s.camera.intrinsics.cx,
      s.camera.intrinsics.cy, s.camera.intrinsics.width, s.camera.intrinsics.height,
      fmt::join(g.robot_T_camera.matrix().reshaped(), ","), c.goal.x, c.goal.y, c.goal.theta,
      c.data.behind_min_m, c.data.behind_max_m, c.data.lateral_m, c.data.heading_deg,
      c.data.pixel_noise, c.data.margin_px, c.data.samples, c.data.seed, c.mlp.hidden[0],
      c.mlp.hidden[1], to_string(c.mlp.method), c.mlp.max_epochs);
  // The paper's network is another learning problem; its command gains shape its report.
  if (c.type == Type::kNetwork)
    text = fmt::format("network {} {} ", c.network.gains.k_v, c.network.gains.k_omega) + text;
  for (const auto& p : g.points) text += fmt::format(" {} {} {}", p.x(), p.y(), p.z());
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

std::vector<sim::Poster> two_posters(const Scenario& s, const sim::World& world) {
  require(world.posters().size() >= 2,
          "scenario '{}': the learned servo needs two posters (red, then blue) in world.posters",
          s.name);
  const sim::Motion& a = world.posters()[0].motion;
  const sim::Motion& b = world.posters()[1].motion;
  // The goal is defined relative to the target (as the goal image is): a target whose squares
  // moved apart would no longer be the one the network was trained on.
  require(a.velocity == b.velocity && a.amplitude == b.amplitude && a.period_s == b.period_s &&
              a.start_s == b.start_s && a.stop_s == b.stop_s,
          "scenario '{}': the two posters of the target must have the same 'motion'", s.name);
  return {world.posters()[0], world.posters()[1]};
}

/// The goal moved with the target: the target only translates, so the goal relative to it is the
/// goal at t = 0 shifted by the target's displacement.
geometry::Pose2 moved_goal(const geometry::Pose2& goal, const sim::Poster& target, double t) {
  const Eigen::Vector3d d = target.motion.offset(t);
  return {goal.x + d.x(), goal.y + d.y(), goal.theta};
}

}  // namespace

LearnedServoConfig parse_learned_servo_config(const Scenario& s) {
  LearnedServoConfig c;
  c.assumed = s.camera.intrinsics;
  c.assumed_mount = s.camera.mount;
  perception_keys().read(s.perception_node, c);
  c.learned.max_v = s.safety.max_v;
  c.learned.max_omega = s.safety.max_omega;
  controller_keys().read(s.controller_node, c);
  c.model = resolve_model(s, c.model);
  c.mlp.seed = c.data.seed;
  return c;
}

learning::ServoGeometry learned_servo_geometry(const Scenario& s) {
  const LearnedServoConfig& c = system_config<LearnedServoConfig>(s);
  const sim::World world = build_world(s.world);
  learning::ServoGeometry g;
  g.camera = camera::PinholeCamera(s.camera.intrinsics, s.camera.distortion);
  g.robot_T_camera = s.camera.mount.robot_T_camera();
  g.goal = c.goal;
  for (const auto& p : two_posters(s, world))
    g.points.insert(g.points.end(), p.corners.begin(), p.corners.end());
  return g;
}

std::string default_learned_model_path(const Scenario& s) {
  const bool network = system_config<LearnedServoConfig>(s).type == Type::kNetwork;
  return (learning::model_cache_dir() /
          fmt::format("learned-servo-{}{}.yml", network ? "network-" : "", model_key(s)))
      .string();
}

LearnedTraining train_learned_servo(const Scenario& s, const LearnedTrainOptions& o) {
  const LearnedServoConfig& c = system_config<LearnedServoConfig>(s);
  learning::ServoTrainingOptions t;
  t.data = c.data;
  t.mlp = c.mlp;
  if (o.samples > 0) t.data.samples = o.samples;
  if (o.seed >= 0) t.data.seed = t.mlp.seed = static_cast<std::uint64_t>(o.seed);
  t.gains = c.learned.gains;
  t.drive = s.drive;
  t.data_progress = o.data_progress;
  t.train_progress = o.train_progress;
  if (c.type == Type::kNetwork)
    return learning::train_feature_change_model(learned_servo_geometry(s), t, c.network.gains);
  return learning::train_servo_model(learned_servo_geometry(s), t);
}

std::string training_report_path(const std::string& model_path) {
  return fs::path(model_path).replace_extension(".json").string();
}

void write_training_json(const LearnedTraining& t, const std::string& model_path) {
  nlohmann::json j = t.to_json();
  nlohmann::json wheels = nlohmann::json::array();
  for (std::size_t i = 0; i < std::min<std::size_t>(300, t.wheels_true.size()); ++i)
    wheels.push_back({{"true_left", t.wheels_true[i].left},
                      {"true_right", t.wheels_true[i].right},
                      {"network_left", t.wheels_learned[i].left},
                      {"network_right", t.wheels_learned[i].right}});
  j["wheels"] = wheels;
  const fs::path path = training_report_path(model_path);
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  io::write_text_file_atomic(path.string(), j.dump(1));
}

std::vector<std::string> write_training_report(const LearnedTraining& t, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  require(fs::is_directory(dir), "cannot create the training report folder '{}'", dir);
  const auto& r = t.result;

  io::SvgPlot::Options lo;
  lo.title = fmt::format("training: error (23), best epoch {}", r.best_epoch);
  lo.x_label = "epoch";
  lo.y_label = "log10 error (23)";
  lo.width = 720;
  io::SvgPlot loss(lo);
  std::vector<double> epochs, train, val;
  for (const auto& p : r.curve) {
    epochs.push_back(p.epoch);
    train.push_back(p.train_mse > 0 ? std::log10(p.train_mse) : std::nan(""));
    val.push_back(p.validation_mse > 0 ? std::log10(p.validation_mse) : std::nan(""));
  }
  loss.add_line("training", epochs, train, "#1f77b4");
  loss.add_line("validation", epochs, val, "#d62728");
  if (r.validation_mse > 0)
    loss.add_marker("kept weights", r.best_epoch, std::log10(r.validation_mse),
                    io::MarkerShape::kDiamond, "#2ca02c");

  io::SvgPlot::Options so;
  so.title = fmt::format("wheel speeds: RMS difference {:.3f} rad/s", t.wheel_rms);
  so.x_label = "wheel speed from the true pose difference [rad/s]";
  so.y_label = "from the network's estimate [rad/s]";
  so.equal_aspect = true;
  so.auto_height = true;
  so.width = 560;
  io::SvgPlot scatter(so);
  io::MarkerSeries left{"left wheel", {}, {}, io::MarkerShape::kCircle, "#1f77b4", 2.0, true};
  io::MarkerSeries right{"right wheel", {}, {}, io::MarkerShape::kCircle, "#ff7f0e", 2.0, true};
  double lo_w = 0, hi_w = 0;
  for (std::size_t i = 0; i < t.wheels_true.size(); ++i) {
    left.xs.push_back(t.wheels_true[i].left);
    left.ys.push_back(t.wheels_learned[i].left);
    right.xs.push_back(t.wheels_true[i].right);
    right.ys.push_back(t.wheels_learned[i].right);
    for (double w : {t.wheels_true[i].left, t.wheels_true[i].right}) {
      lo_w = std::min(lo_w, w);
      hi_w = std::max(hi_w, w);
    }
  }
  scatter.add_line({"equal", {lo_w, hi_w}, {lo_w, hi_w}, "#555555", true, 1.0, true});
  scatter.add_markers(left);
  scatter.add_markers(right);

  const std::string loss_path = (fs::path(dir) / "training-loss.svg").string();
  const std::string scatter_path = (fs::path(dir) / "command-scatter.svg").string();
  loss.save(loss_path);
  scatter.save(scatter_path);
  return {loss_path, scatter_path};
}

namespace {

/// The cached default model and its training report are there. A model without its report
/// (cached before reports were kept) is trained again: the same seed gives the same network,
/// and the report is what `visnav reproduce` shows of it.
bool cached_model_ready(const Scenario& s) {
  const std::string path = default_learned_model_path(s);
  return fs::exists(path) && fs::exists(training_report_path(path));
}

/// The model of a scenario: its file, or the cached default (trained now if missing).
learning::Mlp obtain_model(const Scenario& s, std::string& path) {
  const LearnedServoConfig& c = system_config<LearnedServoConfig>(s);
  if (!c.model.empty()) {
    path = c.model;
    return learning::Mlp::load(path, learning::kServoInputs, learning::kServoOutputs);
  }
  path = default_learned_model_path(s);
  if (cached_model_ready(s))
    return learning::Mlp::load(path, learning::kServoInputs, learning::kServoOutputs);
  LearnedTraining t = train_learned_servo(s, {});
  write_training_json(t, path);
  learning::store_model(t.mlp, path);
  return std::move(t.mlp);
}

/// The network behind the controller: an ONNX file (trained elsewhere) by its extension, else
/// the ANN_MLP of obtain_model.
std::shared_ptr<const control::GoalRegressor> obtain_regressor(const Scenario& s,
                                                               std::string& path) {
  const LearnedServoConfig& c = system_config<LearnedServoConfig>(s);
  if (!c.model.empty() && learning::is_onnx_model_path(c.model)) {
    path = c.model;
    return std::make_shared<learning::OnnxGoalRegressor>(path);
  }
  return std::make_shared<learning::MlpGoalRegressor>(obtain_model(s, path));
}

}  // namespace

SystemInfo learned_servo_system() {
  SystemInfo info;
  info.name = "learned-servo";
  info.description =
      "ANN_MLP visual servo on 8 points after epipolar rotation removal (Neural "
      "Network Vision-Based Visual Servoing ... KSU-IMR)";
  info.docs = "docs/learned-servoing.md";
  info.parse = [](const Scenario& s) { return std::any(parse_learned_servo_config(s)); };
  info.schema = [] {
    static const LearnedServoConfig defaults;
    return nlohmann::ordered_json{{"perception", perception_keys().schema(defaults)},
                                  {"controller", controller_keys().schema(defaults)}};
  };
  info.simulate = [](const Scenario& s) { return std::make_unique<LearnedServoPipeline>(s); };
  return info;
}

LearnedServoPipeline::LearnedServoPipeline(const Scenario& scenario)
    : SimulatedPipeline(scenario), config_(system_config<LearnedServoConfig>(scenario_)) {
  const Scenario& s = scenario_;
  const std::vector<sim::Poster> posters = two_posters(s, world_);
  sim::RenderOptions ro = render_options(s.camera);
  sim::Renderer renderer(camera_, ro);
  Rng goal_rng = rng_.split();
  renderer.render(world_, platform_.world_T_camera(config_.goal), goal_image_, &goal_rng);

  auto perception = std::make_unique<learning::LearnedServoPerception>(
      config_.min_area_px, config_.assumed, posters[0].side_m);
  std::string status;
  const auto goal_px = perception->detect(goal_image_, status);
  require(goal_px.has_value(), "scenario '{}': the goal image does not show both squares ({})",
          s.name, status);
  // The network was trained on the posters' corners in this order: the detector must agree.
  const auto projected = learning::project_servo_points(learned_servo_geometry(s), config_.goal, 0);
  require(projected && control::rms_pixel_error(*projected, *goal_px) < 3.0,
          "scenario '{}': the detected goal corners do not match the posters' corners", s.name);
  perception->set_goal(*goal_px);
  parts_.desired_pixels = *goal_px;

  if (config_.type == Type::kLearned) {
    // A named or cached model is loaded (and checked) now; a missing default model is trained
    // when the run starts (loop()), so assembling a pipeline stays cheap.
    if (!config_.model.empty() || cached_model_ready(s)) make_learned();
  } else if (config_.type == Type::kNetwork) {
    if (!config_.model.empty() || cached_model_ready(s)) make_network();
  } else {
    control::IbvsController::Options io;
    io.camera = camera::PinholeCamera(config_.assumed);
    io.robot_T_camera = config_.assumed_mount.robot_T_camera();
    io.desired_pixels = *goal_px;
    io.desired_depths = learning::square_depths(config_.assumed, *goal_px, posters[0].side_m);
    io.depth = control::IbvsController::Depth::kMeasured;  // the perception's apparent size
    io.gain = control::AdaptiveGain::constant(config_.ibvs_gain);
    io.convergence_px = config_.ibvs_convergence_px;
    io.convergence_frames = config_.learned.convergence_frames;
    io.stall_time_s = config_.ibvs_stall_time_s;
    io.max_v = s.safety.max_v;
    io.max_omega = s.safety.max_omega;
    parts_.controller = std::make_unique<control::IbvsController>(io);
  }
  parts_.perception = std::move(perception);

  auto true_camera = [this] { return platform_.true_world_T_camera(); };
  sim_camera_ = std::make_unique<sim::SimulatedCamera>(
      world_, renderer, true_camera, [this] { return platform_.time(); }, s.camera.latency_frames,
      rng_.split());
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

void LearnedServoPipeline::make_learned() {
  control::LearnedController::Options lo = config_.learned;
  if (lo.border_margin_px > 0) {
    lo.image_width_px = scenario_.camera.intrinsics.width;
    lo.focal_px = scenario_.camera.intrinsics.fx;
    lo.principal_px = scenario_.camera.intrinsics.cx;
  }
  lo.regressor = obtain_regressor(scenario_, model_path_);
  lo.desired_pixels = parts_.desired_pixels;
  parts_.controller = std::make_unique<control::LearnedController>(lo);
}

void LearnedServoPipeline::make_network() {
  control::FeatureChangeController::Options no = config_.network;
  no.gains.max_v = scenario_.safety.max_v;
  no.gains.max_omega = scenario_.safety.max_omega;
  no.convergence_frames = config_.learned.convergence_frames;
  no.regressor =
      std::make_shared<learning::MlpFeatureChangeRegressor>(obtain_model(scenario_, model_path_));
  no.desired_pixels = parts_.desired_pixels;
  parts_.controller = std::make_unique<control::FeatureChangeController>(no);
}

Loop LearnedServoPipeline::loop() {
  if (!parts_.controller) config_.type == Type::kNetwork ? make_network() : make_learned();
  return platform_.loop(sim_camera_.get(), parts_.perception.get(), parts_.controller.get(),
                        safety_.get());
}

geometry::Pose2 LearnedServoPipeline::goal_pose() const {
  return moved_goal(config_.goal, world_.posters()[0], platform_.time());
}

nlohmann::json LearnedServoPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const double final_feature = last_finite(log.feature_error_px);
  // Final errors are relative to the target: against the goal where the target has taken it.
  const std::vector<SuccessCheck> checks =
      servo_checks(scenario_, run, platform_.robot().true_pose(), goal_pose());
  nlohmann::json m = common_metrics(scenario_, run, log, platform_.robot().true_pose(), goal_pose(),
                                    final_feature, checks);
  const char* controller = config_.type == Type::kLearned   ? "learned"
                           : config_.type == Type::kNetwork ? "network"
                                                            : "ibvs";
  m["learned_servo"] = {{"controller", controller},
                        {"model", model_path_},
                        {"assumed_fx", config_.assumed.fx},
                        {"assumed_cx", config_.assumed.cx},
                        {"assumed_mount_y", config_.assumed_mount.position.y()},
                        {"assumed_mount_yaw_deg", geometry::rad2deg(config_.assumed_mount.yaw)}};
  // The model's training report (kept beside an ANN_MLP model), for `visnav reproduce learned`.
  if (!model_path_.empty() && !learning::is_onnx_model_path(model_path_) &&
      fs::exists(training_report_path(model_path_)))
    m["learned_servo"]["training"] = io::read_json_file(training_report_path(model_path_));
  if (const sim::Poster& target = world_.posters()[0]; target.motion.moving()) {
    // Tracking: the robot's position error relative to the moving target, while it moves (after
    // the approach: the last half of the motion) and when it stops.
    const sim::Motion& mo = target.motion;
    const double stop = std::min(mo.stop_s, run.time);
    const double from = 0.5 * (mo.start_s + stop);
    double sum = 0, worst = 0, at_stop = std::nan("");
    int n = 0;
    for (std::size_t i = 0; i < log.size(); ++i) {
      const double e =
          geometry::position_distance(log.truth[i], moved_goal(config_.goal, target, log.t[i]));
      if (log.t[i] <= stop) at_stop = e;
      if (log.t[i] < from || log.t[i] > stop) continue;
      sum += e * e;
      worst = std::max(worst, e);
      ++n;
    }
    const Eigen::Vector3d d = mo.offset(run.time);
    m["learned_servo"]["target"] = {
        {"moving", true},
        {"displacement_m", {d.x(), d.y()}},
        {"tracking_rms_m", n ? nlohmann::json(std::sqrt(sum / n)) : nlohmann::json(nullptr)},
        {"tracking_max_m", n ? nlohmann::json(worst) : nlohmann::json(nullptr)},
        {"error_at_stop_m",
         std::isfinite(at_stop) ? nlohmann::json(at_stop) : nlohmann::json(nullptr)}};
  }
  return m;
}

}  // namespace visnav::systems
