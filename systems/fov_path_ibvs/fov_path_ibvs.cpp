#include "systems/fov_path_ibvs/fov_path_ibvs.hpp"

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::systems {

namespace {

constexpr double kDeg = M_PI / 180.0;

void parse_perception(const ConfigNode& n, FovPathPerceptionConfig& p) {
  if (!n.defined()) return;
  n.check_keys({"hue", "min_saturation", "min_value", "min_area_px", "max_features",
                "contrast_threshold", "ratio", "min_inliers"});
  const auto hue = n.numbers("hue", {p.hue_lo, p.hue_hi}, 2);
  require(hue[0] >= 0 && hue[0] <= hue[1] && hue[1] <= 180,
          "{}: 'perception.hue' must be [lo, hi] with 0 <= lo <= hi <= 180", n.where("hue"));
  p.hue_lo = hue[0];
  p.hue_hi = hue[1];
  p.min_saturation = n.number("min_saturation", p.min_saturation, 0, 255);
  p.min_value = n.number("min_value", p.min_value, 0, 255);
  p.min_area_px = n.integer("min_area_px", p.min_area_px, 1, 1 << 24);
  p.max_features = n.integer("max_features", p.max_features, 10, 100000);
  p.contrast_threshold = n.number("contrast_threshold", p.contrast_threshold, 1e-4, 1);
  p.ratio = n.number("ratio", p.ratio, 0, 1);
  p.min_inliers = n.integer("min_inliers", p.min_inliers, 3, 100000);
}

void parse_controller(const ConfigNode& n, FovPathControllerConfig& c) {
  if (!n.defined()) return;
  n.check_keys({"type", "goal", "feature_height_m", "plan_half_fov_deg", "gain_rotation",
                "gain_image", "max_image_speed_px", "switch_px", "rotation_switch_px",
                "convergence_px", "convergence_frames", "omega_timeout_s", "success_position_m",
                "success_heading_deg"});
  n.choice("type", "fov-ibvs", {"fov-ibvs"});
  c.goal = parse_pose(n.child("goal"), c.goal);
  c.feature_height_m = n.number("feature_height_m", c.feature_height_m, -100, 100);
  require(c.feature_height_m != 0.0,
          "{}: 'controller.feature_height_m' must be non-zero: a feature level with the camera "
          "shows no range",
          n.where("feature_height_m"));
  c.plan_half_fov_deg = n.number("plan_half_fov_deg", c.plan_half_fov_deg, 1, 89);
  c.gains.rotation = n.number("gain_rotation", c.gains.rotation, 1e-3, 100);
  c.gains.image = n.number("gain_image", c.gains.image, 1e-3, 100);
  c.gains.max_image_speed_px =
      n.number("max_image_speed_px", c.gains.max_image_speed_px, 1e-3, 1e5);
  c.switch_px = n.number("switch_px", c.switch_px, 1e-3, 100);
  c.rotation_switch_px = n.number("rotation_switch_px", c.rotation_switch_px, 1e-3, 100);
  c.convergence_px = n.number("convergence_px", c.convergence_px, 1e-3, 100);
  c.convergence_frames = n.integer("convergence_frames", c.convergence_frames, 1, 10000);
  c.omega_timeout_s = n.number("omega_timeout_s", c.omega_timeout_s, 0, 1e4);
  c.success_position_m = n.number("success_position_m", c.success_position_m, 0, 100);
  c.success_heading_deg = n.number("success_heading_deg", c.success_heading_deg, 0, 180);
}

// Half the horizontal view of the camera: the feature's bearing limit.
double camera_half_fov(const camera::Intrinsics& k) {
  return std::min(std::atan2(k.cx + 0.5, k.fx), std::atan2(k.width - 0.5 - k.cx, k.fx));
}

// Perception and controller from the goal image (simulation and real frames alike).
SystemParts make_fov_path_parts(const Scenario& s, const cv::Mat& goal_image) {
  const FovPathIbvsConfig& cfg = system_config<FovPathIbvsConfig>(s);
  const camera::Intrinsics& k = s.camera.intrinsics;
  const robot::CameraMount& mount = s.camera.mount;
  require(mount.position.x() == 0.0 && mount.position.y() == 0.0 && mount.yaw == 0.0 &&
              mount.pitch == 0.0,
          "scenario '{}': fov-path-ibvs needs the camera on the rotation axis looking along the "
          "heading (camera.mount position x = y = 0, yaw = pitch = 0)",
          s.name);
  require(cfg.controller.plan_half_fov_deg * kDeg < camera_half_fov(k),
          "scenario '{}': controller.plan_half_fov_deg {} must be inside the camera's half view "
          "{:.2f} deg",
          s.name, cfg.controller.plan_half_fov_deg, camera_half_fov(k) / kDeg);
  require(goal_image.cols == k.width && goal_image.rows == k.height,
          "scenario '{}': the goal image is {}x{}, the camera {}x{}", s.name, goal_image.cols,
          goal_image.rows, k.width, k.height);
  const FovPathPerceptionConfig& p = cfg.perception;
  vision::FovFeatureOptions fo;
  fo.target.ranges = {
      {cv::Scalar(p.hue_lo, p.min_saturation, p.min_value), cv::Scalar(p.hue_hi, 255, 255)}};
  fo.target.min_area_px = p.min_area_px;
  fo.features.max_features = p.max_features;
  fo.features.sift_contrast_threshold = p.contrast_threshold;
  fo.matching.ratio = p.ratio;
  fo.min_inliers = p.min_inliers;
  fo.K = k.matrix();
  auto perception = std::make_unique<vision::FovFeaturePerception>(fo, goal_image);

  const FovPathControllerConfig& c = cfg.controller;
  control::FovIbvsOptions co;
  co.model = {k.fx, k.fy, c.feature_height_m};
  co.principal_point = {k.cx, k.cy};
  co.desired_pixel = perception->desired_pixel();
  co.plan_half_fov_rad = c.plan_half_fov_deg * kDeg;
  co.gains = c.gains;
  co.switch_px = c.switch_px;
  co.rotation_switch_px = c.rotation_switch_px;
  co.convergence_px = c.convergence_px;
  co.convergence_frames = c.convergence_frames;
  co.max_v = s.safety.max_v;
  co.max_omega = s.safety.max_omega;
  co.omega_timeout_s = c.omega_timeout_s;

  SystemParts parts;
  parts.desired_pixels = {perception->desired_pixel()};
  parts.perception = std::move(perception);
  parts.controller = std::make_unique<control::FovIbvsController>(co);
  return parts;
}

}  // namespace

FovPathIbvsConfig parse_fov_path_ibvs_config(const Scenario& s) {
  FovPathIbvsConfig c;
  parse_perception(s.perception_node, c.perception);
  parse_controller(s.controller_node, c.controller);
  return c;
}

SystemInfo fov_path_ibvs_system() {
  SystemInfo info;
  info.name = "fov-path-ibvs";
  info.description =
      "Shortest paths under a field-of-view limit tracked by IBVS on the image "
      "(Unicycle-like Robots with Eye-In-Hand Monocular Cameras, section 1.4)";
  info.docs = "docs/fov-optimal-paths.md";
  info.parse = [](const Scenario& s) { return std::any(parse_fov_path_ibvs_config(s)); };
  info.simulate = [](const Scenario& s) { return std::make_unique<FovPathIbvsPipeline>(s); };
  info.drive = make_fov_path_parts;
  return info;
}

FovPathIbvsPipeline::FovPathIbvsPipeline(const Scenario& scenario)
    : SimulatedPipeline(scenario), config_(system_config<FovPathIbvsConfig>(scenario_)) {
  const Scenario& s = scenario_;
  require(!world_.posters().empty(), "scenario '{}': the world has no colour poster (the feature)",
          s.name);
  feature_world_ = s.world.posters.front().centre;

  sim::RenderOptions ro = render_options(s.camera);
  sim::Renderer renderer(camera_, ro);
  Rng goal_rng = rng_.split();
  renderer.render(world_, platform_.world_T_camera(config_.controller.goal), goal_image_,
                  &goal_rng);
  parts_ = make_fov_path_parts(s, goal_image_);
  controller_ = static_cast<const control::FovIbvsController*>(parts_.controller.get());
  sim_camera_ = std::make_unique<sim::SimulatedCamera>(
      world_, renderer, [this] { return platform_.true_world_T_camera(); },
      [this] { return platform_.time(); }, s.camera.latency_frames, rng_.split());
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

Loop FovPathIbvsPipeline::loop() {
  return platform_.loop(sim_camera_.get(), parts_.perception.get(), parts_.controller.get(),
                        safety_.get());
}

std::vector<Eigen::Vector3d> FovPathIbvsPipeline::planned_world_path() const {
  std::vector<Eigen::Vector3d> out;
  const geometry::Pose2& s = scenario_.start;
  for (const Eigen::Vector3d& q : controller_->plan().path.samples) {
    const geometry::Pose2 w = s * geometry::Pose2{q.x(), q.y(), q.z()};
    out.emplace_back(w.x, w.y, w.theta);
  }
  return out;
}

nlohmann::json FovPathIbvsPipeline::metrics(const RunResult& run, const RunLog& log) const {
  // The true bearing of the feature in every frame, against the camera's half view.
  const double half = camera_half_fov(scenario_.camera.intrinsics);
  double max_bearing = 0.0;
  int violations = 0, lost = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const geometry::Pose2& p = log.truth[i];
    const double b = std::abs(geometry::wrap_angle(
        std::atan2(feature_world_.y() - p.y, feature_world_.x() - p.x) - p.theta));
    max_bearing = std::max(max_bearing, b);
    if (b > half) ++violations;
    if (!log.valid[i]) ++lost;
  }
  const double final_feature = last_finite(log.feature_error_px);
  const geometry::Pose2 final_pose = platform_.robot().true_pose();
  const geometry::Pose2& goal = config_.controller.goal;
  // Converged in the image, at the goal pose, and the feature never outside the camera's view.
  const std::vector<SuccessCheck> checks{
      converged(run), below("feature_error_px", final_feature, scenario_.run.success_feature_px),
      at_most("position_error_m", geometry::position_distance(final_pose, goal),
              config_.controller.success_position_m),
      at_most("heading_error_deg", geometry::heading_distance(final_pose, goal) / kDeg,
              config_.controller.success_heading_deg),
      at_most("fov_violations", violations, 0)};
  nlohmann::json m = common_metrics(scenario_, run, log, final_pose, goal, final_feature, checks);
  const control::FovIbvsPlan& plan = controller_->plan();
  m["word"] = plan.ok ? nlohmann::json(plan.path.word) : nlohmann::json(nullptr);
  m["region"] = plan.ok ? nlohmann::json(plan.path.region) : nlohmann::json(nullptr);
  m["planned_length_m"] = plan.ok ? nlohmann::json(plan.path.length_m) : nlohmann::json(nullptr);
  m["fov"] = {{"camera_half_fov_deg", half / kDeg},
              {"plan_half_fov_deg", config_.controller.plan_half_fov_deg},
              {"max_bearing_deg", max_bearing / kDeg},
              {"violations", violations},
              {"lost_frames", lost}};
  const geometry::Pose2 rel = scenario_.start.inverse() * config_.controller.goal;
  nlohmann::json arcs = nlohmann::json::array();
  for (const auto& a : plan.image.arcs)
    arcs.push_back({{"kind", control::to_string(a.kind)},
                    {"from_px", {a.from.x(), a.from.y()}},
                    {"to_px", {a.to.x(), a.to.y()}}});
  m["plan"] = {{"ok", plan.ok},
               {"omega_rad", plan.omega},
               {"omega_true_rad", rel.theta},
               {"goal_estimate", {plan.goal.x, plan.goal.y}},
               {"goal_true", {rel.x, rel.y}},
               {"lm_residual", plan.image.residual},
               {"lm_iterations", plan.image.iterations},
               {"lm_pinned", plan.image.pinned},
               {"lm_from_reconstruction", plan.image.from_reconstruction},
               {"image_arcs", arcs}};
  return m;
}

std::vector<std::pair<std::string, std::string>> FovPathIbvsPipeline::extra_plots(
    const RunLog& log) const {
  std::vector<std::pair<std::string, std::string>> plots;
  const control::FovIbvsPlan& plan = controller_->plan();
  {
    io::NamedPath planned{"planned (from the image)", {}, {}, "#1f77b4", true};
    for (const auto& q : planned_world_path()) {
      planned.xs.push_back(q.x());
      planned.ys.push_back(q.y());
    }
    io::NamedPath executed{"executed (true)", {}, {}, "#d62728", false};
    for (const auto& p : log.truth) {
      executed.xs.push_back(p.x);
      executed.ys.push_back(p.y);
    }
    const geometry::Pose2& g = config_.controller.goal;
    io::TopViewOptions o;
    o.title = fmt::format("Planned and executed path ({})", plan.ok ? plan.path.word : "no plan");
    plots.emplace_back(
        "fov_path_plane",
        io::top_view_plot({planned, executed},
                          {{"feature", feature_world_.x(), feature_world_.y(),
                            io::MarkerShape::kStar, "#2ca02c", ""},
                           {"start", scenario_.start.x, scenario_.start.y, io::MarkerShape::kCircle,
                            "#555555", ""},
                           {"goal", g.x, g.y, io::MarkerShape::kDiamond, "#000000", ""}},
                          o)
            .to_svg());
  }
  {
    const Eigen::Vector2d pp(scenario_.camera.intrinsics.cx, scenario_.camera.intrinsics.cy);
    io::FeatureTrack planned{"planned (LM)", {}, {}}, executed{"executed", {}, {}};
    for (const auto& q : plan.planned_image) {
      planned.us.push_back(q.x() + pp.x());
      planned.vs.push_back(q.y() + pp.y());
    }
    for (std::size_t i = 0; i < log.size(); ++i) {
      if (!log.valid[i] || log.points[i].empty()) continue;
      executed.us.push_back(log.points[i][0].x());
      executed.vs.push_back(log.points[i][0].y());
    }
    std::vector<std::array<double, 2>> switching;
    for (const auto& a : plan.image.arcs)
      switching.push_back({a.to.x() + pp.x(), a.to.y() + pp.y()});
    io::ImageTrajectoriesOptions o;
    o.title = "Feature in the image (crosses: switching points)";
    plots.emplace_back("fov_path_image",
                       io::image_trajectories_plot(camera_.width(), camera_.height(),
                                                   {planned, executed}, switching, o)
                           .to_svg());
  }
  return plots;
}

}  // namespace visnav::systems
