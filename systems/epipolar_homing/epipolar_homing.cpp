#include "systems/epipolar_homing/epipolar_homing.hpp"

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/runtime/build_world.hpp"

namespace visnav::systems {

namespace {

using geometry::deg2rad;
using geometry::rad2deg;

/// Point mode does not need pictures: a 1x1 frame per step unless a video is recorded.
class StampSource : public camera::CameraSource {
 public:
  explicit StampSource(std::function<double()> clock) : clock_(std::move(clock)) {}
  std::optional<camera::Frame> grab() override {
    camera::Frame f;
    f.image = cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0));
    f.stamp = clock_();
    f.index = count_++;
    return f;
  }

 private:
  std::function<double()> clock_;
  std::int64_t count_ = 0;
};

std::vector<Eigen::Vector3d> sample_plane_points(const std::vector<PlaneConfig>& planes, int n,
                                                 Rng& rng) {
  std::vector<Eigen::Vector3d> pts;
  double total = 0;
  for (const auto& p : planes) total += p.width_m * p.height_m;
  for (const auto& p : planes) {
    const int k = static_cast<int>(std::round(n * p.width_m * p.height_m / total));
    const Eigen::Vector3d h(-std::sin(p.yaw), std::cos(p.yaw), 0.0);
    for (int i = 0; i < k; ++i)
      pts.push_back(p.centre + h * rng.uniform(-0.5, 0.5) * p.width_m +
                    Eigen::Vector3d::UnitZ() * rng.uniform(-0.5, 0.5) * p.height_m);
  }
  return pts;
}

/// Image mode: the control thread's CPU time in perception (a wait for the detection worker
/// costs none), the tracks and the detections, from the perception's diagnostics.
nlohmann::json perception_metrics(const RunLog& log) {
  std::map<std::string, std::vector<double>> v;
  for (const auto& d : log.diagnostics)
    for (const char* k : {"perceive_cpu_ms", "tracks", "detected", "wait_ms", "matches"})
      if (const auto it = d.find(k); it != d.end()) v[k].push_back(it->second);
  double detections = 0, waited_ms = 0;
  for (double x : v["detected"]) detections += x;
  for (double x : v["wait_ms"]) waited_ms += x;
  return {{"cpu_ms_median", median(v["perceive_cpu_ms"])},
          {"cpu_ms_p99", percentile(v["perceive_cpu_ms"], 99)},
          {"matches_median", median(v["matches"])},
          {"detections", detections},
          {"worker_wait_ms_total", waited_ms}};
}

}  // namespace

