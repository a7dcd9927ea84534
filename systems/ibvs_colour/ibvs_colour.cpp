#include "systems/ibvs_colour/ibvs_colour.hpp"

#include <cmath>

#include "systems/ibvs_colour/corridor_approach.hpp"
#include "systems/ibvs_colour/lens_correction.hpp"
#include "visnav/core/error.hpp"
#include "visnav/estimation/square_features.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/sim/range_finder.hpp"

namespace visnav::systems {

namespace {

using Depth = control::IbvsController::Depth;
using Interaction = control::IbvsController::Interaction;

void parse_perception(const Scenario& s, const ConfigNode& n, IbvsPerceptionConfig& p) {
  if (!n.defined()) return;
  n.check_keys({"hsv_ranges", "min_area_px", "subpixel", "calibration"});
  // An empty name means none (e.g. `--set perception.calibration=` to make the file itself).
  if (const std::string file = n.get<std::string>("calibration", ""); !file.empty()) {
    p.calibration = read_scenario_calibration(s, file);
    LensCorrection(p.calibration, s.camera, file);  // checks the size now, before any run
  }
  if (n.has("hsv_ranges")) {
    const ConfigNode list = n.child("hsv_ranges");
    require(list.is_sequence() && list.size() > 0,
            "{}: 'perception.hsv_ranges' must be a non-empty list of [h_lo, s_lo, v_lo, h_hi, "
            "s_hi, v_hi]",
            list.where());
    p.hsv_ranges.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const ConfigNode r = list.at(i);
      require(r.is_sequence() && r.size() == 6,
              "{}: each HSV range must be [h_lo, s_lo, v_lo, h_hi, s_hi, v_hi]", r.where());
      std::array<double, 6> a{};
      for (std::size_t k = 0; k < 6; ++k) {
        a[k] = r.at(k).value<double>();
        const double hi = (k % 3 == 0) ? 180 : 255;
        require(a[k] >= 0 && a[k] <= hi, "{}: HSV value {} out of range [0, {}]", r.where(), a[k],
                hi);
      }
      p.hsv_ranges.push_back(a);
    }
  }
  p.min_area_px = n.integer("min_area_px", p.min_area_px, 1, 1 << 24);
  p.subpixel = n.get<bool>("subpixel", p.subpixel);
}

void parse_controller(const ConfigNode& n, IbvsControllerConfig& c) {
  if (!n.defined()) return;
  n.check_keys({"type", "goal", "gain_at_zero", "gain_at_infinity", "slope_at_zero", "depth",
                "range_noise_m", "interaction", "convergence_px", "convergence_frames",
                "align_first_px", "stall_time_s", "target_side_m", "pbvs", "approach"});
  c.pbvs_first = n.choice("type", "ibvs", {"ibvs", "pbvs-ibvs"}) == "pbvs-ibvs";
  c.goal = parse_pose(n.child("goal"), c.goal);
  if (const ConfigNode p = n.child("pbvs"); p.defined()) {
    p.check_keys(pbvs_option_keys());
    parse_pbvs_options(p, c.pbvs, c.ekf);
  }
  c.gain_at_zero = n.number("gain_at_zero", c.gain_at_zero, 0, 100);
  c.gain_at_infinity = n.number("gain_at_infinity", c.gain_at_infinity, 0, 100);
  c.slope_at_zero = n.number("slope_at_zero", c.slope_at_zero, 0, 1e6);
  const std::string depth = n.choice("depth", "measured", {"measured", "apparent_size", "desired"});
  c.depth = depth == "measured"        ? Depth::kMeasured
            : depth == "apparent_size" ? Depth::kApparentSize
                                       : Depth::kDesired;
  c.range_noise_m = n.number("range_noise_m", c.range_noise_m, 0, 10);
  const std::string inter = n.choice("interaction", "current", {"current", "desired", "mean"});
  c.interaction = inter == "current"   ? Interaction::kCurrent
                  : inter == "desired" ? Interaction::kDesired
                                       : Interaction::kMean;
  c.convergence_px = n.number("convergence_px", c.convergence_px, 1e-3, 1000);
  c.convergence_frames = n.integer("convergence_frames", c.convergence_frames, 1, 10000);
  c.align_first_px = n.number("align_first_px", c.align_first_px, 0, 1e4);
  c.stall_time_s = n.number("stall_time_s", c.stall_time_s, 0, 1e4);
  c.target_side_m = n.number("target_side_m", c.target_side_m, 1e-3, 100);
  c.approach = parse_approach(n.child("approach"));
}

vision::ColourTargetOptions colour_options(const IbvsPerceptionConfig& p) {
  vision::ColourTargetOptions o;
  o.ranges.clear();
  for (const auto& r : p.hsv_ranges)
    o.ranges.push_back({cv::Scalar(r[0], r[1], r[2]), cv::Scalar(r[3], r[4], r[5])});
  o.min_area_px = p.min_area_px;
  o.subpixel = p.subpixel;
  return o;
}

}  // namespace

