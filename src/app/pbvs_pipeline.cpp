#include "visnav/app/pbvs_pipeline.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "visnav/app/build_world.hpp"
#include "visnav/core/error.hpp"
#include "visnav/estimation/known_height.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::app {

namespace {

using geometry::deg2rad;
using geometry::Pose2;
using geometry::rad2deg;

void parse_perception(const ConfigNode& n, PbvsConfig& c) {
  require(n.defined(), "{}: a pbvs scenario needs a 'perception' section listing its features",
          n.where());
  n.check_keys({"features", "min_area_px", "min_features"});
  const ConfigNode list = n.child("features");
  require(list.is_sequence() && list.size() >= 2,
          "{}: 'perception.features' must list at least 2 features {{hsv, height_m}}",
          list.where());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode f = list.at(i);
    f.check_keys({"hsv", "height_m"});
    PbvsFeatureConfig fc;
    const auto hsv = f.numbers("hsv", {fc.hsv.begin(), fc.hsv.end()}, 6);
    for (std::size_t k = 0; k < 6; ++k) {
      const double hi = (k % 3 == 0) ? 180 : 255;
      require(hsv[k] >= 0 && hsv[k] <= hi, "{}: HSV value {} out of range [0, {}]", f.where(),
              hsv[k], hi);
      fc.hsv[k] = hsv[k];
    }
    fc.height_m = f.number("height_m", fc.height_m, 0.0, 10.0);
    c.features.push_back(fc);
  }
  c.min_area_px = n.integer("min_area_px", c.min_area_px, 1, 1 << 24);
  c.min_features =
      n.integer("min_features", c.min_features, 1, static_cast<int>(c.features.size()));
}

void parse_ekf(const ConfigNode& n, estimation::FeatureEkfOptions& e) {
  if (!n.defined()) return;
  n.check_keys({"pixel_sigma", "sigma_xy0_m", "sigma_theta0_deg", "sigma_feature0_m", "q_xy_m",
                "q_theta_deg", "wheel_sigma_fraction", "gate_chi2", "update_iterations"});
  e.pixel_sigma = n.number("pixel_sigma", e.pixel_sigma, 1e-3, 100);
  e.sigma_xy0_m = n.number("sigma_xy0_m", e.sigma_xy0_m, 1e-4, 100);
  e.sigma_theta0_rad =
      deg2rad(n.number("sigma_theta0_deg", rad2deg(e.sigma_theta0_rad), 1e-3, 360));
  e.sigma_feature0_m = n.number("sigma_feature0_m", e.sigma_feature0_m, 1e-4, 100);
  e.q_xy_m = n.number("q_xy_m", e.q_xy_m, 0, 10);
  e.q_theta_rad = deg2rad(n.number("q_theta_deg", rad2deg(e.q_theta_rad), 0, 90));
  e.wheel_sigma_fraction = n.number("wheel_sigma_fraction", e.wheel_sigma_fraction, 0, 1);
  e.gate_chi2 = n.number("gate_chi2", e.gate_chi2, 1e-3, 1e12);
  e.update_iterations = n.integer("update_iterations", e.update_iterations, 1, 50);
}

void parse_controller(const ConfigNode& n, control::PbvsFovController::Options& o,
                      estimation::FeatureEkfOptions& e) {
  if (!n.defined()) return;
  n.check_keys({"type", "goal", "lambda", "half_fov_deg", "threshold_deg", "dead_zone_m",
                "heading_tolerance_deg", "max_v", "max_omega", "lookahead_s", "ekf"});
  n.choice("type", "pbvs", {"pbvs"});
  o.goal = parse_pose(n.child("goal"), o.goal);
  o.lambda = n.number("lambda", o.lambda, 1e-3, 100);
  o.half_fov_rad = deg2rad(n.number("half_fov_deg", rad2deg(o.half_fov_rad), 1, 89));
  o.switch_threshold_rad =
      deg2rad(n.number("threshold_deg", rad2deg(o.switch_threshold_rad), 0.5, 89));
  require(o.switch_threshold_rad < o.half_fov_rad,
          "{}: controller.threshold_deg must be below half_fov_deg (Delta_j < Delta)", n.where());
  o.dead_zone_m = n.number("dead_zone_m", o.dead_zone_m, 1e-3, 10);
  o.heading_tolerance_rad =
      deg2rad(n.number("heading_tolerance_deg", rad2deg(o.heading_tolerance_rad), 1e-3, 90));
  o.max_v = n.number("max_v", o.max_v, 1e-3, 10);
  o.max_omega = n.number("max_omega", o.max_omega, 1e-3, 20);
  o.lookahead_s = n.number("lookahead_s", o.lookahead_s, o.short_horizon_s, 600);
  parse_ekf(n.child("ekf"), e);
}

