#include "systems/fov_path_ibvs/fov_path_ibvs.hpp"

#include <cmath>

#include "visnav/core/config_table.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::systems {

namespace {

constexpr double kDeg = M_PI / 180.0;

const ConfigTable<FovPathPerceptionConfig>& perception_keys() {
  using P = FovPathPerceptionConfig;
  static const auto t =
      ConfigTable<P>()
          // One key, two members (and the old message for a bad range).
          .custom(
              "hue",
              {{"type", "array"},
               {"items", {{"type", "number"}, {"minimum", 0.0}, {"maximum", 180.0}}},
               {"minItems", 2},
               {"maxItems", 2}},
              "", "OpenCV hue range [lo, hi] (0..180) of the colour square",
              [](const ConfigNode& n, const std::string& key, P& p) {
                const auto hue = n.numbers(key, {p.hue_lo, p.hue_hi}, 2);
                require(hue[0] >= 0 && hue[0] <= hue[1] && hue[1] <= 180,
                        "{}: 'perception.hue' must be [lo, hi] with 0 <= lo <= hi <= 180",
                        n.where(key));
                p.hue_lo = hue[0];
                p.hue_hi = hue[1];
              },
              [](const P& p) {
                return nlohmann::ordered_json{p.hue_lo, p.hue_hi};
              })
          .number("min_saturation", &P::min_saturation, 0, 255, "",
                  "least HSV saturation of the colour square")
          .number("min_value", &P::min_value, 0, 255, "", "least HSV value of the colour square")
          .integer("min_area_px", &P::min_area_px, 1, 1 << 24, "px",
                   "smallest blob taken for the square (pixel count)")
          .integer("max_features", &P::max_features, 10, 100000, "",
                   "SIFT features kept per image, for Omega")
          .number("contrast_threshold", &P::contrast_threshold, 1e-4, 1, "",
                  "SIFT's contrast threshold (smaller: more, weaker features)")
          .number("ratio", &P::ratio, 0, 1, "", "Lowe's ratio of the SIFT matching")
          .integer("min_inliers", &P::min_inliers, 3, 100000, "",
                   "inliers of the fundamental matrix to the goal image needed for Omega")
          .integer("omega_every_frames", &P::omega_every_frames, 0, 100000, "frames",
                   "Omega measured again every this many frames while driving (0: once)")
          .named("omega_model", &P::omega_model,
                 {{"planar", vision::OmegaModel::kPlanar},
                  {"general", vision::OmegaModel::kGeneral}},
                 "Omega from the planar-motion F, 3-point samples (planar, ours) or the general "
                 "F from >= 8 points, its rotation about the vertical (general, the chapter)")
          .named("feature", &P::feature,
                 {{"colour", vision::FovFeatureSource::kColourSquare},
                  {"sift", vision::FovFeatureSource::kSift}},
                 "the tracked feature: the colour square's centre in every frame (colour, ours) "
                 "or the goal image's SIFT keypoint at that centre, matched in every frame "
                 "(sift, the chapter)");
  return t;
}

const ConfigTable<control::FovIbvsOptions>& ibvs_keys() {
  using O = control::FovIbvsOptions;
  static const auto t =
      ConfigTable<O>()
          .number(
              "gain_rotation", [](O& o) -> double& { return o.gains.rotation; }, 1e-3, 100, "1/s",
              "gain k_r of the rotation arcs")
          .number(
              "gain_image", [](O& o) -> double& { return o.gains.image; }, 1e-3, 100, "1/s",
              "gain k of the translation and spiral arcs")
          .number(
              "max_image_speed_px", [](O& o) -> double& { return o.gains.max_image_speed_px; },
              1e-3, 1e5, "px/s", "image speed limit s_max")
          .number("switch_px", &O::switch_px, 1e-3, 100, "px",
                  "a translation or spiral arc ends this close to its end point")
          .number("rotation_switch_px", &O::rotation_switch_px, 1e-3, 100, "px",
                  "a rotation arc ends this close to its X")
          .number("convergence_px", &O::convergence_px, 1e-3, 100, "px",
                  "final rotation: X within this of its goal value ...")
          .integer("convergence_frames", &O::convergence_frames, 1, 10000, "frames",
                   "... for this many frames: converged")
          .number("omega_timeout_s", &O::omega_timeout_s, 0, 1e4, "s",
                  "failed when Omega is still unknown this long after the first sight")
          .number("replan_omega_rad", &O::replan_omega_rad, 0, 3, "rad",
                  "re-planned when the fused Omega differs from the plan's by more (0: never)")
          .number("replan_min_baseline_m", &O::replan_min_baseline_m, 0, 100, "m",
                  "Omega measured closer than this to the reconstructed goal is not fused")
          .number("omega_consensus_rad", &O::omega_consensus_rad, 0, 3, "rad",
                  "fused Omega: median of the largest cluster this wide (0: median of all)");
  return t;
}

const ConfigTable<FovPathControllerConfig>& controller_keys() {
  using C = FovPathControllerConfig;
  static const auto t =
      ConfigTable<C>()
          .constant("type", "fov-ibvs", "IBVS along the planned image path")
          .section("goal", &C::goal, pose_keys(), "the pose at which the goal image is taken")
          .number("feature_height_m", &C::feature_height_m, -100, 100, "m",
                  "the feature above the camera's optical centre (known; non-zero)")
          .number("plan_half_fov_deg", &C::plan_half_fov_deg, 1, 89, "deg",
                  "half field of view Delta of the plan, inside the camera's half view")
          .keys_of(&C::ibvs, ibvs_keys())
          .check([](const ConfigNode& n, const C& c) {
            require(c.feature_height_m != 0.0,
                    "{}: 'controller.feature_height_m' must be non-zero: a feature level with "
                    "the camera shows no range",
                    n.where("feature_height_m"));
          });
  return t;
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
  fo.omega_every_frames = p.omega_every_frames;
  fo.omega_model = p.omega_model;
  fo.source = p.feature;
  fo.K = k.matrix();
  auto perception = std::make_unique<vision::FovFeaturePerception>(fo, goal_image);

  const FovPathControllerConfig& c = cfg.controller;
  control::FovIbvsOptions co = c.ibvs;
  co.model = {k.fx, k.fy, c.feature_height_m};
  co.principal_point = {k.cx, k.cy};
  co.desired_pixel = perception->desired_pixel();
  co.plan_half_fov_rad = c.plan_half_fov_deg * kDeg;
  co.max_v = s.safety.max_v;
  co.max_omega = s.safety.max_omega;

  SystemParts parts;
  parts.desired_pixels = {perception->desired_pixel()};
  parts.perception = std::move(perception);
  parts.controller = std::make_unique<control::FovIbvsController>(co);
  return parts;
}

}  // namespace