IbvsConfig parse_ibvs_config(const Scenario& s) {
  IbvsConfig c;
  c.controller.pbvs.max_v = s.safety.max_v;
  c.controller.pbvs.max_omega = s.safety.max_omega;
  parse_perception(s, s.perception_node, c.perception);
  parse_controller(s.controller_node, c.controller);
  c.controller.pbvs.goal = c.controller.goal;
  // The localisation sees undistorted frames through the calibrated model, when there is one.
  complete_pbvs_options(LensCorrection(c.perception.calibration, s.camera).system_scenario(s),
                        c.controller.pbvs, c.controller.ekf);
  return c;
}

SystemParts make_ibvs_parts(const Scenario& s, const cv::Mat& goal_image, double target_side_m,
                            const std::optional<std::vector<double>>& desired_depths) {
  const IbvsConfig& cfg = system_config<IbvsConfig>(s);
  const IbvsControllerConfig& k = cfg.controller;
  const camera::PinholeCamera camera(s.camera.intrinsics, s.camera.distortion);
  require(goal_image.cols == camera.width() && goal_image.rows == camera.height(),
          "scenario '{}': the goal image is {}x{}, the camera {}x{}", s.name, goal_image.cols,
          goal_image.rows, camera.width(), camera.height());
  // Teach by showing: the desired features are what perception finds in the goal image.
  const vision::ColourTargetOptions copt = colour_options(cfg.perception);
  const vision::ColourTargetResult goal_target = vision::detect_colour_target(goal_image, copt);
  require(goal_target.found, "scenario '{}': the colour target is not seen in the goal image ({})",
          s.name, goal_target.status);

  SystemParts parts;
  parts.desired_pixels.assign(goal_target.corners.begin(), goal_target.corners.end());
  control::IbvsController::Options co;
  co.camera = camera;
  co.robot_T_camera = s.camera.mount.robot_T_camera();
  co.desired_pixels = parts.desired_pixels;
  co.target_side_m = target_side_m;
  if (desired_depths) {
    co.desired_depths = *desired_depths;
  } else {
    std::vector<Eigen::Vector2d> normalized;
    for (const auto& p : parts.desired_pixels) normalized.push_back(camera.pixel_to_normalized(p));
    co.desired_depths = control::depths_from_apparent_size(normalized, target_side_m);
  }
  co.desired_depth_m = co.desired_depths.front();
  co.depth = k.depth;
  co.interaction = k.interaction;
  co.gain = {k.gain_at_zero, k.gain_at_infinity, k.slope_at_zero};
  if (co.gain.gain_at_zero == co.gain.gain_at_infinity) co.gain.slope_at_zero = 0.0;
  co.convergence_px = k.convergence_px;
  co.convergence_frames = k.convergence_frames;
  co.align_first_px = k.align_first_px;
  co.stall_time_s = k.stall_time_s;
  co.max_v = s.safety.max_v;
  co.max_omega = s.safety.max_omega;
  parts.perception = std::make_unique<vision::ColourTargetPerception>(copt);
  if (k.pbvs_first) {
    control::PbvsThenIbvsController::Options po;
    po.pbvs = k.pbvs;
    po.ibvs = co;
    parts.controller = std::make_unique<control::PbvsThenIbvsController>(po);
  } else {
    parts.controller = std::make_unique<control::IbvsController>(co);
  }
  return parts;
}

SystemInfo ibvs_colour_system() {
  SystemInfo info;
  info.name = "ibvs-colour";
  info.description =
      "IBVS set-point control on a colour target (Set-Point Control ... Real-Time "
      "Visual Servoing)";
  info.docs = "docs/ibvs-colour.md";
  info.parse = [](const Scenario& s) { return std::any(parse_ibvs_config(s)); };
  info.simulate = [](const Scenario& s) { return std::make_unique<IbvsPipeline>(s); };
  info.drive = [](const Scenario& s, const cv::Mat& goal_image) {
    const IbvsControllerConfig& k = system_config<IbvsConfig>(s).controller;
    require(k.depth != Depth::kMeasured,
            "scenario '{}': controller.depth 'measured' is the simulator's range finder; on real "
            "frames use apparent_size or desired",
            s.name);
    require(!k.pbvs_first,
            "scenario '{}': controller.type 'pbvs-ibvs' localises with the simulator's odometry; "
            "on real frames use type ibvs",
            s.name);
    // Frames on which perception.calibration applies are undistorted already (a replay of a
    // simulated run, or `visnav drive --calib`): the system's model is the calibrated pinhole.
    const LensCorrection lens(system_config<IbvsConfig>(s).perception.calibration, s.camera);
    return make_ibvs_parts(lens.system_scenario(s), goal_image, k.target_side_m, std::nullopt);
  };
  return info;
}

namespace {
Scenario with_default_poster(Scenario s) {
  if (s.world.posters.empty()) s.world.posters.push_back(PosterConfig{});
  return s;
}
}  // namespace