/// The camera's ground-plane pose in the robot frame: its position and the heading of its
/// optical axis (for the horizontal bearing (1.8)).
Pose2 ground_mount(const Eigen::Isometry3d& robot_T_camera) {
  const Eigen::Vector3d axis = robot_T_camera.linear().col(2);
  return {robot_T_camera.translation().x(), robot_T_camera.translation().y(),
          std::atan2(axis.y(), axis.x())};
}

vision::ColourTargetOptions feature_options(const PbvsConfig& c, const PbvsFeatureConfig& f) {
  vision::ColourTargetOptions o;
  o.ranges = {{cv::Scalar(f.hsv[0], f.hsv[1], f.hsv[2]), cv::Scalar(f.hsv[3], f.hsv[4], f.hsv[5])}};
  o.min_area_px = c.min_area_px;
  // A poster 4-5 m away is a blob of about ten pixels: its outline is far from a clean 4-gon.
  o.quad_area_tolerance = 0.3;
  return o;
}

SystemInfo pbvs_system(bool switching) {
  SystemInfo info;
  info.name = switching ? "pbvs-fov" : "pbvs-single-law";
  info.description = switching ? "PBVS with EKF localisation and five switched Lyapunov laws "
                                 "keeping the features in view (from PBVS Towards IBVS, 1.3)"
                               : "PBVS with EKF localisation and the Lyapunov law (1.7) alone, "
                                 "no field-of-view switching (from PBVS Towards IBVS, 1.3)";
  info.docs = "docs/pbvs-fov.md";
  info.parse = [switching](const Scenario& s) { return std::any(parse_pbvs_config(s, switching)); };
  info.simulate = [](const Scenario& s) { return std::make_unique<PbvsPipeline>(s); };
  return info;
}

}  // namespace

PbvsConfig parse_pbvs_config(const Scenario& s, bool switching) {
  PbvsConfig c;
  c.controller.switching = switching;
  c.controller.max_v = s.safety.max_v;
  c.controller.max_omega = s.safety.max_omega;
  parse_perception(s.perception_node, c);
  parse_controller(s.controller_node, c.controller, c.ekf);
  c.controller.robot_T_camera = ground_mount(s.camera.mount.robot_T_camera());
  c.ekf.camera = camera::PinholeCamera(s.camera.intrinsics, s.camera.distortion);
  c.ekf.robot_T_camera = s.camera.mount.robot_T_camera();
  c.ekf.axle_length_m = s.drive.axle_length;
  c.ekf.wheel_sigma_fraction = std::max(c.ekf.wheel_sigma_fraction, s.odometry.wheel_speed_sigma);
  c.controller.validate();
  c.ekf.validate();
  return c;
}

SystemInfo pbvs_fov_system() { return pbvs_system(true); }
SystemInfo pbvs_single_law_system() { return pbvs_system(false); }

