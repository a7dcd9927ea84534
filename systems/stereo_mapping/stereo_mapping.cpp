#include "systems/stereo_mapping/stereo_mapping.hpp"

#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/mapping/stereo_perception.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/runtime/run_log.hpp"
#include "visnav/sim/outdoor_truth.hpp"

namespace visnav::systems {

namespace {

using C = StereoMappingConfig;
constexpr int kIntMax = std::numeric_limits<int>::max();

// `cell_m`: the local grid keeps its extent (10 m ahead, 5 m each side) and the global map its
// extent (80 m x 60 m) at the new cell size. As before, both grids are rescaled to the local
// grid's cell whenever the perception section is given, with or without `cell_m`.
void read_cell(const ConfigNode& p, const std::string& key, C& c) {
  auto& m = c.mapping;
  const double cell = p.number(key, m.local_grid.geometry.resolution_m, 0.02, 2);
  auto rescale = [cell](mapping::GridGeometry& g) {
    const double w = g.cols * g.resolution_m, h = g.rows * g.resolution_m;
    g.resolution_m = cell;
    g.cols = static_cast<int>(std::round(w / cell));
    g.rows = static_cast<int>(std::round(h / cell));
  };
  rescale(m.local_grid.geometry);
  rescale(m.fusion.geometry);
}

// `turn_in_place_deg` as it was read: through degrees even when absent (deg2rad(rad2deg(x)) is
// not always x, e.g. the default 1.2; keeping that round trip keeps the runs bit-identical).
void read_turn_in_place(const ConfigNode& n, const std::string& key,
                        control::WaypointFollower::Options& f) {
  f.turn_in_place_rad =
      geometry::deg2rad(n.number(key, geometry::rad2deg(f.turn_in_place_rad), 1, 180));
}

// `waypoints`: only with `route: waypoints`, and then required.
void read_waypoints(const ConfigNode& n, const std::string& key, C& c) {
  require(c.route == "waypoints" || !n.has(key), "{}: 'waypoints' needs 'route: waypoints'",
          n.where(key));
  if (c.route != "waypoints") return;
  require(n.has(key), "{}: 'route: waypoints' needs a 'waypoints' list", n.where());
  c.waypoints = parse_waypoints(n.child(key));
}

const ConfigTable<control::WaypointFollower::Options>& follower_keys() {
  using F = control::WaypointFollower::Options;
  static const nlohmann::ordered_json turn_schema = {
      {"type", "number"}, {"minimum", 1.0}, {"maximum", 180.0}};
  static const auto t =
      ConfigTable<F>()
          .number("lookahead_m", &F::lookahead_m, 0.05, 100, "m",
                  "pure pursuit: distance of the aimed-at point along the route")
          .number("max_v", &F::max_v, 0.01, 10, "m/s", "top forward speed")
          .default_from("safety.max_v")
          .number("max_omega", &F::max_omega, 0.01, 20, "rad/s", "turn rate limit")
          .default_from("safety.max_omega")
          .number("approach_gain", &F::approach_gain, 0.01, 100, "1/s",
                  "speed per metre to the last waypoint (slows down at the end)")
          .custom("turn_in_place_deg", turn_schema, "deg",
                  "a waypoint further off the heading than this: turn on the spot first",
                  read_turn_in_place,
                  [](const F& f) { return config_default(geometry::rad2deg(f.turn_in_place_rad)); })
          .number("goal_tolerance_m", &F::goal_tolerance_m, 0.01, 100, "m",
                  "converged within this distance of the last waypoint");
  return t;
}

const ConfigTable<C>& controller_keys() {
  static const auto t =
      ConfigTable<C>()
          .constant("type", "waypoints", "a pure-pursuit route follower on wheel odometry")
          .choice("route", &C::route, {"corridor", "waypoints"},
                  "corridor: along the scene's corridor from the start; waypoints: the list")
          .number("length_m", &C::length_m, 1, 1e4, "m",
                  "corridor route: length ahead of the start")
          .number("spacing_m", &C::spacing_m, 0.05, 100, "m", "corridor route: waypoint spacing")
          .custom("waypoints", waypoints_schema(), "m",
                  "with route waypoints: the [x, y] waypoints in the world (at least two)",
                  read_waypoints)
          .keys_of(&C::follower, follower_keys());
  return t;
}

void parse_controller(const Scenario& s, StereoMappingConfig& c) {
  auto& f = c.follower;
  f.max_v = s.safety.max_v;
  f.max_omega = s.safety.max_omega;
  controller_keys().read(s.controller_node, c);
  if (c.route == "corridor") {
    // From the start along the corridor's centre line, x increasing.
    sim::OutdoorScene corridor;  // corridor_y needs only the options, not the meshes
    corridor.options = s.world.outdoor;
    c.waypoints.clear();
    const int n_points = static_cast<int>(std::ceil(c.length_m / c.spacing_m));
    for (int i = 0; i <= n_points; ++i) {
      const double x = s.start.x + std::min(c.length_m, i * c.spacing_m);
      c.waypoints.emplace_back(x, corridor.corridor_y(x));
    }
  }
  f.validate();
}

/// The schema's defaults: a config as parsed without sections (the rest says default_from).
const StereoMappingConfig& schema_defaults() {
  static const StereoMappingConfig c;
  return c;
}

}  // namespace

const ConfigTable<StereoMappingConfig>& stereo_perception_keys() {
  static const nlohmann::ordered_json cell_schema = {
      {"type", "number"}, {"minimum", 0.02}, {"maximum", 2.0}};
  static const auto t =
      ConfigTable<C>()
          .number(
              "baseline_m", [](C& c) -> double& { return c.mapping.geometry.baseline_m; }, 0.01, 10,
              "m", "distance between the left and right cameras")
          .integer(
              "max_disparity", [](C& c) -> int& { return c.mapping.disparity.max_disparity; }, 16,
              512, "px", "disparities searched (block matching and visual odometry)")
          .integer(
              "block_size", [](C& c) -> int& { return c.mapping.disparity.block_size; }, 1, 31,
              "px", "side of the matched block (odd)")
          .number(
              "min_texture", [](C& c) -> double& { return c.mapping.disparity.min_texture; }, 0,
              255, "grey levels",
              "no disparity where the mean horizontal gradient is below this (0: off)")
          .number(
              "max_depth_m", [](C& c) -> double& { return c.mapping.cloud.max_depth_m; }, 1, 1000,
              "m", "farther points are dropped from the cloud")
          .custom(
              "cell_m", cell_schema, "m",
              "cell side of the local grids and the global map (their extents stay)", read_cell,
              [](const C& c) { return config_default(c.mapping.local_grid.geometry.resolution_m); })
          .integer(
              "features_per_bucket",
              [](C& c) -> int& { return c.mapping.odometry.features_per_bucket; }, 1, 1000, "",
              "visual odometry: features kept per image bucket")
          .integer(
              "fast_threshold", [](C& c) -> int& { return c.mapping.odometry.fast_threshold; }, 1,
              255, "grey levels", "visual odometry: FAST corner threshold")
          .integer(
              "seed", [](C& c) -> std::uint64_t& { return c.mapping.seed; }, 0, kIntMax, "",
              "seed of the ground-plane RANSAC")
          .named("ground",
                 [](C& c) -> mapping::GroundProjection& { return c.mapping.ground_projection; },
                 {{"plane", mapping::GroundProjection::kFittedPlane},
                  {"xz", mapping::GroundProjection::kCameraXZ}},
                 "local map onto the RANSAC ground plane of each frame (ours) or the camera's XZ "
                 "plane at its mounted height and pitch (the paper's)")
          .flag(
              "refuse_degraded",
              [](C& c) -> bool& { return c.mapping.refuse_degraded; },
              "refuse a pair much blurrier or noisier than the last ones (variance of the "
              "Laplacian against their median; ours, the paper: no such check)")
          .flag(
              "column_check", [](C& c) -> bool& { return c.mapping.local_grid.column_check; },
              "drop obstacle pixels that disagree with their image column (ours; the paper: "
              "no such filter)")
          .named("subpixel", [](C& c) -> vision::Subpixel& { return c.mapping.disparity.subpixel; },
                 {{"sgbm", vision::Subpixel::kSgbm},
                  {"parabola_ssd", vision::Subpixel::kParabolaSsd},
                  {"equiangular_sad", vision::Subpixel::kEquiangularSad}},
                 "disparity fraction: SGBM's own fit on its aggregated cost, or a re-fit on the "
                 "images (SSD and a parabola, SAD and equiangular lines)")
          .named("disparity_cost",
                 [](C& c) -> vision::DisparityCost& { return c.mapping.disparity.cost; },
                 {{"sgbm", vision::DisparityCost::kSgbm},
                  {"mi", vision::DisparityCost::kMutualInformation}},
                 "disparity matcher: OpenCV's SGBM with its Birchfield-Tomasi block cost (ours) or "
                 "our SGM with the hierarchical mutual-information pixel cost (the paper's, "
                 "Hirschmueller 2008; vision/sgm_mi.hpp)")
          .named("odometry",
                 [](C& c) -> vision::MotionEstimator& { return c.mapping.odometry.estimator; },
                 {{"reprojection", vision::MotionEstimator::kReprojection},
                  {"trifocal", vision::MotionEstimator::kTrifocalIspkf}},
                 "visual odometry's motion estimate: Gauss-Newton on the stereo reprojection "
                 "error (ours) or the trifocal-tensor transfer with an iterated sigma-point "
                 "Kalman filter and RANSAC (the paper's, Kitt 2010; vision/trifocal.hpp)");
  return t;
}

StereoMappingConfig parse_stereo_mapping_config(const Scenario& s) {
  StereoMappingConfig c = parse_stereo_perception_config(s);
  parse_controller(s, c);
  return c;
}

StereoMappingConfig parse_stereo_perception_config(const Scenario& s) {
  StereoMappingConfig c;
  stereo_perception_keys().read(s.perception_node, c);
  finish_stereo_perception_config(s, c);
  return c;
}

void finish_stereo_perception_config(const Scenario& s, StereoMappingConfig& c) {
  require(s.world.type == "outdoor", "{}: system {} needs 'world.type: outdoor'", s.source,
          s.system);
  const camera::Intrinsics& K = s.camera.intrinsics;
  require(K.fx == K.fy, "{}: stereo-mapping needs square pixels (fx = fy), got {} and {}", s.source,
          K.fx, K.fy);
  // The baseline was read into it; the rest of the rig is the camera's.
  c.mapping.geometry.focal_px = K.fx;
  c.mapping.geometry.cu = K.cx;
  c.mapping.geometry.cv = K.cy;
  c.mapping.odometry.max_disparity = c.mapping.disparity.max_disparity;
  // The XZ projection's plane: the ground under the mount (its height and pitch on level ground).
  c.mapping.mount_height_m = s.camera.mount.position.z();
  c.mapping.mount_pitch_rad = s.camera.mount.pitch;
  c.mapping.validate();
}

SystemInfo stereo_mapping_system() {
  SystemInfo info;
  info.name = "stereo-mapping";
  info.description =
      "stereo visual odometry, ground plane, local grids and the global map "
      "(Stereo-Based Visual Navigation ... Unknown Environments, section 3)";
  info.docs = "docs/stereo-navigation.md";
  info.parse = [](const Scenario& s) { return std::any(parse_stereo_mapping_config(s)); };
  info.schema = [] {
    return nlohmann::ordered_json{
        {"perception", stereo_perception_keys().schema(schema_defaults())},
        {"controller", controller_keys().schema(schema_defaults())}};
  };
  info.simulate = [](const Scenario& s) { return std::make_unique<StereoMappingPipeline>(s); };
  return info;
}

StereoMappingPipeline::StereoMappingPipeline(const Scenario& s)
    : StereoMappingPipeline(s, system_config<StereoMappingConfig>(s)) {}

StereoMappingPipeline::StereoMappingPipeline(const Scenario& s, StereoMappingConfig config)
    : scenario_(s),
      config_(std::move(config)),
      scene_(sim::make_outdoor_scene(s.world.outdoor)),
      camera_(s.camera.intrinsics, s.camera.distortion),
      rng_(static_cast<std::uint64_t>(s.run.seed)),
      platform_(s, rng_.split()),
      seen_(scene_) {
  require(s.camera.distortion.is_zero(),
          "{}: stereo-mapping renders a rectified pair: camera.distortion must be zero", s.source);
  sim::RenderOptions ro = render_options(s.camera);
  ro.sun = s.world.outdoor.sun;
  auto true_left = [this] {
    record_seen();  // the previous frame, whose depth is complete now
    true_cameras_.push_back(world_T_camera(platform_.robot().true_pose()));
    return true_cameras_.back();
  };
  camera_source_ = std::make_unique<sim::SimulatedStereoCamera>(
      scene_.world, sim::Renderer(camera_, ro), true_left, [this] { return platform_.time(); },
      config_.mapping.geometry.baseline_m, true, rng_.split());
  config_.mapping.odometry.outliers = platform_.match_outliers();  // its frame-to-frame matches
  mapper_ = std::make_unique<mapping::StereoMapper>(config_.mapping);
  perception_ = std::make_unique<mapping::StereoMappingPerception>(*mapper_);
  if (!config_.waypoints.empty()) {
    controller_ = std::make_unique<control::WaypointFollower>(config_.waypoints, config_.follower);
  }
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

Eigen::Isometry3d StereoMappingPipeline::world_T_camera(const geometry::Pose2& robot) const {
  // camera_pose_on_ground with zero height and pitch is world_T_base * body_R_optical.
  const Eigen::Isometry3d world_T_base =
      sim::camera_pose_on_ground(scene_, robot.x, robot.y, robot.theta, 0.0, 0.0) *
      Eigen::Isometry3d(geometry::body_R_optical().transpose());
  return world_T_base * platform_.robot_T_camera();
}

geometry::Pose2 StereoMappingPipeline::goal_pose() const {
  const auto& w = config_.waypoints;
  if (w.size() < 2) return scenario_.start;
  const Eigen::Vector2d d = w.back() - w[w.size() - 2];
  return {w.back().x(), w.back().y(), std::atan2(d.y(), d.x())};
}

void StereoMappingPipeline::record_seen() const {
  if (seen_frames_ == true_cameras_.size() || camera_source_->left_depth().empty()) return;
  seen_.add(camera_source_->left_depth(), camera_.intrinsics(), true_cameras_.back(),
            config_.mapping.local_grid.geometry);
  seen_frames_ = true_cameras_.size();
}

Loop StereoMappingPipeline::loop() {
  return platform_.loop(camera_source_.get(), perception_.get(), controller_.get(), safety_.get());
}

bool StereoMappingPipeline::truth(std::vector<Eigen::Isometry3d>& true_cameras,
                                  Eigen::Isometry3d& world_T_map) const {
  const auto& frames = mapper_->trajectory_frames();
  if (frames.empty()) return false;
  true_cameras.clear();
  for (const auto k : frames) true_cameras.push_back(true_cameras_.at(static_cast<std::size_t>(k)));
  world_T_map = true_cameras.front() * mapper_->trajectory().front().inverse();
  return true;
}

nlohmann::json StereoMappingPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const geometry::Pose2 final_pose = platform_.robot().true_pose();
  const geometry::Pose2 goal = goal_pose();
  nlohmann::json m = common_metrics(scenario_, run, log, final_pose, goal,
                                    std::numeric_limits<double>::quiet_NaN(), {});
  nlohmann::json st;
  st["resolution"] = fmt::format("{}x{}", camera_.intrinsics().width, camera_.intrinsics().height);
  st["frames"] = true_cameras_.size();
  st["mapped_frames"] = mapper_->trajectory().size();
  st["vo_failures"] = mapper_->odometry_failures();
  st["stale_frames"] = mapper_->stale_frames();
  st["degraded_frames"] = mapper_->degraded_frames();
  st["map_updates"] = mapper_->map().updates();
  // Wheel odometry's final error, for comparison with the visual odometry's.
  const double length = path_length(log);
  if (!log.truth.empty()) {
    const double e = geometry::position_distance(log.odometry.back(), log.truth.back());
    st["wheel_odometry"] = {{"final_error_m", e},
                            {"drift_percent", length > 0 ? 100.0 * e / length : 0.0}};
  }
  std::vector<Eigen::Isometry3d> true_cameras;
  Eigen::Isometry3d world_T_map;
  if (truth(true_cameras, world_T_map)) {
    const mapping::DriftResult d = mapping::evaluate_drift(mapper_->trajectory(), true_cameras);
    st["drift"] = {{"path_length_m", d.path_length_m},
                   {"final_error_m", d.final_error_m},
                   {"drift_percent", d.drift_percent},
                   {"max_error_m", d.max_error_m},
                   {"heading_error_deg", d.final_heading_error_deg},
                   {"rotation_error_deg", d.final_rotation_error_deg}};
    int nees_frames = 0;
    const double nees = mapping::trajectory_nees_mean(
        mapper_->trajectory(), mapper_->trajectory_covariances(), true_cameras, &nees_frames);
    // 3 for a consistent covariance (frames of one run are correlated: no chi2 interval here;
    // the sim tests check it over independent runs).
    st["vo"] = {{"nees_mean", nees}, {"nees_frames", nees_frames}, {"nees_expected", 3.0}};
    const mapping::Grid map = mapper_->classified_map();
    const mapping::Grid truth_grid = sim::outdoor_truth_grid(scene_, map.geometry, world_T_map,
                                                             true_cameras, camera_.intrinsics());
    const mapping::MapQuality q = mapping::compare_maps(map, truth_grid);
    st["map"] = {{"occupied_iou", q.occupied_iou},
                 {"free_iou", q.free_iou},
                 {"unknown_iou", q.unknown_iou},
                 {"occupied_precision", q.occupied_precision},
                 {"occupied_recall", q.occupied_recall},
                 {"occupied_cells", map.count(mapping::kOccupied)},
                 {"free_cells", map.count(mapping::kFree)},
                 {"resolution_m", map.geometry.resolution_m}};
    // The same map judged only on the cells its cameras could see (occlusion included, as the
    // local grid's truth): the footprint truth above also counts obstacles' backs and insides.
    record_seen();
    const mapping::Grid seen_truth = sim::seen_truth_grid(scene_, map.geometry, world_T_map, seen_);
    const mapping::MapQuality v =
        mapping::compare_maps(map, seen_truth, seen_truth.cells != mapping::kUnknown);
    const int footprint = truth_grid.count(mapping::kOccupied);
    st["map_seen"] = {{"occupied_iou", v.occupied_iou},
                      {"free_iou", v.free_iou},
                      {"occupied_precision", v.occupied_precision},
                      {"occupied_recall", v.occupied_recall},
                      {"seen_cells", v.cells},
                      {"seen_occupied_cells", seen_truth.count(mapping::kOccupied)},
                      {"footprint_occupied_cells", footprint},
                      {"views", seen_.views()}};
  }
  // Per-stage medians over the steps (from the perception's log copy).
  nlohmann::json stages = nlohmann::json::object();
  for (const char* name :
       {"odometry_ms", "disparity_ms", "cloud_ms", "ground_ms", "local_grid_ms", "fusion_ms"}) {
    std::vector<double> v;
    for (const auto& d : log.diagnostics) {
      const auto it = d.find(name);
      if (it != d.end()) v.push_back(it->second);
    }
    stages[name] = median(v);
  }
  st["stage_ms_median"] = stages;
  // Success on the truth: the map against the true map, the visual odometry against the true
  // trajectory (NaN, a failure, when the truth could not be aligned).
  auto measured = [&](const char* section, const char* key) {
    return st.contains(section) ? st[section][key].get<double>()
                                : std::numeric_limits<double>::quiet_NaN();
  };
  judge_success(m, {converged(run),
                    at_least("occupied_iou", measured("map", "occupied_iou"),
                             scenario_.success.min_occupied_iou),
                    at_most("drift_percent", measured("drift", "drift_percent"),
                            scenario_.success.max_drift_percent)});
  m["stereo"] = st;
  return m;
}

std::vector<std::pair<std::string, std::string>> StereoMappingPipeline::extra_plots(
    const RunLog& log) const {
  std::vector<std::pair<std::string, std::string>> plots;
  std::vector<Eigen::Isometry3d> true_cameras;
  Eigen::Isometry3d world_T_map;
  if (!truth(true_cameras, world_T_map)) return plots;
  // Paths of the robot base: truth and wheel odometry from the log; visual odometry as the
  // camera poses in the world, moved back to the base by the mount.
  const Eigen::Isometry3d camera_T_robot = platform_.robot_T_camera().inverse();
  io::NamedPath truth_path{"true", {}, {}, "#2ca02c", false};
  io::NamedPath odo_path{"wheel odometry", {}, {}, "#ff7f0e", true};
  io::NamedPath vo_path{"visual odometry", {}, {}, "#1f77b4", false};
  for (std::size_t i = 0; i < log.size(); ++i) {
    truth_path.xs.push_back(log.truth[i].x);
    truth_path.ys.push_back(log.truth[i].y);
    odo_path.xs.push_back(log.odometry[i].x);
    odo_path.ys.push_back(log.odometry[i].y);
  }
  for (const auto& T : mapper_->trajectory()) {
    const Eigen::Vector3d p = (world_T_map * T * camera_T_robot).translation();
    vo_path.xs.push_back(p.x());
    vo_path.ys.push_back(p.y());
  }
  io::TopViewOptions to;
  to.title = "Global map (occupied cells) with the true, visual and wheel odometry paths";
  to.width = 900;
  io::SvgPlot map_plot = io::top_view_plot({truth_path, odo_path, vo_path}, {}, to);
  // Occupied cells of the global map in the world, as small squares (scaled to about one cell).
  const mapping::Grid map = mapper_->classified_map();
  io::MarkerSeries occupied{"occupied (map)", {},  {},  io::MarkerShape::kSquare,
                            "#222222",        1.0, true};
  io::MarkerSeries truth_cells{"obstacle (truth)", {},  {},  io::MarkerShape::kSquare,
                               "#f4a3a3",          1.0, true};
  double x_lo = 1e9, x_hi = -1e9;
  for (double x : truth_path.xs) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  const mapping::Grid truth_grid = sim::outdoor_truth_grid(scene_, map.geometry, world_T_map,
                                                           true_cameras, camera_.intrinsics());
  for (int r = 0; r < map.cells.rows; ++r)
    for (int c = 0; c < map.cells.cols; ++c) {
      const bool est = map.cells.at<std::uint8_t>(r, c) == mapping::kOccupied;
      const bool tru = truth_grid.cells.at<std::uint8_t>(r, c) == mapping::kOccupied;
      if (!est && !tru) continue;
      const Eigen::Vector2d cc = map.geometry.cell_centre(r, c);
      const Eigen::Vector3d w = world_T_map * Eigen::Vector3d(cc.x(), cc.y(), 0.0);
      auto& series = est ? occupied : truth_cells;
      series.xs.push_back(w.x());
      series.ys.push_back(w.y());
      if (tru && est) {  // both: also the truth underneath
        truth_cells.xs.push_back(w.x());
        truth_cells.ys.push_back(w.y());
      }
    }
  const double span = std::max(10.0, x_hi - x_lo + 20.0);  // the seen map reaches ~10 m ahead
  const double px_per_cell = 0.8 * to.width / span * map.geometry.resolution_m;
  occupied.size = truth_cells.size = std::max(0.6, 0.5 * px_per_cell);
  map_plot.add_markers(truth_cells);
  map_plot.add_markers(occupied);
  plots.emplace_back("stereo_map", map_plot.to_svg());

  // Drift against distance: the visual odometry (camera poses) and wheel odometry (base poses).
  const mapping::DriftResult d = mapping::evaluate_drift(mapper_->trajectory(), true_cameras);
  io::SvgPlot::Options po;
  po.title = "Odometry drift against distance travelled";
  po.x_label = "distance [m]";
  po.y_label = "position error [m]";
  io::SvgPlot drift(po);
  drift.add_line("visual odometry", d.distance_m, d.error_m, "#1f77b4");
  std::vector<double> dist, err;
  double s = 0.0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (i > 0) s += geometry::position_distance(log.truth[i], log.truth[i - 1]);
    dist.push_back(s);
    err.push_back(geometry::position_distance(log.odometry[i], log.truth[i]));
  }
  drift.add_line("wheel odometry", dist, err, "#ff7f0e", true);
  plots.emplace_back("drift", drift.to_svg());
  return plots;
}

}  // namespace visnav::systems
