#include "systems/stereo_exploration/stereo_exploration.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/io/report.hpp"
#include "visnav/runtime/run_log.hpp"

namespace visnav::systems {

namespace {

using C = StereoExplorationConfig;
using E = control::ExplorationOptions;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The planner's keys: the search area, the costmap, A*, replanning and the path tracking.
const ConfigTable<E>& planning_keys() {
  static const auto t =
      ConfigTable<E>()
          .numbers("area_min", &E::area_min, 2, -kInf, kInf, "m",
                   "search area's lower corner [x, y], map frame (x ahead of the start, y left)")
          .numbers("area_max", &E::area_max, 2, -kInf, kInf, "m",
                   "search area's upper corner [x, y]: cells outside are walls")
          .number(
              "clearance_m", [](E& e) -> double& { return e.costmap.clearance_m; }, 0, 5, "m",
              "paths keep this far from obstacles (robot radius plus a margin)")
          .number(
              "clearance_weight", [](E& e) -> double& { return e.planner.clearance_weight; }, 0,
              1000, "", "A*: weight of the soft cost of passing close to obstacles")
          .number(
              "cost_decay", [](E& e) -> double& { return e.costmap.cost_decay_per_m; }, 0, 100,
              "1/m", "decay of that soft cost past the clearance")
          .number("unseen_obstacle_depth_m", &E::unseen_obstacle_depth_m, 0, 5, "m",
                  "unknown cells this near an occupied one are planned as occupied (an "
                  "obstacle's unseen flanks and back)")
          .number("replan_period_s", &E::replan_period_s, 0.1, 1000, "s",
                  "replan this often along a path (the map grows)")
          .number("start_turn_s", &E::start_turn_s, 0, 1000, "s",
                  "turn on the spot this long first, to look around (0: no)")
          .keys_of(&E::speed, speed_profile_keys())
          .keys_of(&E::gains, backstepping_keys());
  return t;
}

// The frontiers and the end of the search.
const ConfigTable<E>& search_keys() {
  static const auto t =
      ConfigTable<E>()
          .integer(
              "min_frontier_cells", [](E& e) -> int& { return e.frontiers.min_cells; }, 1, 100000,
              "cells", "smaller frontier groups are noise")
          .number(
              "gain_weight", [](E& e) -> double& { return e.frontiers.gain_weight; }, 0, 1000, "",
              "metres of path worth one metre of frontier")
          .number(
              "progress_timeout_s", [](E& e) -> double& { return e.frontiers.progress_timeout_s; },
              0.1, 10000, "s", "a frontier goal not approached within this is blacklisted")
          .integer("found_frames", &E::found_frames, 1, 1000, "frames",
                   "consecutive stereo detections that end the search")
          .integer("viewpoint_frames", &E::viewpoint_frames, 0, 1000, "frames",
                   "the ball seen in the left image only (or partly hidden in one view) this many "
                   "frames in a row: drive to a viewpoint off the line of sight and face it (0: "
                   "never)")
          .number("viewpoint_angle_deg", &E::viewpoint_angle_deg, 1, 179, "deg",
                  "the viewpoint's bearing from the ball's rough estimate, turned by this from "
                  "the robot's (first to the side that clears the occluder)")
          .number("viewpoint_range_m", &E::viewpoint_range_m, 0.6, 100, "m",
                  "the viewpoint's distance from the ball's rough estimate")
          .number("viewpoint_max_range_m", &E::viewpoint_max_range_m, 0.1, 1000, "m",
                  "one-camera sightings farther than this (by apparent size) are ignored")
          .number("viewpoint_wait_s", &E::viewpoint_wait_s, 0, 1000, "s",
                  "at the viewpoint, facing the ball: wait this long for the stereo confirmation")
          .integer("viewpoint_tries", &E::viewpoint_tries, 0, 1000, "goals",
                   "viewpoint goals at most in a run (0: never)")
          .number("viewpoint_max_detour", &E::viewpoint_max_detour, 1, 1000, "",
                  "a viewpoint whose path is longer than this times the straight distance (+1 m) "
                  "is a detour: another is preferred (the shortest if all are)");
  return t;
}

// `ball_max_range_m` is at least `ball_min_range_m` (read just before it).
void read_ball_max_range(const ConfigNode& n, const std::string& key, C& c) {
  c.ball_max_range_m = n.number(key, c.ball_max_range_m, c.ball_min_range_m, 1000);
}

// The field drawn from the seed, and the object shown to the robot.
const ConfigTable<C>& field_keys() {
  static const nlohmann::ordered_json max_range_schema = {
      {"type", "number"}, {"minimum", 1.0}, {"maximum", 1000.0}};
  static const auto t =
      ConfigTable<C>()
          .flag("random_field", &C::random_field,
                "obstacle layout and ball position drawn from run.seed (false: world.outdoor's)")
          .number("ball_min_range_m", &C::ball_min_range_m, 1, 1000, "m",
                  "random field: the ball at least this far from the start")
          .custom("ball_max_range_m", max_range_schema, "m",
                  "random field: the ball at most this far (at least ball_min_range_m)",
                  read_ball_max_range,
                  [](const C& c) { return config_default(c.ball_max_range_m); })
          .number("ball_min_bearing_deg", &C::ball_min_bearing_deg, 0, 180, "deg",
                  "random field: the ball at least this far off the start heading (out of view)")
          .text("object_sample", &C::object_sample,
                "image file of the searched object (empty: rendered from 1.5 m)");
  return t;
}

const ConfigTable<C>& controller_keys() {
  static const auto t =
      ConfigTable<C>()
          .constant("type", "exploration",
                    "frontier exploration: A* with clearance, B-spline, backstepping")
          .keys_of(&C::exploration, planning_keys())
          .keys_of(&C::exploration, search_keys())
          .keys_of(std::identity(), field_keys())
          .number(
              "robot_radius_m", [](C& c) -> double& { return c.exploration.robot_radius_m; }, 0.01,
              10, "m", "the robot's footprint: set free on the map where it stands");
  return t;
}

// The `perception` section: the mapping's keys and the object detector's.
const ConfigTable<C>& perception_keys() {
  static const auto t =
      ConfigTable<C>()
          .keys_of(&C::stereo, stereo_perception_keys())
          .named(
              "object_histogram",
              [](C& c) -> vision::ObjectHistogram& { return c.object_model.histogram; },
              {{"hue-saturation", vision::ObjectHistogram::kHueSaturation},
               {"hue", vision::ObjectHistogram::kHue}},
              "the object's colour model: a hue-saturation histogram (ours) or hue alone (the "
              "paper's hue histogram, section 4.3)");
  return t;
}

// The field of this run: the obstacle layout from run.seed, the ball out of sight (see
// StereoExplorationConfig), and a start with no obstacle within 1.5 m.
Scenario with_field(const Scenario& s) {
  const StereoExplorationConfig& c = system_config<StereoExplorationConfig>(s);
  if (!c.random_field) return s;
  Scenario out = s;
  sim::OutdoorSceneOptions& o = out.world.outdoor;
  Rng rng(static_cast<std::uint64_t>(s.run.seed) * 7919 + 17);
  for (int attempt = 0; attempt < 200; ++attempt) {
    o.seed = static_cast<std::uint64_t>(s.run.seed) * 131 + attempt;
    o.ball = false;
    const sim::OutdoorScene layout = sim::make_outdoor_scene(o);
    auto clear = [&](const Eigen::Vector2d& p, double margin) {
      for (const auto& ob : layout.obstacles)
        if (ob.contains(p.x(), p.y(), margin)) return false;
      return true;
    };
    if (!clear({s.start.x, s.start.y}, 1.5)) continue;
    for (int k = 0; k < 50; ++k) {
      const double range = rng.uniform(c.ball_min_range_m, c.ball_max_range_m);
      const double bearing = geometry::deg2rad(rng.uniform(c.ball_min_bearing_deg, 180.0)) *
                             (rng.uniform() < 0.5 ? -1.0 : 1.0);
      const double a = s.start.theta + bearing;
      const Eigen::Vector2d ball(s.start.x + range * std::cos(a), s.start.y + range * std::sin(a));
      const Eigen::Vector2d lo = o.min_xy.array() + 2.0, hi = o.max_xy.array() - 2.0;
      if ((ball.array() < lo.array()).any() || (ball.array() > hi.array()).any()) continue;
      if (!clear(ball, 1.2)) continue;
      o.ball = true;
      o.ball_xy = ball;
      return out;
    }
  }
  fail("{}: no field with a clear start and an out-of-sight ball in 200 layouts", s.source);
}

}  // namespace

StereoExplorationConfig parse_stereo_exploration_config(const Scenario& s) {
  StereoExplorationConfig c;
  perception_keys().read(s.perception_node, c);
  finish_stereo_perception_config(s, c.stereo);
  controller_keys().read(s.controller_node, c);
  c.exploration.speed.max_speed = std::min(c.exploration.speed.max_speed, s.safety.max_v);
  c.exploration.validate();
  c.object_model.validate();
  c.detection.validate();
  return c;
}

SystemInfo stereo_exploration_system() {
  SystemInfo info;
  info.name = "stereo-exploration";
  info.description =
      "explore unknown terrain with stereo (frontiers, A* with clearance, "
      "B-spline, backstepping) until the object is found (Stereo-Based Visual "
      "Navigation ... Unknown Environments, sections 3-5)";
  info.docs = "docs/stereo-navigation.md";
  info.parse = [](const Scenario& s) { return std::any(parse_stereo_exploration_config(s)); };
  info.schema = [] {
    static const StereoExplorationConfig defaults;
    return nlohmann::ordered_json{{"perception", perception_keys().schema(defaults)},
                                  {"controller", controller_keys().schema(defaults)}};
  };
  info.simulate = [](const Scenario& s) { return std::make_unique<StereoExplorationPipeline>(s); };
  return info;
}

StereoExplorationPipeline::StereoExplorationPipeline(const Scenario& s)
    : StereoMappingPipeline(with_field(s), system_config<StereoExplorationConfig>(s).stereo),
      exploration_config_(system_config<StereoExplorationConfig>(s)) {
  const StereoExplorationConfig& c = exploration_config_;
  if (!c.object_sample.empty()) {
    sample_ = cv::imread(c.object_sample, cv::IMREAD_COLOR);
    require(!sample_.empty(), "{}: object sample '{}' cannot be read", s.source, c.object_sample);
  } else {
    // The object shown to the robot: rendered 1.5 m in front of it, its disc cut out.
    const sim::OutdoorObstacle* ball = nullptr;
    for (const auto& ob : scene_.obstacles)
      if (ob.kind == sim::OutdoorObstacle::Kind::kBall) ball = &ob;
    require(ball != nullptr, "{}: stereo-exploration needs the ball (world.outdoor.ball)",
            s.source);
    const Eigen::Vector3d centre(
        ball->centre.x(), ball->centre.y(),
        scene_.ground_height(ball->centre.x(), ball->centre.y()) + ball->radius);
    const Eigen::Isometry3d T =
        sim::camera_pose_on_ground(scene_, ball->centre.x() - 1.5, ball->centre.y(), 0.0, 0.4, 0.0);
    sim::Renderer renderer(camera_, {});
    cv::Mat image;
    renderer.render(scene_.world, T, image);
    const Eigen::Vector3d p = T.inverse() * centre;
    const camera::Intrinsics& K = camera_.intrinsics();
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    const int half = static_cast<int>(0.6 * K.fx * ball->radius / p.z());
    const cv::Rect box =
        cv::Rect(static_cast<int>(u) - half, static_cast<int>(v) - half, 2 * half, 2 * half) &
        cv::Rect(0, 0, image.cols, image.rows);
    sample_ = image(box).clone();
  }
  exploration_perception_ = std::make_unique<mapping::StereoExplorationPerception>(
      *mapper_, vision::learn_object(sample_, c.object_model), c.detection);
  explorer_ = std::make_unique<control::ExplorationController>(
      [this] { return mapper_->classified_map(); }, platform_.robot_T_camera(), c.exploration);
}

Loop StereoExplorationPipeline::loop() {
  return platform_.loop(camera_source_.get(), exploration_perception_.get(), explorer_.get(),
                        safety_.get());
}

geometry::Pose2 StereoExplorationPipeline::goal_pose() const {
  for (const auto& ob : scene_.obstacles)
    if (ob.kind == sim::OutdoorObstacle::Kind::kBall) return {ob.centre.x(), ob.centre.y(), 0.0};
  return scenario_.start;
}

namespace {

// Distance from (x, y) to an obstacle's footprint, by bisection on the footprint's growth.
double footprint_distance(const sim::OutdoorObstacle& ob, double x, double y) {
  if (ob.contains(x, y)) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (!ob.contains(x, y, hi) && hi < 1e3) hi *= 2.0;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ob.contains(x, y, mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

nlohmann::json StereoExplorationPipeline::metrics(const RunResult& run, const RunLog& log) const {
  nlohmann::json m = StereoMappingPipeline::metrics(run, log);
  const control::ExplorationController& ex = *explorer_;
  const double radius = exploration_config_.exploration.robot_radius_m;
  // Safety against the truth: clearance of the true path to every obstacle (the ball included).
  double min_clearance = std::numeric_limits<double>::infinity();
  int collisions = 0;
  for (const geometry::Pose2& p : log.truth) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& ob : scene_.obstacles) d = std::min(d, footprint_distance(ob, p.x, p.y));
    min_clearance = std::min(min_clearance, d);
    collisions += d < radius;
  }
  const bool found = ex.object_in_map().has_value();
  double object_error = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Isometry3d> true_cameras;
  Eigen::Isometry3d world_T_map;
  if (found && truth(true_cameras, world_T_map)) {
    const geometry::Pose2 ball = goal_pose();
    const Eigen::Vector3d truth_centre(ball.x, ball.y, scene_.ground_height(ball.x, ball.y) + 0.25);
    object_error = (world_T_map * *ex.object_in_map() - truth_centre).norm();
  }
  const mapping::Grid& known = ex.planning_map();
  double explored = 0.0;
  if (!known.cells.empty()) {
    const auto& g = known.geometry;
    for (int r = 0; r < known.cells.rows; ++r)
      for (int c = 0; c < known.cells.cols; ++c) {
        const Eigen::Vector2d cc = g.cell_centre(r, c);
        const auto& e = exploration_config_.exploration;
        if ((cc.array() < e.area_min.array()).any() || (cc.array() > e.area_max.array()).any())
          continue;
        explored += known.cells.at<std::uint8_t>(r, c) != mapping::kUnknown;
      }
    explored *= g.resolution_m * g.resolution_m;
  }
  m["found"] = found;
  m["object_position_error_m"] = object_error;
  m["collisions"] = collisions;
  m["min_clearance_m"] = min_clearance;
  m["explored_area_m2"] = explored;
  m["odometry_drift_percent"] =
      m["stereo"].contains("drift") ? m["stereo"]["drift"]["drift_percent"] : nlohmann::json();
  if (m["stereo"].contains("map"))
    m["map"] = {{"occupied_iou", m["stereo"]["map"]["occupied_iou"]}};
  m["exploration"] = {{"phase", control::to_string(ex.phase())},
                      {"goals", ex.goals().size()},
                      {"blacklisted", ex.blacklist().size()},
                      {"viewpoints", ex.viewpoint_goals().size()},
                      {"plans", ex.plans().size()},
                      {"last_choice",
                       {{"status", planning::to_string(ex.last_choice().status)},
                        {"frontiers", ex.last_choice().frontiers},
                        {"unreachable", ex.last_choice().unreachable},
                        {"too_close", ex.last_choice().too_close},
                        {"blacklisted", ex.last_choice().blacklisted}}},
                      {"ball", {goal_pose().x, goal_pose().y}}};
  // Success on the truth: the object the system reports lies within success.object_m of the
  // true ball (NaN when none is reported: a failure), and the true path touched no obstacle.
  judge_success(m, {at_most("object_position_error_m", object_error, scenario_.success.object_m),
                    at_most("collisions", collisions, 0)});
  return m;
}

std::string StereoExplorationPipeline::exploration_plot(
    const RunLog& log, const Eigen::Isometry3d& world_T_map) const {
  const control::ExplorationController& ex = *explorer_;
  auto to_world = [&](double x, double y) {
    const Eigen::Vector3d w = world_T_map * Eigen::Vector3d(x, y, 0.0);
    return Eigen::Vector2d(w.x(), w.y());
  };
  io::NamedPath truth_path{"true path", {}, {}, "#2ca02c", false};
  for (const auto& p : log.truth) {
    truth_path.xs.push_back(p.x);
    truth_path.ys.push_back(p.y);
  }
  io::NamedPath vo{"visual odometry", {}, {}, "#1f77b4", true};
  for (const auto& p : ex.poses()) {
    const Eigen::Vector2d w = to_world(p.x, p.y);
    vo.xs.push_back(w.x());
    vo.ys.push_back(w.y());
  }
  std::vector<io::NamedPath> paths{truth_path, vo};
  for (std::size_t k = 0; k < ex.plans().size(); ++k) {
    io::NamedPath plan{k == 0 ? "planned paths" : "", {}, {}, "#9467bd", true};
    for (const auto& p : ex.plans()[k].second) {
      const Eigen::Vector2d w = to_world(p.x, p.y);
      plan.xs.push_back(w.x());
      plan.ys.push_back(w.y());
    }
    paths.push_back(plan);
  }
  std::vector<io::PlotMarker> markers;
  const geometry::Pose2 ball = goal_pose();
  markers.push_back({"ball (truth)", ball.x, ball.y, io::MarkerShape::kCircle, "#d62728", ""});
  if (ex.object_in_map()) {
    const Eigen::Vector2d w = to_world(ex.object_in_map()->x(), ex.object_in_map()->y());
    markers.push_back({"ball (found)", w.x(), w.y(), io::MarkerShape::kCross, "#000000", ""});
  }
  for (std::size_t k = 0; k < ex.goals().size(); ++k) {
    const Eigen::Vector2d w = to_world(ex.goals()[k].x(), ex.goals()[k].y());
    markers.push_back({k == 0 ? "frontier goals" : "", w.x(), w.y(), io::MarkerShape::kTriangle,
                       "#ff7f0e", std::to_string(k + 1)});
  }
  for (const auto& b : ex.blacklist()) {
    const Eigen::Vector2d w = to_world(b.x(), b.y());
    markers.push_back({"blacklisted", w.x(), w.y(), io::MarkerShape::kPlus, "#7f7f7f", ""});
  }
  io::TopViewOptions to;
  to.title = "Exploration: map (occupied), frontier goals in order, planned and driven paths";
  to.width = 900;
  io::SvgPlot plot = io::top_view_plot(paths, markers, to);
  io::MarkerSeries occupied{"occupied (map)", {},  {},  io::MarkerShape::kSquare,
                            "#222222",        1.2, true};
  io::MarkerSeries obstacles{"obstacles (truth)", {},  {},  io::MarkerShape::kSquare,
                             "#f4a3a3",           1.2, true};
  const mapping::Grid& map = ex.planning_map();
  const auto& e = exploration_config_.exploration;
  for (int r = 0; r < map.cells.rows; ++r)
    for (int c = 0; c < map.cells.cols; ++c) {
      const Eigen::Vector2d cc = map.geometry.cell_centre(r, c);
      if ((cc.array() < e.area_min.array()).any() || (cc.array() > e.area_max.array()).any())
        continue;
      const Eigen::Vector2d w = to_world(cc.x(), cc.y());
      if (map.cells.at<std::uint8_t>(r, c) == mapping::kOccupied) {
        occupied.xs.push_back(w.x());
        occupied.ys.push_back(w.y());
      }
      if (scene_.occupied(w.x(), w.y())) {
        obstacles.xs.push_back(w.x());
        obstacles.ys.push_back(w.y());
      }
    }
  plot.add_markers(obstacles);
  plot.add_markers(occupied);
  return plot.to_svg();
}

std::string StereoExplorationPipeline::last_frame_plot() const {
  // The last frame (the one that found the ball, when it was found) and its disparity, as the
  // paper's Fig. 11 shows them.
  const cv::Mat& disparity = exploration_perception_->last_disparity();
  cv::Mat view = exploration_perception_->last_left().clone();
  if (!view.empty() && view.channels() == 1) cv::cvtColor(view, view, cv::COLOR_GRAY2BGR);
  const vision::StereoObject& object = exploration_perception_->last_object();
  if (!view.empty() && object.left.found) {
    const cv::Scalar colour = object.found ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 200, 255);
    cv::rectangle(view, object.left.box, colour, 2);
    cv::putText(view,
                object.found ? fmt::format("ball, d = {:.1f} px", object.disparity_px)
                             : std::string(object.reason),
                object.left.box.tl() + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1);
  }
  if (!view.empty() && disparity.size() == view.size()) {
    cv::Mat scaled, colour;
    const double max_d = exploration_config_.stereo.mapping.disparity.max_disparity;
    cv::Mat valid = disparity < max_d + 1;  // invalid pixels are +inf
    disparity.convertTo(scaled, CV_8U, 255.0 / max_d);
    cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
    colour.setTo(cv::Scalar(0, 0, 0), ~valid);
    const int w = view.cols, h = view.rows;
    return fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0} {1}\" width=\"{0}\" "
        "height=\"{1}\"><image x=\"0\" y=\"0\" width=\"{2}\" height=\"{3}\" href=\"{4}\"/>"
        "<image x=\"{5}\" y=\"0\" width=\"{2}\" height=\"{3}\" href=\"{6}\"/>"
        "<text x=\"8\" y=\"{7}\" font-family=\"sans-serif\" font-size=\"14\">last left "
        "image and the object search</text><text x=\"{8}\" y=\"{7}\" "
        "font-family=\"sans-serif\" font-size=\"14\">its disparity (0-{9:.0f} px; black: none)"
        "</text></svg>",
        2 * w + 10, h + 24, w, h, io::png_data_uri(view), w + 10, io::png_data_uri(colour), h + 18,
        w + 18, max_d);
  }
  return "";
}

