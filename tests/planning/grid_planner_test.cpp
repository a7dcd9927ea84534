#include "visnav/planning/grid_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <queue>
#include <random>

#include "grid_test_maps.hpp"
#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

using mapping::Grid;

// Independent reference: Dijkstra over the same move model (8-connected, no corner cutting,
// step = length x (1 + w cost / 252)), no heuristic, no tie-breaking, no buffer reuse.
double dijkstra_cost(const Costmap& m, Eigen::Vector2i s, Eigen::Vector2i t, double w) {
  const int rows = m.geometry.rows, cols = m.geometry.cols;
  std::vector<double> d(rows * cols, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  d[s.x() * cols + s.y()] = 0.0;
  q.push({0.0, s.x() * cols + s.y()});
  while (!q.empty()) {
    const auto [du, u] = q.top();
    q.pop();
    if (du > d[u]) continue;
    const int r = u / cols, c = u % cols;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int nr = r + dr, nc = c + dc;
        if ((dr == 0 && dc == 0) || nr < 0 || nc < 0 || nr >= rows || nc >= cols) continue;
        if (!m.allowed(nr, nc)) continue;
        if (dr != 0 && dc != 0 && (!m.allowed(r, nc) || !m.allowed(nr, c))) continue;
        const double step = (dr != 0 && dc != 0 ? std::numbers::sqrt2 : 1.0) *
                            m.geometry.resolution_m * (1.0 + w / 252.0 * m.cost.at<uint8_t>(nr, nc));
        if (du + step < d[nr * cols + nc]) {
          d[nr * cols + nc] = du + step;
          q.push({du + step, nr * cols + nc});
        }
      }
    }
  }
  return d[t.x() * cols + t.y()];
}

Grid empty_grid(int rows, int cols, double res = 0.1) {
  Grid g;
  g.geometry = {res, {0.0, 0.0}, cols, rows};
  g.cells = cv::Mat(rows, cols, CV_8U, cv::Scalar(mapping::kFree));
  return g;
}

TEST(Costmap, DistanceAndInflationCost) {
  Grid g = empty_grid(21, 21);
  g.cells.at<uint8_t>(10, 10) = mapping::kOccupied;
  CostmapOptions o;
  o.clearance_m = 0.25;
  o.cost_decay_per_m = 3.0;
  const Costmap m = build_costmap(g, o);
  EXPECT_NEAR(m.distance_m.at<float>(10, 14), 0.4, 1e-5);
  EXPECT_NEAR(m.distance_m.at<float>(13, 14), 0.5, 1e-5);  // exact L2 (3-4-5)
  EXPECT_FALSE(m.allowed(10, 10));
  EXPECT_FALSE(m.allowed(10, 12));  // 0.2 m < 0.25 m
  EXPECT_TRUE(m.allowed(10, 13));   // 0.3 m
  EXPECT_EQ(m.cost.at<uint8_t>(10, 13), std::lround(252.0 * std::exp(-3.0 * 0.05)));
  EXPECT_EQ(m.cost.at<uint8_t>(13, 14), std::lround(252.0 * std::exp(-3.0 * 0.25)));
  // No obstacle at all: infinite distance, zero cost everywhere.
  const Costmap e = build_costmap(empty_grid(5, 5), o);
  EXPECT_TRUE(std::isinf(e.distance_m.at<float>(2, 2)));
  EXPECT_EQ(cv::countNonZero(e.cost), 0);
}

TEST(GridPlanner, OptimalAgainstDijkstraOnRandomGrids) {
  std::mt19937 rng(5);
  int found = 0, none = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Grid g = test::random_blob_grid(60, 70, 0.1, 25, 100 + trial);
    CostmapOptions co;
    co.clearance_m = trial % 2 ? 0.15 : 0.0;
    const Costmap m = build_costmap(g, co);
    std::uniform_real_distribution<double> ux(0.0, 7.0), uy(0.0, 6.0);
    for (double w : {0.0, 2.0}) {
      GridPlanner planner({w, 0.0});
      for (int k = 0; k < 5; ++k) {
        const Eigen::Vector2d s(ux(rng), uy(rng)), t(ux(rng), uy(rng));
        int sr, sc, tr, tc;
        ASSERT_TRUE(m.geometry.cell_of(s, sr, sc) && m.geometry.cell_of(t, tr, tc));
        const GridPath p = planner.plan(m, s, t);
        if (!m.allowed(sr, sc)) {
          EXPECT_EQ(p.status, PlanStatus::kStartBlocked);
          continue;
        }
        if (!m.allowed(tr, tc)) {
          EXPECT_EQ(p.status, PlanStatus::kGoalBlocked);
          continue;
        }
        const double ref = dijkstra_cost(m, {sr, sc}, {tr, tc}, w);
        if (std::isinf(ref)) {
          EXPECT_EQ(p.status, PlanStatus::kNoPath);
          ++none;
          continue;
        }
        ASSERT_EQ(p.status, PlanStatus::kFound);
        ++found;
        EXPECT_NEAR(p.cost, ref, 1e-9 * std::max(1.0, ref));
        if (w == 0.0) {
          EXPECT_NEAR(p.length_m, ref, 1e-9 * std::max(1.0, ref));
        }
        // The path is connected, allowed, starts and ends where asked.
        EXPECT_EQ(p.cells.front(), Eigen::Vector2i(sr, sc));
        EXPECT_EQ(p.cells.back(), Eigen::Vector2i(tr, tc));
        for (std::size_t i = 0; i < p.cells.size(); ++i) {
          EXPECT_TRUE(m.allowed(p.cells[i].x(), p.cells[i].y()));
          if (i) {
            EXPECT_LE((p.cells[i] - p.cells[i - 1]).cwiseAbs().maxCoeff(), 1);
          }
        }
        EXPECT_GE(p.min_clearance_m, co.clearance_m - 1e-6);
      }
    }
  }
  EXPECT_GT(found, 150);  // the comparison covered real paths
  std::printf("A* vs Dijkstra: %d paths equal, %d no-path cases agree\n", found, none);
}

