#include "systems/epipolar_homing/epipolar_homing.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "visnav/core/config_table.hpp"
#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/runtime/build_world.hpp"

namespace visnav::systems {

namespace {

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

using C = EpipolarConfig;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Read only when `perception` is given (an absent section keeps the library's defaults: 1000
// features, no grid).
constexpr int kMaxFeatures = 600;
constexpr std::array<int, 3> kGrid{8, 6, 12};

const ConfigTable<vision::EpipolarTrackingOptions>& tracking_keys() {
  using T = vision::EpipolarTrackingOptions;
  static const auto t =
      ConfigTable<T>()
          // A given `tracking` section turns tracking on unless it says otherwise.
          .custom(
              "enabled", {{"type", "boolean"}}, "",
              "KLT tracking between detections (true when this section is given)",
              [](const ConfigNode& n, const std::string& key, T& o) {
                o.enabled = n.get<bool>(key, true);
              },
              [](const T&) { return nlohmann::ordered_json(true); })
          .flag("asynchronous", &T::asynchronous,
                "detection and matching in a worker thread, merged later")
          .integer("latency_frames", &T::latency_frames, 0, 1000, "frames",
                   "asynchronous: frames from a detection's start to its merge")
          .flag("epipolar_filter", &T::epipolar_filter,
                "drop the tracks inconsistent with both F and H")
          .integer("filter_strikes", &T::filter_strikes, 1, 1000, "frames",
                   "... in this many frames in a row")
          .integer("max_tracks", &T::max_tracks, 8, 100000, "",
                   "asynchronous: at most this many tracks (the oldest go first)")
          .integer("merge_budget", &T::merge_budget, 1, 100000, "",
                   "asynchronous: matches a detection hands over, at least")
          .integer("redetect_every", &T::redetect_every, 1, 10000, "frames",
                   "frames between detection starts")
          .integer("min_tracks", &T::min_tracks, 8, 100000, "",
                   "detect as soon as possible when fewer tracks survive")
          .integer("window_px", &T::window_px, 3, 101, "px", "KLT window side")
          .integer("pyramid_levels", &T::pyramid_levels, 0, 8, "",
                   "KLT pyramid levels above the image")
          .number("fb_px", &T::max_fb_error_px, 0.01, 100, "px",
                  "KLT forward-backward round-trip error allowed");
  return t;
}

const ConfigTable<camera::Intrinsics>& assumed_keys() {
  using K = camera::Intrinsics;
  static const auto t =
      ConfigTable<K>()
          .number("fx", &K::fx, 1, 1e5, "px", "focal length in x the system believes")
          .default_from("camera.fx")
          .number("fy", &K::fy, 1, 1e5, "px", "focal length in y the system believes")
          .default_from("camera.fy")
          .number("cx", &K::cx, -kInf, kInf, "px", "principal point x the system believes")
          .default_from("camera.cx")
          .number("cy", &K::cy, -kInf, kInf, "px", "principal point y the system believes")
          .default_from("camera.cy");
  return t;
}

const ConfigTable<C>& perception_keys() {
  static const auto t =
      ConfigTable<C>()
          .choice("mode", &C::mode, {"images", "points"},
                  "images: features of rendered frames; points: ideal projections of 3-D points")
          .integer("points", &C::num_points, 8, 100000, "",
                   "point mode: points sampled on the scene's planes")
          .number("noise_px", &C::point_noise_px, 0, 100, "px",
                  "point mode: Gaussian noise of the projections")
          .number("outlier_fraction", &C::outlier_fraction, 0, 0.9, "",
                  "point mode: fraction of matches replaced by random pixels")
          .custom(
              "features", {{"type", "string"}, {"enum", {"sift", "harris-laplace", "orb"}}}, "",
              "image mode: the feature detector",
              [](const ConfigNode& n, const std::string& key, C& c) {
                c.features.type = vision::parse_feature_type(n.get<std::string>(key, "sift"));
              },
              [](const C& c) { return nlohmann::ordered_json(to_string(c.features.type)); })
          .custom(
              "max_features", {{"type", "integer"}, {"minimum", 0}, {"maximum", 100000}}, "",
              "strongest features kept per image (0: all; 1000 without a perception section)",
              [](const ConfigNode& n, const std::string& key, C& c) {
                c.features.max_features = n.integer(key, kMaxFeatures, 0, 100000);
              },
              [](const C&) { return nlohmann::ordered_json(kMaxFeatures); })
          .number(
              "contrast_threshold",
              [](C& c) -> double& { return c.features.sift_contrast_threshold; }, 0, 1, "",
              "SIFT's contrast threshold (smaller: more, weaker features)")
          .custom(
              "grid",
              {{"type", "array"},
               {"items", {{"type", "number"}}},
               {"minItems", 3},
               {"maxItems", 3}},
              "",
              "bucketing: [columns, rows, features per cell] (none without a perception "
              "section)",
              [](const ConfigNode& n, const std::string& key, C& c) {
                const auto grid =
                    n.numbers(key, {double(kGrid[0]), double(kGrid[1]), double(kGrid[2])}, 3);
                c.features.grid_cols = static_cast<int>(grid[0]);
                c.features.grid_rows = static_cast<int>(grid[1]);
                c.features.max_per_cell = static_cast<int>(grid[2]);
              },
              [](const C&) { return nlohmann::ordered_json(kGrid); })
          .number(
              "ratio", [](C& c) -> double& { return c.matching.ratio; }, 0, 1, "",
              "Lowe's ratio on top of mutual matching (0: off)")
          .custom(
              "sigma_px", {{"type", "number"}, {"minimum", 0.01}, {"maximum", 100.0}}, "px",
              "noise sigma of the matched points, for the robust F and H",
              [](const ConfigNode& n, const std::string& key, C& c) {
                const double sigma = n.number(key, 1.0, 0.01, 100);
                c.measure.two_view.fundamental.sigma_px = sigma;
                c.measure.two_view.homography.sigma_px = sigma;
              },
              [](const C&) { return nlohmann::ordered_json(1.0); })
          .integer(
              "min_matches", [](C& c) -> int& { return c.measure.min_matches; }, 8, 100000, "",
              "fewer matches give no epipoles (the controller holds, then stops)")
          .section("tracking", &C::tracking, tracking_keys(),
                   "image mode: KLT tracks between detections (default: detect every frame)")
          .section(
              "assumed", [](C& c) -> camera::Intrinsics& { return c.measure.assumed; },
              assumed_keys(), "the calibration the system believes (default: the camera's)");
  return t;
}

using O = control::EpipolarController::Options;

const ConfigTable<O>& servo_keys() {
  static const auto t =
      ConfigTable<O>()
          .number("distance_m", &O::distance_m, 0.01, 1e4, "m",
                  "the constant replacing the unknown distance d in the essential matrix")
          .number("k_c", &O::k_c, 1e-3, 100, "1/s", "gain on the current-epipole error")
          .number("k_t", &O::k_t, 0, 100, "1/s", "gain on the target-epipole error")
          .number("T_e", &O::T_e, 0, 1e4, "s",
                  "time for the current epipole to reach the principal point, eq. (7)")
          .number("singular_px", &O::singular_px, 0, 1e3, "px",
                  "current epipole within this: E is singular, no speed from the linearisation")
          .number("align_tolerance_px", &O::align_tolerance_px, 0, 1e3, "px",
                  "current epipole within this: the alignment ends (after T_e)")
          .number("max_align_v", &O::max_align_v, 0, 10, "m/s", "speed limit during the alignment")
          .number("approach_v", &O::approach_v, 1e-3, 10, "m/s", "forward speed along the baseline")
          .number("jump_px", &O::jump_px, 0.1, 1e4, "px",
                  "an epipole this far from its running median is rejected")
          .integer("median_window", &O::median_window, 1, 100, "frames",
                   "length of the running medians of the epipoles and the scale")
          .integer("jump_count", &O::jump_count, 1, 100, "",
                   "rejections in a row meaning ill-conditioned epipoles: the last metre starts");
  return t;
}

const ConfigTable<O>& last_metre_keys() {
  static const auto t =
      ConfigTable<O>()
          .number("last_metre_scale", &O::last_metre_scale, 0, 1, "",
                  "feature scale above which the last metre starts anyway")
          .number("switch_min_scale", &O::switch_min_scale, 0, 1, "",
                  "ill-conditioned epipoles end the approach only above this median scale")
          .number("max_scale_mad", &O::max_scale_mad, 0, 10, "",
                  "a scale whose pair ratios spread more than this is not trusted for switches")
          .number("scene_depth_m", &O::scene_depth_m, 0.1, 1e4, "m",
                  "assumed mean scene depth: converts 1 - scale to metres")
          .number("k_s", &O::k_s, 1e-3, 100, "1/s",
                  "last-metre gain on the distance from the scale")
          .number("min_v", &O::min_v, 0, 10, "m/s",
                  "last-metre speed floor until the scale is reached")
          .number("scale_tolerance", &O::scale_tolerance, 1e-5, 0.5, "",
                  "the last metre ends with the scale this close to 1")
          .integer("scale_passes", &O::scale_passes, 1, 10, "",
                   "last metre and final rotation run at most this many times")
          .number("k_r", &O::k_r, 1e-3, 100, "1/s", "gain of the final rotation")
          .degrees("rotation_tolerance_deg", &O::rotation_tolerance, 1e-3, 45,
                   "the final rotation ends with the image rotation below this")
          .integer("converge_frames", &O::converge_frames, 1, 1000, "frames",
                   "frames within a tolerance that end the last metre or the final rotation");
  return t;
}

const ConfigTable<O>& guard_keys() {
  static const auto t =
      ConfigTable<O>()
          .number("max_seek_deg", &O::max_seek_deg, 0, 180, "deg",
                  "largest turn towards the epipole while H is preferred (0: no seek)")
          .flag("last_metre", &O::last_metre,
                "false: the paper's ending, one final rotation where the epipoles degenerate "
                "(no last metre, no seek, GRIC ignored)")
          .flag("compensate_offset", &O::compensate_offset,
                "compensate the camera's offset ahead of the axis in the final rotation")
          .integer("max_dropped_frames", &O::max_dropped_frames, 0, 1000, "frames",
                   "invalid observations survived by holding the last command")
          .number("max_time_in_phase", &O::max_time_in_phase, 0.1, 1e5, "s",
                  "the run fails if a phase lasts longer");
  return t;
}

const ConfigTable<C>& controller_keys() {
  static const auto t =
      ConfigTable<C>()
          .constant("type", "epipolar", "the epipolar controller")
          .section("goal", &C::goal, pose_keys(), "the pose at which the goal image is taken")
          .keys_of(&C::controller, servo_keys())
          .keys_of(&C::controller, last_metre_keys())
          .keys_of(&C::controller, guard_keys());
  return t;
}

}  // namespace

EpipolarConfig parse_epipolar_config(const Scenario& s) {
  EpipolarConfig c;
  c.measure.assumed = s.camera.intrinsics;
  perception_keys().read(s.perception_node, c);
  c.measure.two_view.fundamental.seed = static_cast<std::uint64_t>(s.run.seed);
  c.measure.two_view.homography.seed = static_cast<std::uint64_t>(s.run.seed) + 1;
  auto& k = c.controller;
  k.f_px = c.measure.assumed.fx;
  k.cx = c.measure.assumed.cx;
  k.max_v = s.safety.max_v;
  k.max_omega = s.safety.max_omega;
  k.min_matches = c.measure.min_matches;
  k.camera_offset_m = s.camera.mount.position.x();
  controller_keys().read(s.controller_node, c);
  return c;
}

std::unique_ptr<control::EpipolarController> make_epipolar_controller(const Scenario& s) {
  return std::make_unique<control::EpipolarController>(system_config<EpipolarConfig>(s).controller);
}

SystemParts make_epipolar_image_parts(const Scenario& s, const cv::Mat& goal_image,
                                      const vision::MatchOutliers& outliers) {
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
  po.measure.outliers = outliers;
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
  // The paper's homing accuracy: the last metre ends within 10 cm (docs/epipolar-servoing.md).
  info.success.position_m = 0.10;
  info.description =
      "teach-by-showing homing on the epipoles (Nonholonomic epipolar visual "
      "servoing)";
  info.docs = "docs/epipolar-servoing.md";
  info.parse = [](const Scenario& s) { return std::any(parse_epipolar_config(s)); };
  info.schema = [] {
    static const EpipolarConfig defaults;
    return nlohmann::ordered_json{{"perception", perception_keys().schema(defaults)},
                                  {"controller", controller_keys().schema(defaults)}};
  };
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
    parts_ = make_epipolar_image_parts(s, goal_image_, platform_.match_outliers());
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
    po.measure.outliers = platform_.match_outliers();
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
  const std::vector<SuccessCheck> checks = servo_checks(scenario_, run, final_pose, goal);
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