PbvsPipeline::PbvsPipeline(const Scenario& scenario)
    : scenario_(scenario),
      config_(system_config<PbvsConfig>(scenario_)),
      world_(build_world(scenario_.world)),
      camera_(scenario_.camera.intrinsics, scenario_.camera.distortion),
      rng_(static_cast<std::uint64_t>(scenario_.run.seed)),
      platform_(scenario_, rng_.split()) {
  const Scenario& s = scenario_;
  const std::size_t n = config_.features.size();
  require(world_.posters().size() == n, "scenario '{}': {} features but {} posters in the world",
          s.name, n, world_.posters().size());
  for (std::size_t i = 0; i < n; ++i) {
    const sim::Poster& p = world_.posters()[i];
    require(std::abs(p.centre.z() - config_.features[i].height_m) < 0.01,
            "scenario '{}': feature {} has height_m {} but its poster's centre is at {} m", s.name,
            i, config_.features[i].height_m, p.centre.z());
    true_features_.push_back(p.centre.head<2>());
  }
  std::vector<vision::ColourTargetOptions> options;
  for (const auto& f : config_.features) options.push_back(feature_options(config_, f));
  perception_ = std::make_unique<vision::ColourFeaturesPerception>(options, config_.min_features);

  sim::RenderOptions ro = render_options(s.camera);
  sim::Renderer renderer(camera_, ro);
  Rng goal_rng = rng_.split();
  renderer.render(world_, platform_.world_T_camera(config_.controller.goal), goal_image_,
                  &goal_rng);

  // The features' goal-frame positions: the goal image's pixels at the known heights (the
  // paper's prior of about 20 cm around them), then the goal image as a measurement.
  const vision::ColourFeatures goal = perception_->detect(goal_image_);
  std::vector<estimation::GroundFeature> initial;
  for (std::size_t i = 0; i < n; ++i) {
    require(goal.pixels[i].has_value(), "scenario '{}': feature {} is not seen in the goal image "
            "({})", s.name, i, goal.status[i]);
    const auto p = estimation::point_at_known_height(camera_, config_.ekf.robot_T_camera,
                                                     *goal.pixels[i], config_.features[i].height_m);
    require(p.has_value(), "scenario '{}': feature {} at the camera's height gives no depth",
            s.name, i);
    initial.push_back({p->head<2>(), config_.features[i].height_m});
    desired_.push_back(*goal.pixels[i]);
  }
  ekf_ = std::make_unique<estimation::FeatureEkf>(config_.ekf, Pose2{}, initial);
  ekf_->update_from_goal(goal.pixels);

  controller_ = std::make_unique<control::PbvsFovController>(config_.controller);
  sim_camera_ = std::make_unique<sim::SimulatedCamera>(
      world_, renderer, [this] { return platform_.true_world_T_camera(); },
      [this] { return platform_.time(); }, s.camera.latency_frames, rng_.split());
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

Loop PbvsPipeline::loop() {
  Loop loop = platform_.loop(sim_camera_.get(), perception_.get(), controller_.get(), safety_.get());
  loop.estimate = [this](const vision::Observation& o, const Pose2& odometry) {
    return estimate(o, odometry);
  };
  return loop;
}

estimation::Estimate PbvsPipeline::estimate(const vision::Observation& obs, const Pose2& odometry) {
  const auto* features = obs.payload_as<vision::ColourFeatures>();
  const std::size_t n = config_.features.size();
  if (!localised_) {
    // Least squares (1.5) on the first frame with enough features starts the filter.
    if (!obs.valid || !features) return {};
    std::vector<Eigen::Vector2d> goal_points, seen;
    for (std::size_t i = 0; i < n; ++i) {
      if (!features->pixels[i]) continue;
      const auto p = estimation::point_at_known_height(camera_, config_.ekf.robot_T_camera,
                                                       *features->pixels[i],
                                                       config_.features[i].height_m);
      if (!p) continue;
      goal_points.push_back(ekf_->feature(i).position);
      seen.push_back(p->head<2>());
    }
    if (seen.size() < 2) return {};
    ekf_->reset_pose(estimation::localise_least_squares(goal_points, seen).pose);
    localised_ = true;
  } else {
    const Eigen::Vector2d arcs = estimation::wheel_arcs(last_odometry_, odometry,
                                                        config_.ekf.axle_length_m);
    ekf_->predict(arcs[0], arcs[1]);
  }
  last_odometry_ = odometry;
  if (obs.valid && features) gated_ += ekf_->update(features->pixels).gated;

  const Pose2& goal = config_.controller.goal;
  EkfSample sample;
  sample.t = platform_.time();
  sample.estimate = ekf_->pose();
  sample.covariance = ekf_->pose_covariance();
  sample.truth = goal.inverse() * platform_.robot().true_pose();
  sample.nees = estimation::pose_nees(sample.estimate, sample.covariance, sample.truth);
  ekf_log_.push_back(sample);

  estimation::Estimate e;
  e.pose = goal * sample.estimate;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>() = goal.rotation();
  e.covariance = R * sample.covariance * R.transpose();
  e.valid = true;
  for (std::size_t i = 0; i < n; ++i) e.landmarks.push_back(goal * ekf_->feature(i).position);
  return e;
}

std::vector<double> PbvsPipeline::true_bearings(const RunLog& log, std::size_t feature) const {
  std::vector<double> b;
  b.reserve(log.size());
  for (const Pose2& p : log.truth)
    b.push_back(control::feature_bearing(p, config_.controller.robot_T_camera,
                                         true_features_[feature]));
  return b;
}

nlohmann::json PbvsPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const double delta = config_.controller.half_fov_rad;
  std::vector<double> worst(log.size(), 0.0);
  for (std::size_t f = 0; f < true_features_.size(); ++f) {
    const auto b = true_bearings(log, f);
    for (std::size_t i = 0; i < b.size(); ++i) worst[i] = std::max(worst[i], std::abs(b[i]));
  }
  int violations = 0;
  double max_bearing = 0.0;
  for (double w : worst) {
    violations += w > delta;
    max_bearing = std::max(max_bearing, w);
  }
  double nees_sum = 0.0;
  for (const auto& s : ekf_log_) nees_sum += s.nees;
  const Pose2 final_pose = platform_.robot().true_pose();
  const Pose2& goal = config_.controller.goal;
  const bool parked = geometry::position_distance(final_pose, goal) <=
                      config_.controller.dead_zone_m + 0.05;
  const bool success = run.status == control::Status::converged && parked && violations == 0;
  nlohmann::json m = common_metrics(scenario_, run, log, final_pose, goal,
                                    last_finite(log.feature_error_px), success);
  m["fov"] = {{"max_bearing_deg", rad2deg(max_bearing)},
              {"violations", violations},
              {"switches", controller_->switches()},
              {"half_fov_deg", rad2deg(delta)},
              {"threshold_deg", rad2deg(config_.controller.switch_threshold_rad)},
              {"switching", config_.controller.switching}};
  const EkfSample* last = ekf_log_.empty() ? nullptr : &ekf_log_.back();
  m["ekf"] = {{"nees_mean", ekf_log_.empty() ? nlohmann::json(nullptr)
                                             : nlohmann::json(nees_sum / ekf_log_.size())},
              {"updates", ekf_log_.size()},
              {"gated", gated_},
              {"final_position_error_m",
               last ? nlohmann::json(geometry::position_distance(last->estimate, last->truth))
                    : nlohmann::json(nullptr)}};
  return m;
}