namespace {

void parse_tracking(const ConfigNode& tr, EpipolarConfig& c) {
  if (!tr.defined()) return;
  tr.check_keys({"enabled", "asynchronous", "latency_frames", "redetect_every", "min_tracks",
                 "epipolar_filter", "filter_strikes", "max_tracks", "merge_budget", "fb_px"});
  c.tracking.enabled = tr.get<bool>("enabled", true);
  c.tracking.asynchronous = tr.get<bool>("asynchronous", c.tracking.asynchronous);
  c.tracking.latency_frames = tr.integer("latency_frames", c.tracking.latency_frames, 0, 1000);
  c.tracking.epipolar_filter = tr.get<bool>("epipolar_filter", c.tracking.epipolar_filter);
  c.tracking.filter_strikes = tr.integer("filter_strikes", c.tracking.filter_strikes, 1, 1000);
  c.tracking.max_tracks = tr.integer("max_tracks", c.tracking.max_tracks, 8, 100000);
  c.tracking.merge_budget = tr.integer("merge_budget", c.tracking.merge_budget, 1, 100000);
  c.tracking.redetect_every = tr.integer("redetect_every", c.tracking.redetect_every, 1, 10000);
  c.tracking.min_tracks = tr.integer("min_tracks", c.tracking.min_tracks, 8, 100000);
  c.tracking.max_fb_error_px = tr.number("fb_px", c.tracking.max_fb_error_px, 0.01, 100);
}

void parse_assumed(const ConfigNode& a, EpipolarConfig& c) {
  if (!a.defined()) return;
  a.check_keys({"fx", "fy", "cx", "cy"});
  c.measure.assumed.fx = a.number("fx", c.measure.assumed.fx, 1, 1e5);
  c.measure.assumed.fy = a.number("fy", c.measure.assumed.fy, 1, 1e5);
  c.measure.assumed.cx = a.number("cx", c.measure.assumed.cx);
  c.measure.assumed.cy = a.number("cy", c.measure.assumed.cy);
}

void parse_perception(const ConfigNode& p, EpipolarConfig& c) {
  if (!p.defined()) return;
  p.check_keys({"mode", "points", "noise_px", "outlier_fraction", "features", "max_features",
                "grid", "ratio", "sigma_px", "min_matches", "assumed", "contrast_threshold",
                "tracking"});
  c.mode = p.choice("mode", c.mode, {"images", "points"});
  c.num_points = p.integer("points", c.num_points, 8, 100000);
  c.point_noise_px = p.number("noise_px", c.point_noise_px, 0, 100);
  c.outlier_fraction = p.number("outlier_fraction", c.outlier_fraction, 0, 0.9);
  c.features.type = vision::parse_feature_type(p.get<std::string>("features", "sift"));
  c.features.max_features = p.integer("max_features", 600, 0, 100000);
  c.features.sift_contrast_threshold =
      p.number("contrast_threshold", c.features.sift_contrast_threshold, 0, 1);
  const auto grid = p.numbers("grid", {8, 6, 12}, 3);
  c.features.grid_cols = static_cast<int>(grid[0]);
  c.features.grid_rows = static_cast<int>(grid[1]);
  c.features.max_per_cell = static_cast<int>(grid[2]);
  c.matching.ratio = p.number("ratio", 0.0, 0, 1);
  const double sigma = p.number("sigma_px", 1.0, 0.01, 100);
  c.measure.two_view.fundamental.sigma_px = sigma;
  c.measure.two_view.homography.sigma_px = sigma;
  c.measure.min_matches = p.integer("min_matches", c.measure.min_matches, 8, 100000);
  parse_tracking(p.child("tracking"), c);
  parse_assumed(p.child("assumed"), c);
}

void parse_controller(const ConfigNode& n, EpipolarConfig& c) {
  if (!n.defined()) return;
  auto& k = c.controller;
  n.check_keys({"type",
                "goal",
                "distance_m",
                "k_c",
                "k_t",
                "T_e",
                "singular_px",
                "align_tolerance_px",
                "max_align_v",
                "approach_v",
                "jump_px",
                "median_window",
                "jump_count",
                "last_metre_scale",
                "switch_min_scale",
                "max_scale_mad",
                "scene_depth_m",
                "k_s",
                "min_v",
                "scale_tolerance",
                "scale_passes",
                "k_r",
                "rotation_tolerance_deg",
                "converge_frames",
                "compensate_offset",
                "max_dropped_frames",
                "max_time_in_phase",
                "max_seek_deg",
                "success_position_m",
                "success_heading_deg"});
  n.choice("type", "epipolar", {"epipolar"});
  c.goal = parse_pose(n.child("goal"), c.goal);
  k.distance_m = n.number("distance_m", k.distance_m, 0.01, 1e4);
  k.k_c = n.number("k_c", k.k_c, 1e-3, 100);
  k.k_t = n.number("k_t", k.k_t, 0, 100);
  k.T_e = n.number("T_e", k.T_e, 0, 1e4);
  k.singular_px = n.number("singular_px", k.singular_px, 0, 1e3);
  k.align_tolerance_px = n.number("align_tolerance_px", k.align_tolerance_px, 0, 1e3);
  k.max_align_v = n.number("max_align_v", k.max_align_v, 0, 10);
  k.approach_v = n.number("approach_v", k.approach_v, 1e-3, 10);
  k.jump_px = n.number("jump_px", k.jump_px, 0.1, 1e4);
  k.median_window = n.integer("median_window", k.median_window, 1, 100);
  k.jump_count = n.integer("jump_count", k.jump_count, 1, 100);
  k.last_metre_scale = n.number("last_metre_scale", k.last_metre_scale, 0, 1);
  k.switch_min_scale = n.number("switch_min_scale", k.switch_min_scale, 0, 1);
  k.max_scale_mad = n.number("max_scale_mad", k.max_scale_mad, 0, 10);
  k.scene_depth_m = n.number("scene_depth_m", k.scene_depth_m, 0.1, 1e4);
  k.k_s = n.number("k_s", k.k_s, 1e-3, 100);
  k.min_v = n.number("min_v", k.min_v, 0, 10);
  k.scale_tolerance = n.number("scale_tolerance", k.scale_tolerance, 1e-5, 0.5);
  k.scale_passes = n.integer("scale_passes", k.scale_passes, 1, 10);
  k.k_r = n.number("k_r", k.k_r, 1e-3, 100);
  k.rotation_tolerance =
      deg2rad(n.number("rotation_tolerance_deg", rad2deg(k.rotation_tolerance), 1e-3, 45));
  k.converge_frames = n.integer("converge_frames", k.converge_frames, 1, 1000);
  k.max_seek_deg = n.number("max_seek_deg", k.max_seek_deg, 0, 180);
  k.compensate_offset = n.get<bool>("compensate_offset", k.compensate_offset);
  k.max_dropped_frames = n.integer("max_dropped_frames", k.max_dropped_frames, 0, 1000);
  k.max_time_in_phase = n.number("max_time_in_phase", k.max_time_in_phase, 0.1, 1e5);
  c.success_position_m = n.number("success_position_m", c.success_position_m, 0, 100);
  c.success_heading_deg = n.number("success_heading_deg", c.success_heading_deg, 0, 180);
}

}  // namespace