IbvsPipeline::IbvsPipeline(const Scenario& scenario)
    : SimulatedPipeline(with_default_poster(scenario)),
      config_(system_config<IbvsConfig>(scenario_)) {
  const Scenario& s = scenario_;
  require(!world_.posters().empty(), "scenario '{}': the world has no colour poster", s.name);
  const sim::Poster poster = world_.posters().front();

  sim::RenderOptions ro = render_options(s.camera);
  sim::Renderer renderer(camera_, ro);
  const Eigen::Isometry3d world_T_goal_camera = platform_.world_T_camera(config_.controller.goal);
  Rng goal_rng = rng_.split();
  renderer.render(world_, world_T_goal_camera, goal_image_, &goal_rng);
  const LensCorrection lens(config_.perception.calibration, s.camera);
  goal_image_ = lens.undistort(goal_image_);
  model_camera_ = lens.system_camera(camera_);

  // With the range finder the desired depths are its (noise-free) reading at the goal; without
  // it the system knows only what it sees, as on a real robot: the apparent size.
  const bool measured = config_.controller.depth == control::IbvsController::Depth::kMeasured;
  std::optional<std::vector<double>> desired_depths;
  if (measured) {
    const auto r = sim::axis_range(world_, world_T_goal_camera, 0.0);
    require(r.has_value(), "scenario '{}': the range finder sees nothing from the goal", s.name);
    desired_depths.emplace(poster.corners.size(), *r);
  }
  parts_ = make_ibvs_parts(lens.system_scenario(s), goal_image_, poster.side_m, desired_depths);
  for (const auto& c : poster.corners) corners_ground_.push_back(c.head<2>());
  if (config_.controller.pbvs_first) {
    require(!poster.motion.moving(),
            "scenario '{}': controller.type 'pbvs-ibvs' localises on a static poster", s.name);
    switch_ = static_cast<const control::PbvsThenIbvsController*>(parts_.controller.get());
    std::vector<std::optional<Eigen::Vector2d>> goal_pixels(parts_.desired_pixels.begin(),
                                                            parts_.desired_pixels.end());
    localisation_.emplace(config_.controller.ekf, config_.controller.goal,
                          estimation::square_corner_heights(poster.centre.z(), poster.side_m),
                          goal_pixels, s.name);
  }

  auto true_camera = [this] { return platform_.true_world_T_camera(); };
  sim_camera_ = lens.wrap(std::make_unique<sim::SimulatedCamera>(
      world_, renderer, true_camera, [this] { return platform_.time(); }, s.camera.latency_frames,
      rng_.split()));
  if (measured) {
    parts_.perception = std::make_unique<sim::RangeFinderPerception>(
        std::move(parts_.perception), world_, true_camera, [this] { return platform_.time(); },
        config_.controller.range_noise_m, rng_.split());
  }
  if (config_.controller.approach) {
    approach_ = std::make_unique<CorridorApproach>(s, *config_.controller.approach);
    approach_->wrap(parts_);
  }
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

IbvsPipeline::~IbvsPipeline() = default;

Loop IbvsPipeline::loop() {
  Loop loop = platform_.loop(sim_camera_.get(), parts_.perception.get(), parts_.controller.get(),
                             safety_.get());
  if (localisation_) {
    loop.estimate = [this](const vision::Observation& o, const geometry::Pose2& odometry) {
      return localisation_->estimate(estimation::square_corner_pixels(o), odometry,
                                     platform_.robot().true_pose(), platform_.time());
    };
  }
  return loop;
}

nlohmann::json IbvsPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const double final_feature = last_finite(log.feature_error_px);
  std::vector<SuccessCheck> checks{
      converged(run), below("feature_error_px", final_feature, scenario_.run.success_feature_px)};
  bool approach_ok = true;
  nlohmann::json approach = approach_ ? approach_->metrics(log, approach_ok) : nlohmann::json();
  // The planned approach handed over to the servo without touching a wall.
  if (approach_) checks.push_back(holds("approach_handed_over_without_collision", approach_ok));
  nlohmann::json m = common_metrics(scenario_, run, log, platform_.robot().true_pose(),
                                    config_.controller.goal, final_feature, checks);
  if (approach_) m["approach"] = std::move(approach);
  const control::PbvsFovController::Options& pbvs = config_.controller.pbvs;
  m["fov"] = fov_metrics(fov_summary(log, pbvs.robot_T_camera, corners_ground_, pbvs.half_fov_rad),
                         pbvs, switch_ ? switch_->switches() : 0);
  if (localisation_) {
    m["ekf"] = localisation_->metrics();
    m["phase"] = {
        {"controller", "pbvs-ibvs"},
        {"handed_over", switch_->handed_over()},
        {"retreats", switch_->retreats()},
        {"handover_time_s", switch_->handed_over() ? nlohmann::json(switch_->handover_time())
                                                   : nlohmann::json(nullptr)}};
  } else {
    m["phase"] = {{"controller", "ibvs"}};
  }
  return m;
}

std::vector<std::pair<std::string, std::string>> IbvsPipeline::extra_plots(
    const RunLog& log) const {
  auto plots = pbvs_plots(log, config_.controller.pbvs, corners_ground_,
                          localisation_ ? &*localisation_ : nullptr);
  if (approach_) {
    auto more = approach_->plots(log, config_.controller.goal);
    plots.insert(plots.end(), more.begin(), more.end());
  }
  return plots;
}

}  // namespace visnav::systems
