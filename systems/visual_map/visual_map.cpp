#include "systems/visual_map/visual_map.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/simulated_robot.hpp"

namespace visnav::systems {

namespace {

using geometry::deg2rad;
using geometry::Pose2;
using geometry::rad2deg;
using C = VisualMapConfig;

// `grid: [cols, rows, max_per_cell]`, read as before: [0, 0, 0] (no bucketing) when absent.
void read_grid(const ConfigNode& p, const std::string& key, C& c) {
  auto& f = c.build.features;
  const auto grid = p.numbers(key, {0, 0, 0}, 3);
  for (double g : grid)
    require(g >= 0 && g <= 1000 && g == std::floor(g), "{}: grid values must be integers 0..1000",
            p.where(key));
  f.grid_cols = static_cast<int>(grid[0]);
  f.grid_rows = static_cast<int>(grid[1]);
  f.max_per_cell = static_cast<int>(grid[2]);
}

// `ratio`: the ratio test of the map's matching and of the localisation alike.
void read_ratio(const ConfigNode& p, const std::string& key, C& c) {
  const double ratio = p.number(key, c.build.match.matching.ratio, 0, 1);
  c.build.match.matching.ratio = ratio;
  c.navigation.localise.matching.ratio = ratio;
}

// Map building: features, matching, node creation.
const ConfigTable<C>& build_keys() {
  static const nlohmann::ordered_json grid_schema = {
      {"type", "array"},
      {"items", {{"type", "integer"}, {"minimum", 0}, {"maximum", 1000}}},
      {"minItems", 3},
      {"maxItems", 3}};
  static const nlohmann::ordered_json ratio_schema = {
      {"type", "number"}, {"minimum", 0.0}, {"maximum", 1.0}};
  static const auto t =
      ConfigTable<C>()
          .integer(
              "max_features", [](C& c) -> int& { return c.build.features.max_features; }, 50,
              100000, "", "SIFT features kept per image (strongest)")
          .number(
              "contrast_threshold",
              [](C& c) -> double& { return c.build.features.sift_contrast_threshold; }, 0, 1, "",
              "SIFT contrast threshold (lower: more features in low contrast)")
          .custom(
              "grid", grid_schema, "",
              "bucketing [cols, rows, max_per_cell]: at most max_per_cell per cell (0: off)",
              read_grid,
              [](const C& c) {
                const auto& f = c.build.features;
                return nlohmann::ordered_json::array({f.grid_cols, f.grid_rows, f.max_per_cell});
              })
          .custom("ratio", ratio_schema, "",
                  "Lowe ratio test of the matching (map edges, retrieval and localisation)",
                  read_ratio,
                  [](const C& c) { return config_default(c.build.match.matching.ratio); })
          .number(
              "overlap_threshold", [](C& c) -> double& { return c.build.overlap_threshold; }, 0.01,
              0.99, "", "a new node when the shared features fall below this fraction")
          .integer(
              "edge_min_inliers", [](C& c) -> int& { return c.build.edge_min_inliers; }, 8, 100000,
              "", "two nodes are linked with at least this many inliers")
          .number(
              "min_baseline_m", [](C& c) -> double& { return c.build.min_baseline_m; }, 0.01, 100,
              "m", "no new node closer than this to the last one");
  return t;
}

// Navigation on the map: retrieval, localisation, advancing node to node.
const ConfigTable<mapping::MapNavigationOptions>& navigation_keys() {
  using N = mapping::MapNavigationOptions;
  static const auto t =
      ConfigTable<N>()
          .integer("retrieval_min_inliers", &N::retrieval_min_inliers, 8, 100000, "",
                   "the start node is recognised with at least this many inliers")
          .integer(
              "localise_min_inliers", [](N& n) -> int& { return n.localise.min_inliers; }, 6,
              100000, "", "a PnP fix needs at least this many inliers")
          .integer("advance_min_inliers", &N::advance_min_inliers, 6, 100000, "",
                   "the target moves on when the next node localises with this many inliers")
          .number(
              "reprojection_px", [](N& n) -> double& { return n.localise.reprojection_px; }, 0.1,
              100, "px", "PnP inlier threshold")
          .flag(
              "triangulated_only", [](N& n) -> bool& { return n.localise.triangulated_only; },
              "PnP matches only the node's triangulated features")
          .flag("fallback_nodes", &N::fallback_nodes,
                "when the target and the node just left do not localise, try the other nodes")
          .flag("pool_nodes", &N::pool_nodes,
                "before the first fix, when no recognised node localises alone: one PnP over "
                "the pairs of all recognised nodes")
          .flag("skip_start_behind", &N::skip_start_behind,
                "at the first fix, a start node behind or beside the robot (> 90 deg off its "
                "heading) is skipped: the route starts at the next node");
  return t;
}

const ConfigTable<C>& perception_keys() {
  static const auto t =
      ConfigTable<C>()
          .text("map", &C::map_file, "map file (map.yml of a run) to load instead of exploring")
          .keys_of(std::identity(), build_keys())
          .keys_of(&C::navigation, navigation_keys());
  return t;
}

// `waypoints`: the exploration route, replaced when given.
void read_route(const ConfigNode& e, const std::string& key, C& c) {
  if (e.has(key)) c.route = parse_waypoints(e.child(key));
}

const ConfigTable<C>& explore_keys() {
  static const auto t =
      ConfigTable<C>()
          .section("start", &C::explore_start, pose_keys(), "the exploration's start pose (world)")
          .custom("waypoints", waypoints_schema(), "m",
                  "the exploration route: [x, y] waypoints in the world (at least two)", read_route)
          .number("dt", &C::explore_dt, 0.01, 10, "s", "frame period of the exploration")
          .number("max_time", &C::explore_max_time, 1, 1e5, "s", "the exploration stops after this")
          .flag("once_per_sweep", &C::explore_once_per_sweep,
                "a sweep explores once (the scenario's seed) and every start drives in that map; "
                "false: each start explores its own")
          .number(
              "lookahead_m", [](C& c) -> double& { return c.follower.lookahead_m; }, 0.05, 100, "m",
              "pure pursuit of the route: lookahead distance")
          .number(
              "max_v", [](C& c) -> double& { return c.follower.max_v; }, 0.01, 10, "m/s",
              "forward speed of the exploration")
          .default_from("min(0.3, safety.max_v)");
  return t;
}

// The PBVS law driving node to node.
const ConfigTable<control::PbvsFovController::Options>& law_keys() {
  using L = control::PbvsFovController::Options;
  static const auto t =
      ConfigTable<L>()
          .number("lambda", &L::lambda, 1e-3, 100, "", "gain of the PBVS law")
          .number("dead_zone_m", &L::dead_zone_m, 1e-3, 10, "m",
                  "no forward motion within this of the target (turn to its heading)")
          .degrees("heading_tolerance_deg", &L::heading_tolerance_rad, 1e-3, 90,
                   "converged within this of the target's heading")
          .number("max_v", &L::max_v, 1e-3, 10, "m/s", "forward speed limit of the law")
          .default_from("safety.max_v")
          .number("max_omega", &L::max_omega, 1e-3, 20, "rad/s", "turn rate limit of the law")
          .default_from("safety.max_omega");
  return t;
}

const ConfigTable<C>& controller_keys() {
  static const auto t =
      ConfigTable<C>()
          .constant("type", "visual-map", "PBVS node to node along the map's node path")
          .integer(
              "goal_node", [](C& c) -> int& { return c.navigation.goal_node; }, 0, 100000, "",
              "the map node to park at")
          .section("explore", std::identity(), explore_keys(),
                   "the exploration run that builds the map (without perception.map)")
          .keys_of(&C::law, law_keys())
          .number(
              "reach_m", [](C& c) -> double& { return c.navigation.reach_m; }, 0.01, 100, "m",
              "an intermediate node is reached within this")
          .number("fix_gain", &C::fix_gain, 0.01, 1, "",
                  "blend of a PnP fix into the odometry pose (1: take the fix)");
  return t;
}

// The config before the sections are read (and the schema's defaults): SIFT, 800 features.
VisualMapConfig base_config() {
  VisualMapConfig c;
  c.build.features.type = vision::FeatureType::kSift;
  c.build.features.max_features = 800;
  return c;
}

std::vector<double> xs_of(const std::vector<Pose2>& poses) {
  std::vector<double> v;
  for (const auto& p : poses) v.push_back(p.x);
  return v;
}
std::vector<double> ys_of(const std::vector<Pose2>& poses) {
  std::vector<double> v;
  for (const auto& p : poses) v.push_back(p.y);
  return v;
}

}  // namespace

VisualMapConfig parse_visual_map_config(const Scenario& s) {
  VisualMapConfig c = base_config();
  c.law.max_v = s.safety.max_v;
  c.law.max_omega = s.safety.max_omega;
  c.follower.max_v = std::min(0.3, s.safety.max_v);
  c.follower.max_omega = s.safety.max_omega;
  perception_keys().read(s.perception_node, c);
  controller_keys().read(s.controller_node, c);
  c.navigation.features = c.build.features;
  c.navigation.retrieval = c.build.match;
  c.law.switching = true;
  c.law.validate();
  c.follower.validate();
  require(!c.map_file.empty() || c.route.size() >= 2,
          "scenario '{}': a visual-map scenario needs a map (perception.map) or an exploration "
          "route (controller.explore.waypoints)",
          s.name);
  return c;
}

SystemInfo visual_map_system() {
  SystemInfo info;
  info.name = "visual-map";
  info.description =
      "hybrid visual map: exploration, SIFT retrieval of a kidnapped start, "
      "node path and PBVS node to node (from PBVS Towards IBVS, 1.3.4)";
  info.docs = "docs/visual-map.md";
  info.parse = [](const Scenario& s) { return std::any(parse_visual_map_config(s)); };
  info.schema = [] {
    static const VisualMapConfig defaults = base_config();
    return nlohmann::ordered_json{{"perception", perception_keys().schema(defaults)},
                                  {"controller", controller_keys().schema(defaults)}};
  };
  info.simulate = [](const Scenario& s) { return std::make_unique<VisualMapPipeline>(s); };
  info.share = [](const Scenario& s, const std::string& dir) -> std::vector<std::string> {
    const VisualMapConfig& c = system_config<VisualMapConfig>(s);
    if (!c.map_file.empty() || !c.explore_once_per_sweep) return {};
    const VisualMapPipeline explored(s);  // the exploration runs in the constructor
    const std::string path = (std::filesystem::path(dir) / "map.yml").string();
    mapping::save_visual_map(explored.map(), path);
    return {"perception.map=" + path};
  };
  return info;
}

VisualMapPipeline::VisualMapPipeline(const Scenario& scenario)
    : SimulatedPipeline(scenario), config_(system_config<VisualMapConfig>(scenario_)) {
  const Scenario& s = scenario_;
  sim::Renderer renderer(camera_, render_options(s.camera));
  Rng explore_rng = rng_.split();
  mapping::VisualMap map;
  if (config_.map_file.empty()) {
    map = explore(renderer, std::move(explore_rng));
  } else {
    map = mapping::load_visual_map(config_.map_file);
    mapping::check_map_camera(map, s.camera.intrinsics, config_.map_file);
    const auto& first = map.nodes.front();
    world_known_ = first.true_pose.has_value();
    if (world_known_) world_T_map_ = *first.true_pose * first.pose.inverse();
  }
  require(config_.navigation.goal_node < static_cast<int>(map.nodes.size()),
          "scenario '{}': controller.goal_node {} but the map has {} nodes (0..{})", s.name,
          config_.navigation.goal_node, map.nodes.size(), map.nodes.size() - 1);
  const mapping::MapNode& goal = map.nodes[config_.navigation.goal_node];
  goal_world_ = goal.true_pose ? *goal.true_pose : to_world(goal.pose);
  goal_image_ = goal.image;
  if (goal_image_.empty())
    renderer.render(world_, platform_.world_T_camera(goal_world_), goal_image_, nullptr);
  // Injected outlier matches reach the run's retrieval and PnP, not the exploration's map.
  config_.navigation.retrieval.outliers = config_.navigation.localise.outliers =
      platform_.match_outliers();
  perception_ = std::make_unique<mapping::VisualMapPerception>(std::move(map), config_.navigation);
  controller_ = std::make_unique<control::NodeServoController>(config_.law);
  sim_camera_ = std::make_unique<sim::SimulatedCamera>(
      world_, renderer, [this] { return platform_.true_world_T_camera(); },
      [this] { return platform_.time(); }, s.camera.latency_frames, rng_.split());
  safety_ = std::make_unique<robot::SafetyFilter>(s.safety);
}

mapping::VisualMap VisualMapPipeline::explore(sim::Renderer& renderer, Rng rng) {
  const Scenario& s = scenario_;
  sim::SimulatedRobot robot(s.drive, config_.explore_start, s.odometry, rng.split());
  control::WaypointFollower follower(config_.route, config_.follower);
  mapping::VisualMapBuilder builder(s.camera.intrinsics, platform_.robot_T_camera(), config_.build);
  Rng noise = rng.split();
  cv::Mat image;
  double t = 0.0;
  for (; t <= config_.explore_max_time; t += config_.explore_dt) {
    const Pose2 truth = robot.true_pose();
    renderer.render(world_, platform_.world_T_camera(truth), image, &noise);
    builder.add_frame(image, robot.odometry(), truth);
    explore_path_.push_back(truth);
    const estimation::Estimate e{robot.odometry(), Eigen::Matrix3d::Zero(), true};
    const control::ControlOutput out = follower.step(vision::Observation{}, e, t);
    if (out.status == control::Status::kConverged) break;
    robot.command(out.twist);
    robot.step(config_.explore_dt);
  }
  explore_time_ = t;
  // The odometry frame is the world's (the robot's odometry starts at its true start), so the
  // map frame sits at the first frame's odometry pose.
  world_T_map_ = builder.odometry_T_map();
  world_known_ = true;
  mapping::VisualMap map = builder.finish();
  ekf_points_ = builder.ekf_points();
  require(map.nodes.size() >= 2,
          "scenario '{}': the exploration made {} map node(s); the route "
          "is too short or the scene has too few features",
          s.name, map.nodes.size());
  return map;
}

Pose2 VisualMapPipeline::to_world(const Pose2& map_pose) const {
  if (!world_known_) return map_pose;
  return world_T_map_ * map_pose;
}

Loop VisualMapPipeline::loop() {
  Loop loop =
      platform_.loop(sim_camera_.get(), perception_.get(), controller_.get(), safety_.get());
  loop.estimate = [this](const vision::Observation& o, const Pose2& odometry) {
    return estimate(o, odometry);
  };
  return loop;
}

estimation::Estimate VisualMapPipeline::estimate(const vision::Observation& obs,
                                                 const Pose2& odometry) {
  const auto* m = obs.payload_as<mapping::MapNavigationObservation>();
  if (m && m->target >= 0 && (target_log_.empty() || target_log_.back().second != m->target))
    target_log_.emplace_back(platform_.time(), m->target);
  return fixes_.update(odometry, m && m->localised ? std::optional<Pose2>(m->pose) : std::nullopt);
}

// The true 3-D point behind a key image's pixel: its ray from the node's true camera cast into
// the room's textured planes (the nearest hit), world frame; nullopt when it hits none.
std::optional<Eigen::Vector3d> true_point(const std::vector<PlaneConfig>& planes,
                                          const Eigen::Isometry3d& world_T_camera,
                                          const Eigen::Matrix3d& K, const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d o = world_T_camera.translation();
  const Eigen::Vector3d d = world_T_camera.linear() * (K.inverse() * pixel.homogeneous());
  std::optional<Eigen::Vector3d> best;
  double best_t = std::numeric_limits<double>::infinity();
  for (const PlaneConfig& p : planes) {
    const Eigen::Vector3d n(std::cos(p.yaw), std::sin(p.yaw), 0.0), u(-n.y(), n.x(), 0.0);
    const double dn = d.dot(n);
    if (std::abs(dn) < 1e-12) continue;
    const double t = (p.centre - o).dot(n) / dn;
    if (t <= 0 || t >= best_t) continue;
    const Eigen::Vector3d x = o + t * d, r = x - p.centre;
    if (std::abs(r.dot(u)) > 0.5 * p.width_m || std::abs(r.z()) > 0.5 * p.height_m) continue;
    best_t = t;
    best = x;
  }
  return best;
}

// The chapter's claim for its mapping (section 1.3.1: "EKF outperforms least squares"), on this
// exploration: each feature's error against the truth, the map's two-view triangulation and the
// landmark EKF (VisualMapBuilder::ekf_points), over the features that have both.
nlohmann::json VisualMapPipeline::landmark_errors(const mapping::VisualMap& vm) const {
  // In the world (the node poses' odometry drift included) and in the node's own camera frame
  // (each estimate from the node's map pose, the truth from its true pose: the estimators' own
  // error, the drift between a node and the frames it is triangulated with still in it).
  std::vector<double> ekf, dlt, ekf_local, dlt_local;
  int ekf_better = 0;
  const Eigen::Matrix3d K = vm.intrinsics.matrix();
  const Eigen::Isometry3d world_T_map = geometry::to_isometry(world_T_map_);
  for (std::size_t i = 0; i < vm.nodes.size() && i < ekf_points_.size(); ++i) {
    const mapping::MapNode& n = vm.nodes[i];
    if (!n.true_pose) continue;
    const Eigen::Isometry3d world_T_camera = platform_.world_T_camera(*n.true_pose);
    const Eigen::Isometry3d camera_T_map =
        (geometry::to_isometry(n.pose) * vm.robot_T_camera).inverse();
    for (std::size_t j = 0; j < n.pixels.size() && j < ekf_points_[i].size(); ++j) {
      if (!ekf_points_[i][j] || !n.points[j].allFinite()) continue;
      const auto truth = true_point(scenario_.world.planes, world_T_camera, K, n.pixels[j]);
      if (!truth) continue;
      ekf.push_back((world_T_map * *ekf_points_[i][j] - *truth).norm());
      dlt.push_back((world_T_map * n.points[j] - *truth).norm());
      const Eigen::Vector3d local_truth = world_T_camera.inverse() * *truth;
      ekf_local.push_back((camera_T_map * *ekf_points_[i][j] - local_truth).norm());
      dlt_local.push_back((camera_T_map * n.points[j] - local_truth).norm());
      ekf_better += ekf_local.back() < dlt_local.back() ? 1 : 0;
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return nlohmann::json(nullptr);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return nlohmann::json(v[v.size() / 2]);
  };
  return {{"compared", ekf.size()},
          {"ekf_median_error_m", median(ekf)},
          {"triangulation_median_error_m", median(dlt)},
          {"ekf_median_error_in_node_m", median(ekf_local)},
          {"triangulation_median_error_in_node_m", median(dlt_local)},
          {"ekf_better_in_node", ekf_better}};
}

nlohmann::json VisualMapPipeline::metrics(const RunResult& run, const RunLog& log) const {
  const Pose2 final_pose = platform_.robot().true_pose();
  const std::vector<SuccessCheck> checks = servo_checks(scenario_, run, final_pose, goal_world_);
  nlohmann::json m = common_metrics(scenario_, run, log, final_pose, goal_world_,
                                    std::numeric_limits<double>::quiet_NaN(), checks);
  const mapping::VisualMap& vm = map();
  int points = 0;
  for (const auto& n : vm.nodes) points += n.triangulated();
  const auto visited = perception_->visited();
  // The node the kidnapped start is truly nearest to (for judging the retrieval).
  int nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  if (!log.truth.empty()) {
    for (std::size_t i = 0; i < vm.nodes.size(); ++i) {
      const Pose2 w = vm.nodes[i].true_pose ? *vm.nodes[i].true_pose : to_world(vm.nodes[i].pose);
      const double d = geometry::position_distance(w, log.truth.front()) +
                       0.5 * geometry::heading_distance(w, log.truth.front());
      if (d < best) {
        best = d;
        nearest = static_cast<int>(i);
      }
    }
  }
  m["map"] = {{"nodes", vm.nodes.size()},
              {"edges", vm.edges.size()},
              {"triangulated_points", points},
              {"built", config_.map_file.empty()},
              {"explore_time_s", explore_time_},
              {"goal_node", config_.navigation.goal_node},
              {"start_node", perception_->start_node()},
              {"nearest_node_to_start", nearest},
              {"route", perception_->route()},
              {"visited", visited},
              {"nodes_visited", visited.size()},
              {"retrieval_inliers", perception_->retrieval_inliers()},
              {"fixes", fixes_.fixes()}};
  if (!ekf_points_.empty()) m["map"]["landmarks"] = landmark_errors(vm);
  return m;
}

std::vector<std::pair<std::string, std::string>> VisualMapPipeline::extra_plots(
    const RunLog& log) const {
  const mapping::VisualMap& vm = map();
  io::SvgPlot::Options o;
  o.title = "Visual map: nodes, edges and paths";
  o.x_label = "x [m]";
  o.y_label = "y [m]";
  o.equal_aspect = true;
  o.auto_height = true;
  io::SvgPlot plot(o);
  std::vector<Pose2> nodes;
  for (const auto& n : vm.nodes) nodes.push_back(n.true_pose ? *n.true_pose : to_world(n.pose));
  bool named = false;
  for (const auto& e : vm.edges) {
    plot.add_line(named ? "" : "edges (shared features)", {nodes[e.a].x, nodes[e.b].x},
                  {nodes[e.a].y, nodes[e.b].y}, "#bbbbbb", true);
    named = true;
  }
  if (!explore_path_.empty())
    plot.add_line("exploration (true)", xs_of(explore_path_), ys_of(explore_path_), "#2ca02c");
  plot.add_line("navigation (true)", xs_of(log.truth), ys_of(log.truth), "#1f77b4");
  io::MarkerSeries markers{"nodes", xs_of(nodes), ys_of(nodes), io::MarkerShape::kCircle,
                           "#7f7f7f"};
  plot.add_markers(markers);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    plot.add_annotation({nodes[i].x, nodes[i].y, std::to_string(i)});
    const double a = nodes[i].theta;
    plot.add_line("", {nodes[i].x, nodes[i].x + 0.3 * std::cos(a)},
                  {nodes[i].y, nodes[i].y + 0.3 * std::sin(a)}, "#7f7f7f");
  }
  const auto visited = perception_->visited();
  io::MarkerSeries route{"nodes visited", {}, {}, io::MarkerShape::kDiamond, "#ff7f0e"};
  for (const int i : visited) {
    route.xs.push_back(nodes[i].x);
    route.ys.push_back(nodes[i].y);
  }
  plot.add_markers(route);
  if (!log.truth.empty())
    plot.add_marker("kidnapped start", log.truth.front().x, log.truth.front().y,
                    io::MarkerShape::kSquare, "#2ca02c");
  plot.add_marker("goal node", goal_world_.x, goal_world_.y, io::MarkerShape::kStar, "#d62728");
  return {{"visual_map", plot.to_svg()}};
}

void VisualMapPipeline::write_files(const std::string& folder) const {
  mapping::save_visual_map(map(), (std::filesystem::path(folder) / "map.yml").string());
}

}  // namespace visnav::systems