EpipolarConfig parse_epipolar_config(const Scenario& s) {
  EpipolarConfig c;
  c.measure.assumed = s.camera.intrinsics;
  parse_perception(s.perception_node, c);
  c.measure.two_view.fundamental.seed = static_cast<std::uint64_t>(s.run.seed);
  c.measure.two_view.homography.seed = static_cast<std::uint64_t>(s.run.seed) + 1;
  auto& k = c.controller;
  k.f_px = c.measure.assumed.fx;
  k.cx = c.measure.assumed.cx;
  k.max_v = s.safety.max_v;
  k.max_omega = s.safety.max_omega;
  k.min_matches = c.measure.min_matches;
  k.camera_offset_m = s.camera.mount.position.x();
  parse_controller(s.controller_node, c);
  return c;
}

std::unique_ptr<control::EpipolarController> make_epipolar_controller(const Scenario& s) {
  return std::make_unique<control::EpipolarController>(system_config<EpipolarConfig>(s).controller);
}

SystemParts make_epipolar_image_parts(const Scenario& s, const cv::Mat& goal_image) {
  const EpipolarConfig& c = system_config<EpipolarConfig>(s);
  require(!goal_image.empty(), "scenario '{}': epipolar homing needs the goal image", s.name);
  require(
      goal_image.cols == s.camera.intrinsics.width && goal_image.rows == s.camera.intrinsics.height,
      "scenario '{}': the goal image is {}x{}, the camera {}x{}", s.name, goal_image.cols,
      goal_image.rows, s.camera.intrinsics.width, s.camera.intrinsics.height);
  vision::EpipolarImagePerception::Options po;
  po.features = c.features;
  po.matching = c.matching;
  po.tracking = c.tracking;
  po.measure = c.measure;
  auto perception = std::make_unique<vision::EpipolarImagePerception>(goal_image, po);
  require(perception->reference_feature_count() >= c.measure.min_matches,
          "scenario '{}': only {} features in the goal image (need {})", s.name,
          perception->reference_feature_count(), c.measure.min_matches);
  SystemParts parts;
  parts.perception = std::move(perception);
  parts.controller = make_epipolar_controller(s);
  return parts;
}