std::string StereoExplorationPipeline::local_map_plot() const {
  const mapping::StereoMappingStep& step = mapper_->last();
  if (!step.fused) return "";
  const mapping::Grid& grid = mapper_->local_grid().grid;
  // Map frame -> this local grid's frame (on the ground under the camera, x ahead, y left).
  const geometry::Pose2 local_T_map =
      mapping::planar_pose(step.world_T_camera * step.plane.camera_T_ground).inverse();
  const control::ExplorationController& ex = *explorer_;
  io::NamedPath plan{"planned path", {}, {}, "#1f3fff", false};
  if (!ex.plans().empty())
    for (const auto& p : ex.plans().back().second) {
      const geometry::Pose2 q = local_T_map * p;
      plan.xs.push_back(q.x);
      plan.ys.push_back(q.y);
    }
  std::vector<io::PlotMarker> markers;
  const auto& g = grid.geometry;
  const Eigen::Vector2d lo = g.origin, hi = g.origin + g.resolution_m * Eigen::Vector2d(g.cols, g.rows);
  bool first = true;
  for (const auto& p : ex.poses()) {
    const geometry::Pose2 q = local_T_map * p;
    if (q.x < lo.x() || q.y < lo.y() || q.x > hi.x() || q.y > hi.y()) continue;
    markers.push_back({first ? "visual odometry" : "", q.x, q.y, io::MarkerShape::kCircle,
                       "#2ca02c", ""});
    first = false;
  }
  io::TopViewOptions to;
  to.title = "Local map (last frame) with the planned path and the visual odometry";
  to.x_label = "ahead [m]";
  to.y_label = "left [m]";
  to.width = 560;
  io::SvgPlot plot = io::top_view_plot({plan}, markers, to);
  io::MarkerSeries occupied{"occupied", {}, {}, io::MarkerShape::kSquare, "#222222", 1.5, true};
  io::MarkerSeries free{"free", {}, {}, io::MarkerShape::kSquare, "#d9ead3", 1.5, true};
  for (int r = 0; r < grid.cells.rows; ++r)
    for (int c = 0; c < grid.cells.cols; ++c) {
      const std::uint8_t v = grid.cells.at<std::uint8_t>(r, c);
      if (v == mapping::kUnknown) continue;
      const Eigen::Vector2d cc = g.cell_centre(r, c);
      auto& series = v == mapping::kOccupied ? occupied : free;
      series.xs.push_back(cc.x());
      series.ys.push_back(cc.y());
    }
  plot.add_markers(free);
  plot.add_markers(occupied);
  return plot.to_svg();
}

std::vector<std::pair<std::string, std::string>> StereoExplorationPipeline::extra_plots(
    const RunLog& log) const {
  std::vector<std::pair<std::string, std::string>> plots = StereoMappingPipeline::extra_plots(log);
  std::vector<Eigen::Isometry3d> true_cameras;
  Eigen::Isometry3d world_T_map;
  if (!truth(true_cameras, world_T_map)) return plots;
  plots.emplace_back("exploration", exploration_plot(log, world_T_map));
  if (std::string svg = last_frame_plot(); !svg.empty())
    plots.emplace_back("last_frame", std::move(svg));
  if (std::string svg = local_map_plot(); !svg.empty())
    plots.emplace_back("local_map", std::move(svg));
  return plots;
}

}  // namespace visnav::systems