TEST(GridPlanner, ClearClassesNeverAHang) {
  Grid g = empty_grid(40, 40);
  cv::line(g.cells, {20, 0}, {20, 39}, cv::Scalar(mapping::kOccupied), 1);  // a wall x = 2.05
  const Costmap m = build_costmap(g, {0.15, 3.0, true});
  GridPlanner planner({0.0, 0.0});
  EXPECT_EQ(planner.plan(m, {0.5, 0.5}, {3.5, 0.5}).status, PlanStatus::kNoPath);  // disconnected
  EXPECT_EQ(planner.plan(m, {2.05, 0.5}, {0.5, 0.5}).status, PlanStatus::kStartBlocked);
  EXPECT_EQ(planner.plan(m, {-1.0, 0.5}, {0.5, 0.5}).status, PlanStatus::kStartBlocked);
  EXPECT_EQ(planner.plan(m, {0.5, 0.5}, {2.1, 0.5}).status, PlanStatus::kGoalBlocked);  // clearance
  EXPECT_EQ(planner.plan(m, {0.5, 0.5}, {9.0, 0.5}).status, PlanStatus::kGoalBlocked);
  // Start == goal: a one-cell path.
  const GridPath same = planner.plan(m, {0.5, 0.5}, {0.52, 0.51});
  EXPECT_EQ(same.status, PlanStatus::kFound);
  EXPECT_EQ(same.cells.size(), 1u);
  EXPECT_EQ(same.length_m, 0.0);
  EXPECT_THROW(planner.plan(m, {NAN, 0.5}, {0.5, 0.5}), Error);
  // Empty map: the octile distance.
  const Costmap e = build_costmap(empty_grid(30, 30), {});
  const GridPath p = planner.plan(e, {0.05, 0.05}, {2.05, 1.05});
  EXPECT_NEAR(p.length_m, 0.1 * (10 + 10 * std::numbers::sqrt2), 1e-9);
  // Grid and cells of different size: an error, not a read out of bounds.
  Grid bad = empty_grid(10, 10);
  bad.geometry.cols = 11;
  EXPECT_THROW(build_costmap(bad, {}), Error);
  EXPECT_THROW(GridPlanner({-1.0, 0.0}), Error);
}

TEST(GridPlanner, SoftClearanceKeepsAwayAndUnknownPolicyHolds) {
  // A 3 m wide corridor with a pillar in the middle: the shortest path grazes it.
  Grid g = empty_grid(30, 60);
  cv::circle(g.cells, {30, 12}, 2, cv::Scalar(mapping::kOccupied), cv::FILLED);
  const Costmap m = build_costmap(g, {0.2, 3.0, true});
  const GridPath shortest = GridPlanner({0.0, 0.0}).plan(m, {0.5, 1.25}, {5.5, 1.25});
  const GridPath careful = GridPlanner({5.0, 0.0}).plan(m, {0.5, 1.25}, {5.5, 1.25});
  ASSERT_EQ(shortest.status, PlanStatus::kFound);
  ASSERT_EQ(careful.status, PlanStatus::kFound);
  EXPECT_LT(shortest.min_clearance_m, 0.35);
  EXPECT_GT(careful.min_clearance_m, shortest.min_clearance_m + 0.2);
  EXPECT_GT(careful.length_m, shortest.length_m);
  // Unknown band across the corridor: forbidden when not traversable, costed when it is.
  Grid u = empty_grid(30, 60);
  u.cells.colRange(28, 32).setTo(mapping::kUnknown);
  EXPECT_EQ(GridPlanner().plan(build_costmap(u, {0.2, 3.0, false}), {0.5, 1.5}, {5.5, 1.5}).status,
            PlanStatus::kNoPath);
  const Costmap through = build_costmap(u, {0.2, 3.0, true});
  const GridPath free_unknown = GridPlanner({0.0, 0.0}).plan(through, {0.5, 1.5}, {5.5, 1.5});
  const GridPath costly = GridPlanner({0.0, 2.0}).plan(through, {0.5, 1.5}, {5.5, 1.5});
  EXPECT_NEAR(free_unknown.cost, 5.0, 1e-9);
  EXPECT_NEAR(costly.cost, 5.0 + 2.0 * 0.4, 1e-9);  // 4 unknown cells entered, 0.1 m each
}

}  // namespace
}  // namespace visnav::planning
