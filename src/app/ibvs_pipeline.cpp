#include "visnav/app/ibvs_pipeline.hpp"

#include <cmath>

#include "visnav/app/build_world.hpp"
#include "visnav/core/error.hpp"

namespace visnav::app {

namespace {

vision::ColourTargetOptions colour_options(const PerceptionConfig& p) {
  vision::ColourTargetOptions o;
  o.ranges.clear();
  for (const auto& r : p.hsv_ranges)
    o.ranges.push_back({cv::Scalar(r[0], r[1], r[2]), cv::Scalar(r[3], r[4], r[5])});
  o.min_area_px = p.min_area_px;
  o.subpixel = p.subpixel;
  return o;
}

/// The paper's on-board range finder: adds the depth of each target corner to the observation.
class RangeFinderPerception : public vision::Perception {
 public:
  RangeFinderPerception(std::unique_ptr<vision::Perception> inner,
                        std::function<Eigen::Isometry3d()> world_T_camera,
                        std::array<Eigen::Vector3d, 4> corners, double noise_m, Rng rng)
      : inner_(std::move(inner)),
        world_T_camera_(std::move(world_T_camera)),
        corners_(corners),
        noise_m_(noise_m),
        rng_(rng) {}

  vision::Observation process(const camera::Frame& frame) override {
    vision::Observation obs = inner_->process(frame);
    if (!obs.valid) return obs;
    const Eigen::Isometry3d camera_T_world = world_T_camera_().inverse();
    obs.depths.clear();
    for (const auto& c : corners_)
      obs.depths.push_back((camera_T_world * c).z() + rng_.normal(0.0, noise_m_));
    return obs;
  }

 private:
  std::unique_ptr<vision::Perception> inner_;
  std::function<Eigen::Isometry3d()> world_T_camera_;
  std::array<Eigen::Vector3d, 4> corners_;
  double noise_m_;
  Rng rng_;
};

}  // namespace

IbvsPipeline::IbvsPipeline(const Scenario& s)
    : scenario_(s),
      world_(build_world(s.world)),
      camera_(s.camera.intrinsics, s.camera.distortion),
      rng_(static_cast<std::uint64_t>(s.run.seed)),
      platform_(s, rng_.split()) {
  require(!world_.posters().empty(), "scenario '{}': the world has no colour poster", s.name);
  const sim::Poster poster = world_.posters().front();


  sim::RenderOptions ro;
  ro.supersample = s.camera.supersample;
  ro.noise_sigma = s.camera.noise_sigma;
  ro.mipmaps = s.camera.mipmaps;
  sim::Renderer renderer(camera_, ro);

  // Teach by showing: the desired features are what perception finds in the goal image.
  Rng goal_rng = rng_.split();
  renderer.render(world_, platform_.world_T_camera(s.ibvs.goal), goal_image_, &goal_rng);
  const vision::ColourTargetOptions copt = colour_options(s.perception);
  const vision::ColourTargetResult goal_target = vision::detect_colour_target(goal_image_, copt);
  require(goal_target.found, "scenario '{}': the colour target is not seen from the goal pose ({})",
          s.name, goal_target.status);
  desired_pixels_.assign(goal_target.corners.begin(), goal_target.corners.end());
  // Desired depths: the range finder's reading at the goal pose (noise-free: taught once).
  const Eigen::Isometry3d goal_camera_T_world = platform_.world_T_camera(s.ibvs.goal).inverse();
  std::vector<double> desired_depths;
  for (const auto& c : poster.corners) desired_depths.push_back((goal_camera_T_world * c).z());

  auto true_camera = [this] { return platform_.true_world_T_camera(); };
  sim_camera_ = std::make_unique<sim::SimulatedCamera>(
      world_, renderer, true_camera, [this] { return platform_.time(); }, s.camera.latency_frames,
      rng_.split());

  auto colour = std::make_unique<vision::ColourTargetPerception>(copt);
  if (s.ibvs.depth == "measured") {
    perception_ = std::make_unique<RangeFinderPerception>(std::move(colour), true_camera,
                                                          poster.corners, s.ibvs.range_noise_m,
                                                          rng_.split());
  } else {
    perception_ = std::move(colour);
  }

  control::IbvsController::Options co;
  co.camera = camera_;
  co.robot_T_camera = platform_.robot_T_camera();
  co.desired_pixels = desired_pixels_;
  co.desired_depths = desired_depths;
  co.desired_depth_m = desired_depths.front();
  co.target_side_m = poster.side_m;
  co.depth = s.ibvs.depth == "measured"        ? control::IbvsController::Depth::measured
             : s.ibvs.depth == "apparent_size" ? control::IbvsController::Depth::apparent_size
                                               : control::IbvsController::Depth::desired;
  co.interaction = s.ibvs.interaction == "current" ? control::IbvsController::Interaction::current
                   : s.ibvs.interaction == "desired"
                       ? control::IbvsController::Interaction::desired
                       : control::IbvsController::Interaction::mean;
  co.gain = {s.ibvs.gain_at_zero, s.ibvs.gain_at_infinity, s.ibvs.slope_at_zero};
  if (co.gain.gain_at_zero == co.gain.gain_at_infinity) co.gain.slope_at_zero = 0.0;
  co.convergence_px = s.ibvs.convergence_px;
  co.convergence_frames = s.ibvs.convergence_frames;
  co.align_first_px = s.ibvs.align_first_px;
  co.stall_time_s = s.ibvs.stall_time_s;
  co.max_v = s.safety.max_v;
  co.max_omega = s.safety.max_omega;
  controller_ = std::make_unique<control::IbvsController>(co);
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

Loop IbvsPipeline::loop() {
  return platform_.loop(sim_camera_.get(), perception_.get(), controller_.get(), safety_.get());
}

nlohmann::json IbvsPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const double final_feature = last_finite(log.feature_error_px);
  const bool success = run.status == control::Status::converged && std::isfinite(final_feature) &&
                       final_feature < scenario_.run.success_feature_px;
  return common_metrics(scenario_, run, log, platform_.robot().true_pose(), scenario_.ibvs.goal,
                        final_feature, success);
}

}  // namespace visnav::app
