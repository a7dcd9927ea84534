#include "systems/ibvs_colour/corridor_approach.hpp"

#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/runtime/system.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::systems {

namespace {

using geometry::Pose2;

/// The box's footprint corner-relative coordinates of p: p in the box's frame.
Eigen::Vector2d in_box_frame(const BoxConfig& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - b.centre.head<2>();
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

double box_distance(const BoxConfig& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d q = in_box_frame(b, p).cwiseAbs() - 0.5 * b.size.head<2>();
  return q.cwiseMax(0.0).norm();
}

}  // namespace

const ConfigTable<ApproachConfig>& approach_keys() {
  using A = ApproachConfig;
  static const auto t =
      ConfigTable<A>()
          .numbers("end", &A::end, 2, -1e5, 1e5, "m", "where the servo takes over, [x, y]")
          .required()
          .number("resolution_m", &A::resolution_m, 0.01, 1.0, "m", "map cell size")
          .number("clearance_m", [](A& a) -> double& { return a.costmap.clearance_m; }, 0, 5,
                  "m", "inflation: cells closer than this to a wall cost more")
          .number("cost_decay", [](A& a) -> double& { return a.costmap.cost_decay_per_m; }, 0,
                  100, "1/m", "how fast the inflation cost decays with distance")
          .number("clearance_weight", &A::clearance_weight, 0, 1000, "",
                  "A*'s weight of the inflation cost")
          .number("control_spacing_m", &A::control_spacing_m, 0, 100, "m",
                  "B-spline control points this far apart along the A* path (0: pruned path)")
          .keys_of(&A::speed, speed_profile_keys())
          .keys_of(&A::gains, backstepping_keys())
          .number("robot_radius_m", &A::robot_radius_m, 0, 5, "m",
                  "a true clearance below this is a collision")
          .number("handover_tolerance_m",
                  [](A& a) -> double& { return a.handover.tolerance_m; }, 0.001, 10, "m",
                  "hand over to the servo within this of `end`...")
          .integer("detect_frames", [](A& a) -> int& { return a.handover.detect_frames; }, 1,
                   1000, "frames", "...once the target has been seen this many frames")
          .number("handover_timeout_s", [](A& a) -> double& { return a.handover.timeout_s; }, 0,
                  1e4, "s", "the approach fails when no handover happens in this time")
          .check([](const ConfigNode&, const A& a) {
            a.costmap.validate();
            a.speed.validate();
            a.gains.validate();
          });
  return t;
}

mapping::Grid rasterise_world(const WorldConfig& w, double res) {
  require(res > 0 && std::isfinite(res), "rasterise_world: resolution {} m", res);
  Eigen::Vector2d lo, hi;
  if (w.walls) {
    lo = Eigen::Vector2d::Constant(-0.5 * w.room_size_m - res);
    hi = -lo;
  } else {
    lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (const BoxConfig& b : w.boxes) {
      const double r = 0.5 * b.size.head<2>().norm();
      lo = lo.cwiseMin(b.centre.head<2>() - Eigen::Vector2d::Constant(r));
      hi = hi.cwiseMax(b.centre.head<2>() + Eigen::Vector2d::Constant(r));
    }
    require(w.boxes.size() > 0, "rasterise_world: no walls and no boxes: nothing to map");
    lo -= Eigen::Vector2d::Constant(1.0);
    hi += Eigen::Vector2d::Constant(1.0);
  }
  const Eigen::Vector2d extent = hi - lo;
  require(extent.maxCoeff() / res <= 20000, "rasterise_world: {} m at {} m cells is too large",
          extent.maxCoeff(), res);
  mapping::Grid g;
  g.geometry.resolution_m = res;
  g.geometry.origin = lo;
  g.geometry.cols = static_cast<int>(std::ceil(extent.x() / res));
  g.geometry.rows = static_cast<int>(std::ceil(extent.y() / res));
  g.geometry.validate();
  g.cells = cv::Mat(g.geometry.rows, g.geometry.cols, CV_8U, cv::Scalar(mapping::kFree));
  const double h = 0.5 * w.room_size_m;
  for (int r = 0; r < g.geometry.rows; ++r)
    for (int c = 0; c < g.geometry.cols; ++c) {
      const Eigen::Vector2d p = g.geometry.cell_centre(r, c);
      bool occupied =
          w.walls && (std::abs(p.x()) > h - 0.5 * res || std::abs(p.y()) > h - 0.5 * res);
      for (const BoxConfig& b : w.boxes) {
        if (occupied) break;
        const Eigen::Vector2d q = in_box_frame(b, p).cwiseAbs();
        occupied = q.x() <= 0.5 * (b.size.x() + res) && q.y() <= 0.5 * (b.size.y() + res);
      }
      if (occupied) g.cells.at<std::uint8_t>(r, c) = mapping::kOccupied;
    }
  return g;
}

double world_clearance(const WorldConfig& w, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  if (w.walls) {
    const double h = 0.5 * w.room_size_m;
    d = std::max(0.0, std::min(h - std::abs(p.x()), h - std::abs(p.y())));
  }
  for (const BoxConfig& b : w.boxes) d = std::min(d, box_distance(b, p));
  return d;
}

CorridorApproach::CorridorApproach(const Scenario& s, const ApproachConfig& c)
    : world_(s.world), config_(c), start_(s.start) {
  map_ = rasterise_world(world_, c.resolution_m);
  costmap_ = planning::build_costmap(map_, c.costmap);
  planning::GridPlanner planner({c.clearance_weight, 0.0});
  grid_path_ = planner.plan(costmap_, {start_.x, start_.y}, c.end);
  require(grid_path_.status == planning::PlanStatus::kFound,
          "scenario '{}': no approach path from ({}, {}) to ({}, {}) with {} m clearance: {}",
          s.name, start_.x, start_.y, c.end.x(), c.end.y(), c.costmap.clearance_m,
          planning::to_string(grid_path_.status));
  planning::SmoothingOptions so;
  so.control_spacing_m = c.control_spacing_m;
  smooth_ = planning::smooth_path(costmap_, grid_path_, so);
  timed_ = std::make_unique<planning::TimedPath>(smooth_, c.speed);
}

void CorridorApproach::wrap(SystemParts& parts) {
  parts.perception =
      std::make_unique<control::ApproachPerception>(std::move(parts.perception), state_);
  parts.controller = std::make_unique<control::ApproachController>(
      std::move(parts.controller), state_, *timed_, config_.end, config_.gains, config_.handover);
}

nlohmann::json CorridorApproach::metrics(const RunLog& log, bool& ok) const {
  double min_clearance = std::numeric_limits<double>::infinity();
  double min_clearance_approach = min_clearance;
  const bool handed_over = state_->handed_over;
  std::size_t handover = log.size();  // the first step of the servo
  for (std::size_t i = 0; i < log.size(); ++i) {
    const bool approaching = !handed_over || log.t[i] < state_->handover_time;
    if (!approaching && handover == log.size()) handover = i;
    if (i >= log.truth.size()) continue;
    const double d = world_clearance(world_, {log.truth[i].x, log.truth[i].y});
    min_clearance = std::min(min_clearance, d);
    if (approaching) min_clearance_approach = std::min(min_clearance_approach, d);
  }
  const bool collision = min_clearance < config_.robot_radius_m;
  ok = handed_over && !collision;
  nlohmann::json m = {{"planned_length_m", smooth_.length_m},
                      {"grid_path_length_m", grid_path_.length_m},
                      {"planned_duration_s", timed_->duration()},
                      {"planned_min_clearance_m", smooth_.min_clearance_m},
                      {"spline", smooth_.spline},
                      {"min_clearance_m", min_clearance},
                      {"min_clearance_approach_m", min_clearance_approach},
                      {"robot_radius_m", config_.robot_radius_m},
                      {"collision", collision},
                      {"handed_over", handed_over},
                      {"map_cells", {map_.geometry.cols, map_.geometry.rows}},
                      {"map_resolution_m", map_.geometry.resolution_m}};
  if (handed_over && handover < log.size()) {
    m["approach_time_s"] = state_->handover_time;
    if (handover < log.truth.size()) {
      const Pose2& p = log.truth[handover];
      m["handover_pose"] = {{"x", p.x}, {"y", p.y}, {"theta_deg", p.theta * 180.0 / M_PI}};
      m["handover_error_m"] = (Eigen::Vector2d(p.x, p.y) - config_.end).norm();
    }
  }
  return m;
}

std::vector<std::pair<std::string, std::string>> CorridorApproach::plots(
    const RunLog& log, const geometry::Pose2& goal) const {
  std::vector<io::NamedPath> paths;
  // The walls' footprints as closed outlines.
  for (std::size_t k = 0; k < world_.boxes.size(); ++k) {
    const BoxConfig& b = world_.boxes[k];
    io::NamedPath outline{k == 0 ? "walls (boxes)" : "", {}, {}, "#444444", false};
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    for (int i = 0; i <= 4; ++i) {
      const double ex = (i % 4 == 0 || i % 4 == 3 ? -0.5 : 0.5) * b.size.x();
      const double ey = (i % 4 < 2 ? -0.5 : 0.5) * b.size.y();
      outline.xs.push_back(b.centre.x() + c * ex - s * ey);
      outline.ys.push_back(b.centre.y() + s * ex + c * ey);
    }
    paths.push_back(outline);
  }
  io::NamedPath grid{"A* path (grid)", {}, {}, "#bbbbbb", true};
  for (const Eigen::Vector2d& p : grid_path_.points) {
    grid.xs.push_back(p.x());
    grid.ys.push_back(p.y());
  }
  io::NamedPath planned{"planned (smoothed)", {}, {}, "#1f77b4", true};
  for (const Pose2& p : smooth_.samples) {
    planned.xs.push_back(p.x);
    planned.ys.push_back(p.y);
  }
  io::NamedPath driven{"driven (true)", {}, {}, "#d62728", false};
  io::NamedPath odom{"odometry", {}, {}, "#2ca02c", true};
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (i < log.truth.size()) {
      driven.xs.push_back(log.truth[i].x);
      driven.ys.push_back(log.truth[i].y);
    }
    odom.xs.push_back(log.odometry[i].x);
    odom.ys.push_back(log.odometry[i].y);
  }
  paths.push_back(grid);
  paths.push_back(planned);
  paths.push_back(odom);
  paths.push_back(driven);
  std::vector<io::PlotMarker> markers{
      {"start", start_.x, start_.y, io::MarkerShape::kCircle, "#000000", ""},
      {"approach end", config_.end.x(), config_.end.y(), io::MarkerShape::kTriangle, "#ff7f0e", ""},
      {"goal", goal.x, goal.y, io::MarkerShape::kPlus, "#9467bd", ""}};
  for (const PosterConfig& p : world_.posters)
    markers.push_back(
        {"target", p.centre.x(), p.centre.y(), io::MarkerShape::kSquare, "#e31a1c", ""});
  for (std::size_t i = 0; state_->handed_over && i < log.size() && i < log.truth.size(); ++i)
    if (log.t[i] >= state_->handover_time) {
      markers.push_back(
          {"handover", log.truth[i].x, log.truth[i].y, io::MarkerShape::kCircle, "#17becf", ""});
      break;
    }
  io::TopViewOptions to;
  to.title = "Corridor approach: planned (A*, B-spline) and driven paths, then the servo";
  to.width = 800;
  return {{"approach", io::top_view_plot(paths, markers, to).to_svg()}};
}

}  // namespace visnav::systems
