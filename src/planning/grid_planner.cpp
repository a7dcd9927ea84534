#include "visnav/planning/grid_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <queue>

#include "visnav/core/error.hpp"

namespace visnav::planning {

void CostmapOptions::validate() const {
  require(std::isfinite(clearance_m) && clearance_m >= 0.0,
          "costmap: clearance must be >= 0, got {}", clearance_m);
  require(std::isfinite(cost_decay_per_m) && cost_decay_per_m >= 0.0,
          "costmap: cost decay must be >= 0, got {}", cost_decay_per_m);
}

void AStarOptions::validate() const {
  require(std::isfinite(clearance_weight) && clearance_weight >= 0.0,
          "planner: clearance weight must be >= 0, got {}", clearance_weight);
  require(std::isfinite(unknown_cost) && unknown_cost >= 0.0,
          "planner: unknown cost must be >= 0, got {}", unknown_cost);
}

std::string_view to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kNoPath:
      return "no-path";
    case PlanStatus::kStartBlocked:
      return "start-blocked";
    case PlanStatus::kGoalBlocked:
      return "goal-blocked";
  }
  return "?";
}

Costmap build_costmap(const mapping::Grid& grid, const CostmapOptions& options) {
  options.validate();
  grid.geometry.validate();
  require(grid.cells.type() == CV_8U && grid.cells.rows == grid.geometry.rows &&
              grid.cells.cols == grid.geometry.cols,
          "costmap: the grid's cells ({}x{}) do not match its geometry ({}x{})", grid.cells.cols,
          grid.cells.rows, grid.geometry.cols, grid.geometry.rows);
  Costmap m;
  m.geometry = grid.geometry;
  const cv::Mat occupied = grid.cells == mapping::kOccupied;
  m.unknown = (grid.cells == mapping::kUnknown) / 255;
  if (cv::countNonZero(occupied) == 0) {
    m.distance_m =
        cv::Mat(grid.cells.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  } else {
    cv::distanceTransform(~occupied, m.distance_m, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    m.distance_m *= grid.geometry.resolution_m;
  }
  m.cost.create(grid.cells.size(), CV_8U);
  for (int r = 0; r < grid.cells.rows; ++r) {
    const float* d = m.distance_m.ptr<float>(r);
    const std::uint8_t* cell = grid.cells.ptr<std::uint8_t>(r);
    std::uint8_t* cost = m.cost.ptr<std::uint8_t>(r);
    for (int c = 0; c < grid.cells.cols; ++c) {
      const bool forbidden = cell[c] == mapping::kOccupied || d[c] < options.clearance_m ||
                             (cell[c] == mapping::kUnknown && !options.unknown_traversable);
      cost[c] =
          forbidden
              ? Costmap::kForbidden
              : static_cast<std::uint8_t>(std::lround(
                    252.0 * std::exp(-options.cost_decay_per_m * (d[c] - options.clearance_m))));
    }
  }
  return m;
}

GridPlanner::GridPlanner(AStarOptions options) : options_(options) { options_.validate(); }

GridPath GridPlanner::plan(const Costmap& map, const Eigen::Vector2d& start,
                           const Eigen::Vector2d& goal) {
  GridPath out;
  const mapping::GridGeometry& geo = map.geometry;
  require(start.allFinite() && goal.allFinite(), "planner: start and goal must be finite");
  require(map.cost.type() == CV_8U && map.unknown.type() == CV_8U && map.cost.isContinuous() &&
              map.unknown.isContinuous() && map.cost.rows == geo.rows &&
              map.cost.cols == geo.cols && map.unknown.size() == map.cost.size(),
          "planner: the costmap's layers do not match its {}x{} geometry", geo.cols, geo.rows);
  int sr = 0, sc = 0, gr = 0, gc = 0;
  if (!geo.cell_of(start, sr, sc) || !map.allowed(sr, sc)) {
    out.status = PlanStatus::kStartBlocked;
    return out;
  }
  if (!geo.cell_of(goal, gr, gc) || !map.allowed(gr, gc)) {
    out.status = PlanStatus::kGoalBlocked;
    return out;
  }
  if (!search(map, sr, sc, gr, gc, out.expanded)) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  out.status = PlanStatus::kFound;
  trace_path(map, gr * geo.cols + gc, out);
  return out;
}

bool GridPlanner::search(const Costmap& map, int sr, int sc, int gr, int gc, int& expanded) {
  const mapping::GridGeometry& geo = map.geometry;
  const int cols = geo.cols, rows = geo.rows;
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  if (nodes_.size() != n || search_ >= 0x7ffffffeu) {
    nodes_.assign(n, Node{0.0, -1, 0});
    search_ = 0;
  }
  ++search_;
  const std::uint32_t seen = 2 * search_, closed = seen + 1;
  const double res = geo.resolution_m;
  const double w = options_.clearance_weight / 252.0, unknown_w = options_.unknown_cost;
  const std::uint8_t* cost = map.cost.ptr<std::uint8_t>();
  const std::uint8_t* unknown = map.unknown.ptr<std::uint8_t>();
  auto allowed = [cost](std::int32_t i) { return cost[i] != Costmap::kForbidden; };
  // Octile distance in metres: admissible, since every step costs at least its length.
  auto heuristic = [&](int r, int c) {
    const int dr = std::abs(r - gr), dc = std::abs(c - gc);
    return res * (std::max(dr, dc) + (std::numbers::sqrt2 - 1.0) * std::min(dr, dc));
  };
  struct Open {
    double f;
    float h;
    std::int32_t index;
    // Min-heap on f; among equal f, the node nearer the goal first (fewer expansions on open
    // ground).
    bool operator<(const Open& o) const { return f > o.f || (f == o.f && h > o.h); }
  };
  std::priority_queue<Open> open;
  const std::int32_t start_index = sr * cols + sc, goal_index = gr * cols + gc;
  nodes_[start_index] = {0.0, -1, seen};
  open.push({heuristic(sr, sc), 0.0f, start_index});
  static constexpr int kDr[8] = {-1, 1, 0, 0, -1, -1, 1, 1};
  static constexpr int kDc[8] = {0, 0, -1, 1, -1, 1, -1, 1};
  const double kLength[2] = {res, std::numbers::sqrt2 * res};
  while (!open.empty()) {
    const std::int32_t u = open.top().index;
    open.pop();
    Node& node = nodes_[u];
    if (node.state == closed) continue;
    node.state = closed;
    ++expanded;
    if (u == goal_index) return true;
    const int r = u / cols, c = u % cols;
    for (int k = 0; k < 8; ++k) {
      const int nr = r + kDr[k], nc = c + kDc[k];
      if (nr < 0 || nc < 0 || nr >= rows || nc >= cols) continue;
      const std::int32_t ni = nr * cols + nc;
      if (!allowed(ni)) continue;
      const bool diagonal = k >= 4;
      if (diagonal && (!allowed(r * cols + nc) || !allowed(nr * cols + c))) continue;  // corner
      Node& next = nodes_[ni];
      if (next.state == closed) continue;
      const double g = node.g + kLength[diagonal] * (1.0 + w * cost[ni] + unknown_w * unknown[ni]);
      if (next.state == seen && g >= next.g) continue;
      next = {g, u, seen};
      const double h = heuristic(nr, nc);
      open.push({g + h, static_cast<float>(h), ni});
    }
  }
  return false;
}

void GridPlanner::trace_path(const Costmap& map, std::int32_t goal_index, GridPath& out) const {
  const mapping::GridGeometry& geo = map.geometry;
  const int cols = geo.cols;
  for (std::int32_t i = goal_index; i >= 0; i = nodes_[i].parent) {
    out.cells.push_back({i / cols, i % cols});
  }
  std::reverse(out.cells.begin(), out.cells.end());
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < out.cells.size(); ++k) {
    const Eigen::Vector2i& cell = out.cells[k];
    out.points.push_back(geo.cell_centre(cell.x(), cell.y()));
    out.min_clearance_m =
        std::min(out.min_clearance_m, double(map.distance_m.at<float>(cell.x(), cell.y())));
    if (k > 0) out.length_m += (out.points[k] - out.points[k - 1]).norm();
  }
  out.cost = nodes_[goal_index].g;
}

}  // namespace visnav::planning