FovPathIbvsConfig parse_fov_path_ibvs_config(const Scenario& s) {
  FovPathIbvsConfig c;
  perception_keys().read(s.perception_node, c.perception);
  controller_keys().read(s.controller_node, c.controller);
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
  info.schema = [] {
    static const FovPathIbvsConfig defaults;
    return nlohmann::ordered_json{{"perception", perception_keys().schema(defaults.perception)},
                                  {"controller", controller_keys().schema(defaults.controller)}};
  };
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
  for (const Eigen::Vector3d& q : controller_->first_plan().path.samples) {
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
  // Converged, at the true goal pose, and the feature never outside the camera's view.
  std::vector<SuccessCheck> checks = servo_checks(scenario_, run, final_pose, goal);
  checks.push_back(at_most("fov_violations", violations, 0));
  nlohmann::json m = common_metrics(scenario_, run, log, final_pose, goal, final_feature, checks);
  const control::FovIbvsPlan& plan = controller_->first_plan();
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
               {"omega_error_rad", std::abs(geometry::wrap_angle(plan.omega - rel.theta))},
               {"goal_estimate", {plan.goal.x, plan.goal.y}},
               {"goal_true", {rel.x, rel.y}},
               {"lm_residual", plan.image.residual},
               {"lm_iterations", plan.image.iterations},
               {"lm_pinned", plan.image.pinned},
               {"lm_from_reconstruction", plan.image.from_reconstruction},
               {"image_arcs", arcs}};
  // Omega along the path: each measurement against the truth at its frame, and the re-plans.
  auto true_omega_at = [&](double t) {
    std::size_t i = 0;
    while (i + 1 < log.size() && log.t[i] < t - 1e-9) ++i;
    return log.size() == 0 ? 0.0 : (log.truth[i].inverse() * goal).theta;
  };
  nlohmann::json samples = nlohmann::json::array(), replans = nlohmann::json::array();
  double worst_used = 0.0;
  for (const auto& sm : controller_->omega_samples()) {
    const double truth = true_omega_at(sm.t);
    samples.push_back({{"t", sm.t},
                       {"omega_rad", sm.omega},
                       {"omega_true_rad", truth},
                       {"baseline_m", sm.baseline_m},
                       {"inliers", sm.inliers},
                       {"used", sm.used}});
    if (sm.used)
      worst_used = std::max(worst_used, std::abs(geometry::wrap_angle(sm.omega - truth)));
  }
  for (const auto& r : controller_->replans())
    replans.push_back({{"t", r.t},
                       {"omega_rad", r.omega},
                       {"omega_plan_rad", r.omega_plan},
                       {"omega_true_rad", true_omega_at(r.t)},
                       {"word", r.word},
                       {"ok", r.ok}});
  const control::FovIbvsPlan& last = controller_->plan();
  m["omega_along_path"] = {{"samples", samples},
                           {"worst_used_error_rad", worst_used},
                           {"replans", replans},
                           {"final_word", last.ok ? nlohmann::json(last.path.word)
                                                  : nlohmann::json(nullptr)}};
  return m;
}

std::vector<std::pair<std::string, std::string>> FovPathIbvsPipeline::extra_plots(
    const RunLog& log) const {
  std::vector<std::pair<std::string, std::string>> plots;
  const control::FovIbvsPlan& plan = controller_->first_plan();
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