SystemInfo epipolar_homing_system() {
  SystemInfo info;
  info.name = "epipolar-homing";
  info.description =
      "teach-by-showing homing on the epipoles (Nonholonomic epipolar visual "
      "servoing)";
  info.docs = "docs/epipolar-servoing.md";
  info.parse = [](const Scenario& s) { return std::any(parse_epipolar_config(s)); };
  info.simulate = [](const Scenario& s) { return std::make_unique<EpipolarPipeline>(s); };
  info.drive = [](const Scenario& s, const cv::Mat& goal_image) {
    require(system_config<EpipolarConfig>(s).mode == "images",
            "scenario '{}': perception.mode 'points' projects the simulator's 3-D points; on real "
            "frames use mode 'images'",
            s.name);
    return make_epipolar_image_parts(s, goal_image);
  };
  return info;
}

EpipolarPipeline::EpipolarPipeline(const Scenario& s)
    : SimulatedPipeline(s), config_(system_config<EpipolarConfig>(s)) {
  sim::RenderOptions ro = render_options(s.camera);
  sim::Renderer renderer(camera_, ro);
  const Eigen::Isometry3d goal_camera = platform_.world_T_camera(config_.goal);
  // Teach by showing: the one image taken at the goal.
  Rng goal_rng = rng_.split();
  renderer.render(world_, goal_camera, goal_image_, &goal_rng);

  auto true_camera = [this] { return platform_.true_world_T_camera(); };
  auto clock = [this] { return platform_.time(); };
  const bool images = config_.mode == "images";
  // The camera's noise stream is split off whether or not frames are rendered, so that recording
  // a video (point mode renders only for it) never changes the run's other random streams.
  Rng camera_rng = rng_.split();
  if (images || s.run.video || s.run.save_frames) {
    camera_source_ = std::make_unique<sim::SimulatedCamera>(world_, renderer, true_camera, clock,
                                                            s.camera.latency_frames, camera_rng);
  } else {
    camera_source_ = std::make_unique<StampSource>(clock);
  }
  rng_.split();  // (was the frame-drop stream, now faults.drop_probability: keeps the others)

  if (images) {
    parts_ = make_epipolar_image_parts(s, goal_image_);
  } else {
    require(!s.world.planes.empty(),
            "scenario '{}': point mode samples points on world.planes, "
            "and there are none",
            s.name);
    Rng prng = rng_.split();
    std::vector<Eigen::Vector3d> pts =
        sample_plane_points(s.world.planes, config_.num_points, prng);
    vision::EpipolarPointPerception::Options po;
    po.noise_px = config_.point_noise_px;
    po.outlier_fraction = config_.outlier_fraction;
    po.measure = config_.measure;
    auto perception = std::make_unique<vision::EpipolarPointPerception>(
        std::move(pts), camera_, goal_camera, true_camera, po, rng_.split());
    parts_.desired_pixels = perception->reference_pixels();
    parts_.perception = std::move(perception);
    parts_.controller = make_epipolar_controller(s);
  }
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

Loop EpipolarPipeline::loop() {
  return platform_.loop(camera_source_.get(), parts_.perception.get(), parts_.controller.get(),
                        safety_.get());
}

nlohmann::json EpipolarPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const geometry::Pose2 final_pose = platform_.robot().true_pose();
  const geometry::Pose2& goal = config_.goal;
  const double pos = geometry::position_distance(final_pose, goal);
  const double head = rad2deg(geometry::heading_distance(final_pose, goal));
  const std::vector<SuccessCheck> checks{
      converged(run), at_most("position_error_m", pos, config_.success_position_m),
      at_most("heading_error_deg", head, config_.success_heading_deg)};
  nlohmann::json m = common_metrics(scenario_, run, log, final_pose, goal,
                                    std::numeric_limits<double>::quiet_NaN(), checks);
  // Errors in the goal frame, and in the paper's (x lateral to the right, z forward) terms.
  const geometry::Pose2 rel = goal.inverse() * final_pose;
  m["final"]["goal_frame"] = {
      {"forward_m", rel.x},  {"left_m", rel.y},    {"theta_deg", rad2deg(rel.theta)},
      {"paper_x_m", -rel.y}, {"paper_z_m", rel.x}, {"paper_phi_deg", -rad2deg(rel.theta)}};
  m["epipolar"] = {{"mode", config_.mode},
                   {"final_phase", log.phase.empty() ? "" : log.phase.back()},
                   {"noise_px", config_.point_noise_px},
                   {"assumed_fx", config_.measure.assumed.fx},
                   {"assumed_cx", config_.measure.assumed.cx},
                   {"compensate_offset", config_.controller.compensate_offset},
                   {"camera_offset_m", config_.controller.camera_offset_m}};
  // Time at which each phase was first entered.
  nlohmann::json phases = nlohmann::json::object();
  for (std::size_t i = 0; i < log.size(); ++i)
    if (!log.phase[i].empty() && !phases.contains(log.phase[i])) phases[log.phase[i]] = log.t[i];
  m["epipolar"]["phase_start_s"] = phases;
  if (config_.mode == "images") m["epipolar"]["perception"] = perception_metrics(log);
  return m;
}