std::vector<std::pair<std::string, std::string>> PbvsPipeline::extra_plots(
    const RunLog& log) const {
  std::vector<std::pair<std::string, std::string>> plots;
  const double delta = config_.controller.half_fov_rad;
  const double delta_j = config_.controller.switch_threshold_rad;
  const auto bands = io::phase_bands(log.t, log.phase);
  {
    io::SvgPlot::Options o;
    o.title = "Path with the FOV cone (+-Delta) where the law switched";
    o.x_label = "x [m]";
    o.y_label = "y [m]";
    o.equal_aspect = true;
    o.auto_height = true;
    io::SvgPlot plot(o);
    std::vector<double> xs, ys;
    for (const auto& p : log.truth) {
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
    plot.add_line("true path", xs, ys, "#1f77b4");
    std::vector<double> ex, ey;
    for (const auto& s : ekf_log_) {
      const Pose2 w = config_.controller.goal * s.estimate;
      ex.push_back(w.x);
      ey.push_back(w.y);
    }
    plot.add_line("EKF estimate", ex, ey, "#ff7f0e", true);
    bool named = false;
    // Sliding along the border switches every few steps: one cone per 0.3 m of path is enough.
    std::optional<Pose2> last_cone;
    for (std::size_t i = 1; i < log.size() && i < log.truth.size(); ++i) {
      const bool law = log.phase[i].rfind("law", 0) == 0;
      if (!law || log.phase[i] == log.phase[i - 1]) continue;
      if (last_cone && geometry::position_distance(*last_cone, log.truth[i]) < 0.3) continue;
      last_cone = log.truth[i];
      const Pose2 cam = log.truth[i] * config_.controller.robot_T_camera;
      for (const double side : {-delta, delta}) {
        plot.add_line(named ? "" : "FOV cone at a switch",
                      {cam.x, cam.x + 1.5 * std::cos(cam.theta + side)},
                      {cam.y, cam.y + 1.5 * std::sin(cam.theta + side)}, "#7f7f7f", true);
        named = true;
      }
    }
    io::MarkerSeries features{"features", {}, {}, io::MarkerShape::kDiamond, "#d62728"};
    for (const auto& f : true_features_) {
      features.xs.push_back(f.x());
      features.ys.push_back(f.y());
    }
    plot.add_markers(features);
    if (!log.truth.empty())
      plot.add_marker("start", log.truth.front().x, log.truth.front().y,
                      io::MarkerShape::kCircle, "#2ca02c");
    plot.add_marker("goal", config_.controller.goal.x, config_.controller.goal.y,
                    io::MarkerShape::kStar, "#9467bd");
    plots.emplace_back("pbvs_path", plot.to_svg());
  }
  {
    std::vector<io::TimeSeries> series;
    for (std::size_t f = 0; f < true_features_.size(); ++f) {
      auto b = true_bearings(log, f);
      for (double& v : b) v = rad2deg(v);
      series.push_back({"feature " + std::to_string(f + 1), b, "", false});
    }
    auto constant = [&](double v) { return std::vector<double>(log.size(), rad2deg(v)); };
    series.push_back({"+-Delta", constant(delta), "#d62728", true});
    series.push_back({"", constant(-delta), "#d62728", true});
    series.push_back({"+-Delta_j", constant(delta_j), "#ff7f0e", true});
    series.push_back({"", constant(-delta_j), "#ff7f0e", true});
    io::TimeSeriesOptions o;
    o.title = "Bearing gamma of each feature (1.8), true";
    o.y_label = "gamma [deg]";
    o.robust_y.reset();
    plots.emplace_back("fov_bearing", io::time_series_plot(log.t, series, bands, o).to_svg());
  }
  {
    std::vector<double> t, ex, ey, eth, sx, sy, sth, msx, msy, msth;
    for (const auto& s : ekf_log_) {
      t.push_back(s.t);
      ex.push_back(s.estimate.x - s.truth.x);
      ey.push_back(s.estimate.y - s.truth.y);
      eth.push_back(rad2deg(geometry::wrap_angle(s.estimate.theta - s.truth.theta)));
      sx.push_back(3 * std::sqrt(s.covariance(0, 0)));
      sy.push_back(3 * std::sqrt(s.covariance(1, 1)));
      sth.push_back(rad2deg(3 * std::sqrt(s.covariance(2, 2))));
      msx.push_back(-sx.back());
      msy.push_back(-sy.back());
      msth.push_back(-sth.back());
    }
    io::TimeSeriesOptions o;
    o.title = "EKF position error (goal frame) with 3 sigma";
    o.y_label = "error [m]";
    o.robust_y.reset();
    plots.emplace_back("ekf_position_error",
                       io::time_series_plot(t,
                                            {{"x error", ex, "#1f77b4", false},
                                             {"+-3 sigma x", sx, "#1f77b4", true},
                                             {"", msx, "#1f77b4", true},
                                             {"y error", ey, "#2ca02c", false},
                                             {"+-3 sigma y", sy, "#2ca02c", true},
                                             {"", msy, "#2ca02c", true}},
                                            {}, o)
                           .to_svg());
    o.title = "EKF heading error with 3 sigma";
    o.y_label = "error [deg]";
    plots.emplace_back("ekf_heading_error",
                       io::time_series_plot(t,
                                            {{"theta error", eth, "#9467bd", false},
                                             {"+-3 sigma", sth, "#9467bd", true},
                                             {"", msth, "#9467bd", true}},
                                            {}, o)
                           .to_svg());
  }
  return plots;
}

}  // namespace visnav::app
