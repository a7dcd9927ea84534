#pragma once
// The planning benchmark's map and references, shared by bench/planning_bench.cpp and
// `visnav bench`'s planning section: a 1000 x 1000 grid (5 cm cells) with 20 % obstacles, the
// textbook A* on it, and a new local grid fused into it (the incremental costmap's case).
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <random>
#include <vector>

#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/planning/grid_planner.hpp"

namespace visnav::bench_planning {

/// Obstacles as random discs and boxes until 20 % of the cells are occupied; corners kept free.
inline const mapping::Grid& grid1000() {
  static const mapping::Grid g = [] {
    mapping::Grid m;
    m.geometry = {0.05, {0.0, 0.0}, 1000, 1000};
    m.cells = cv::Mat(1000, 1000, CV_8U, cv::Scalar(mapping::kFree));
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pos(0, 999), size(3, 25);
    while (cv::countNonZero(m.cells == mapping::kOccupied) < 200000) {
      const cv::Point p(pos(rng), pos(rng));
      if (rng() % 2) {
        cv::circle(m.cells, p, size(rng), cv::Scalar(mapping::kOccupied), cv::FILLED);
      } else {
        cv::rectangle(m.cells, p, p + cv::Point(size(rng), size(rng)),
                      cv::Scalar(mapping::kOccupied), cv::FILLED);
      }
    }
    m.cells(cv::Rect(0, 0, 40, 40)).setTo(mapping::kFree);
    m.cells(cv::Rect(960, 960, 40, 40)).setTo(mapping::kFree);
    return m;
  }();
  return g;
}

/// Hard clearance 0.15 m, decay 3 /m; distances capped where the cost reaches 0 (which leaves
/// the cost layer as without a cap and lets update_costmap work on a window).
inline planning::CostmapOptions costmap_options() {
  planning::CostmapOptions o;
  o.clearance_m = 0.15;
  o.cost_decay_per_m = 3.0;
  o.unknown_traversable = true;
  o.max_distance_m = planning::influence_radius_m(o);
  return o;
}

inline const Eigen::Vector2d kStart{0.5, 0.5}, kGoal{49.5, 49.5};

/// The textbook version: same move model and costs, binary heap, everything allocated per call,
/// no tie-breaking. The path cost, or -1 without a path.
inline double textbook_astar(const planning::Costmap& m, double weight, int* expanded = nullptr) {
  const int rows = m.geometry.rows, cols = m.geometry.cols;
  const double res = m.geometry.resolution_m;
  int sr, sc, gr, gc;
  m.geometry.cell_of(kStart, sr, sc);
  m.geometry.cell_of(kGoal, gr, gc);
  std::vector<double> g(rows * cols, std::numeric_limits<double>::infinity());
  std::vector<int> parent(rows * cols, -1);
  std::vector<bool> closed(rows * cols, false);
  auto h = [&](int r, int c) {
    const int dr = std::abs(r - gr), dc = std::abs(c - gc);
    return res * (std::max(dr, dc) + (std::numbers::sqrt2 - 1.0) * std::min(dr, dc));
  };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  g[sr * cols + sc] = 0.0;
  open.push({h(sr, sc), sr * cols + sc});
  while (!open.empty()) {
    const int u = open.top().second;
    open.pop();
    if (closed[u]) continue;
    closed[u] = true;
    if (expanded) ++*expanded;
    if (u == gr * cols + gc) return g[u];
    const int r = u / cols, c = u % cols;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int nr = r + dr, nc = c + dc;
        if ((dr == 0 && dc == 0) || nr < 0 || nc < 0 || nr >= rows || nc >= cols) continue;
        if (!m.allowed(nr, nc) || closed[nr * cols + nc]) continue;
        if (dr && dc && (!m.allowed(r, nc) || !m.allowed(nr, c))) continue;
        const double step = (dr && dc ? std::numbers::sqrt2 : 1.0) * res *
                            (1.0 + weight / 252.0 * m.cost.at<std::uint8_t>(nr, nc));
        if (g[u] + step < g[nr * cols + nc]) {
          g[nr * cols + nc] = g[u] + step;
          parent[nr * cols + nc] = u;
          open.push({g[u] + step + h(nr, nc), nr * cols + nc});
        }
      }
    }
  }
  return -1.0;
}

/// A new local grid for the incremental costmap: the mapper's default 10 m x 10 m grid (0.1 m
/// cells: free ground with a few boxes, unknown beyond 8 m) fused at 30 degrees into grid1000()
/// through LogOddsGrid::fuse, whose window says what may have changed.
struct LocalUpdate {
  mapping::Grid before, after;
  cv::Rect changed;
};

inline const LocalUpdate& local_update() {
  static const LocalUpdate u = [] {
    const mapping::Grid& base = grid1000();
    mapping::Grid local;
    local.geometry = mapping::LocalGridOptions{}.geometry;
    local.cells = cv::Mat(local.geometry.rows, local.geometry.cols, CV_8U,
                          cv::Scalar(mapping::kFree));
    local.cells.colRange(80, local.geometry.cols).setTo(mapping::kUnknown);
    for (int k = 0; k < 6; ++k) {
      const cv::Point p(10 + 11 * k, 15 + 13 * k);
      cv::rectangle(local.cells, p, p + cv::Point(4, 6), cv::Scalar(mapping::kOccupied),
                    cv::FILLED);
    }
    // One fusion into an empty map of the same geometry classifies exactly the cells the local
    // grid reaches (hit and miss both past their thresholds); they replace the base's cells.
    mapping::LogOddsOptions lo;
    lo.geometry = base.geometry;
    lo.hit = 1.0;
    lo.miss = -1.0;
    mapping::LogOddsGrid map(lo);
    LocalUpdate out;
    out.before = base;
    out.changed = map.fuse(local, {20.0, 25.0, 30.0 * std::numbers::pi / 180.0});
    const mapping::Grid seen = map.classify();
    out.after.geometry = base.geometry;
    out.after.cells = base.cells.clone();
    seen.cells.copyTo(out.after.cells, seen.cells != mapping::kUnknown);
    return out;
  }();
  return u;
}

}  // namespace visnav::bench_planning