std::vector<std::pair<std::string, std::string>> EpipolarPipeline::extra_plots(
    const RunLog& log) const {
  // Near the goal the epipoles are ill-conditioned (hundreds of px of noise over the last third
  // of a run): the axes follow the 5-95 % band, so the paper's trajectories stay visible.
  const io::RobustRange kEpipoleRange{0.05, 0.95, 0.1};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto column = [&](const std::string& name) {
    std::vector<double> v(log.size(), nan);
    for (std::size_t i = 0; i < log.size(); ++i) {
      const auto it = log.diagnostics[i].find(name);
      if (it != log.diagnostics[i].end()) v[i] = it->second;
    }
    return v;
  };
  const auto bands = io::phase_bands(log.t, log.phase);
  std::vector<std::pair<std::string, std::string>> plots;
  {
    io::TimeSeriesOptions o;
    o.title = "Current epipole e_c (paper Fig. 6/7)";
    o.robust_y = kEpipoleRange;
    o.y_label = "e_c - c_x [px]";
    plots.emplace_back(
        "epipole_current",
        io::time_series_plot(log.t,
                             {{"measured", column("e_c_px"), "", false},
                              {"filtered", column("e_c_filtered_px"), "", false},
                              {"desired (7)", column("e_c_desired_px"), "#d62728", true}},
                             bands, o)
            .to_svg());
  }
  {
    io::TimeSeriesOptions o;
    o.title = "Target epipole e_t (paper Fig. 6/7)";
    o.robust_y = kEpipoleRange;
    o.y_label = "e_t - c_x [px]";
    plots.emplace_back(
        "epipole_target",
        io::time_series_plot(log.t,
                             {{"measured", column("e_t_px"), "", false},
                              {"filtered", column("e_t_filtered_px"), "", false},
                              {"desired (7)", column("e_t_desired_px"), "#d62728", true}},
                             bands, o)
            .to_svg());
  }
  {
    io::TimeSeriesOptions o;
    o.title = "Last metre: feature scale vs reference";
    o.y_label = "scale";
    plots.emplace_back(
        "feature_scale",
        io::time_series_plot(log.t, {{"scale", column("feature_scale"), "", false}}, bands, o)
            .to_svg());
  }
  {
    io::TimeSeriesOptions o;
    o.title = "Image rotation vs reference";
    o.y_label = "deg";
    plots.emplace_back("image_rotation",
                       io::time_series_plot(
                           log.t, {{"rotation", column("image_rotation_deg"), "", false}}, bands, o)
                           .to_svg());
  }
  return plots;
}

}  // namespace visnav::systems
