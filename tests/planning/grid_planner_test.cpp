#include "visnav/planning/grid_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <queue>
#include <random>

#include "grid_test_maps.hpp"
#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

using mapping::Grid;

// Independent reference: Dijkstra over the same move model (8-connected, no corner cutting,
// step = length x (1 + w cost / 252 + u [unknown])), a binary heap, no heuristic, no
// tie-breaking, no buffer reuse.
double dijkstra_cost(const Costmap& m, Eigen::Vector2i s, Eigen::Vector2i t, double w,
                     double u_cost = 0.0) {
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
                            m.geometry.resolution_m *
                            (1.0 + w / 252.0 * m.cost.at<uint8_t>(nr, nc) +
                             u_cost * m.unknown.at<uint8_t>(nr, nc));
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

// Cell-for-cell equality of every layer (distances too: the same floats, not nearly).
void expect_same_costmap(const Costmap& a, const Costmap& b, const std::string& what) {
  EXPECT_EQ(cv::countNonZero(a.cost != b.cost), 0) << what;
  EXPECT_EQ(cv::countNonZero(a.unknown != b.unknown), 0) << what;
  EXPECT_EQ(cv::countNonZero(a.distance_m != b.distance_m), 0) << what;
}

TEST(Costmap, CapAtTheInfluenceRadiusLeavesTheCostUnchanged) {
  for (unsigned seed = 0; seed < 6; ++seed) {
    Grid g = test::random_blob_grid(90, 110, 0.05, 12, 40 + seed);
    for (const double k : {0.0, 1.5, 3.0, 12.0}) {
      CostmapOptions o;
      o.clearance_m = 0.1;
      o.cost_decay_per_m = k;
      const Costmap exact = build_costmap(g, o);
      o.max_distance_m = influence_radius_m(o);
      const Costmap capped = build_costmap(g, o);
      EXPECT_EQ(cv::countNonZero(exact.cost != capped.cost), 0) << "seed " << seed << " k " << k;
      cv::Mat expected;
      cv::min(exact.distance_m, static_cast<float>(o.max_distance_m), expected);
      EXPECT_EQ(cv::countNonZero(expected != capped.distance_m), 0);
      // Control: a cap below the influence radius does change costs (when k > 0).
      if (k > 0.0) {
        o.max_distance_m = o.clearance_m + 0.2 * (influence_radius_m(o) - o.clearance_m);
        EXPECT_GT(cv::countNonZero(exact.cost != build_costmap(g, o).cost), 0)
            << "seed " << seed << " k " << k;
      }
    }
  }
  // The cost formula itself, through the table: 252 exp(-k (d - clearance)) at d = 0.5 m.
  Grid one = empty_grid(21, 21);
  one.cells.at<uint8_t>(10, 10) = mapping::kOccupied;
  const Costmap m = build_costmap(one, {0.1, 2.0, true});
  EXPECT_EQ(m.cost.at<uint8_t>(13, 14), std::lround(252.0 * std::exp(-2.0 * 0.4)));
  EXPECT_EQ(build_costmap(one, {0.1, 0.0, true}).cost.at<uint8_t>(13, 14), 252);
  EXPECT_THROW(build_costmap(one, {0.3, 3.0, true, 0.2}), Error);  // cap below the clearance
}

// update_costmap after random edits (obstacles added and removed, unknown cells, windows at the
// border or outside) equals a full rebuild, over several chained updates of the same costmap.
TEST(Costmap, IncrementalUpdateEqualsFullRebuild) {
  std::mt19937 rng(3);
  int updates = 0, changed_far = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int rows = 80 + 7 * trial, cols = 130 - 5 * trial;
    Grid g = test::random_blob_grid(rows, cols, 0.05, 30, 500 + trial);
    CostmapOptions o;
    o.clearance_m = 0.05 * (trial % 4);
    o.cost_decay_per_m = trial % 3 == 0 ? 0.0 : 2.0 + trial;
    o.unknown_traversable = trial % 2 == 0;
    // Usually the influence radius; sometimes a smaller cap (still exact for distance_m).
    o.max_distance_m =
        trial % 4 == 3 ? std::max(o.clearance_m, 0.3) : influence_radius_m(o);
    Costmap m = build_costmap(g, o);
    for (int step = 0; step < 6; ++step) {
      std::uniform_int_distribution<int> rr(-10, rows - 5), cc(-10, cols - 5), size(3, 30);
      const cv::Rect changed(cc(rng), rr(rng), size(rng), size(rng));
      const cv::Rect inside = changed & cv::Rect(0, 0, cols, rows);
      const cv::Mat before = g.cells.clone();
      if (!inside.empty()) {
        cv::Mat w = g.cells(inside);
        // Remove what was there, then new obstacles and unknown cells inside the window.
        w.setTo(mapping::kFree, w == mapping::kOccupied);
        std::uniform_int_distribution<int> wr(0, inside.height - 1), wc(0, inside.width - 1);
        for (int k = 0; k < 4; ++k) {
          const uint8_t state = k % 2 ? mapping::kOccupied : mapping::kUnknown;
          cv::circle(w, {wc(rng), wr(rng)}, 1 + k, cv::Scalar(state), cv::FILLED);
        }
      }
      const CostmapUpdate u = update_costmap(m, g, changed);
      const Costmap full = build_costmap(g, o);
      expect_same_costmap(m, full, fmt::format("trial {} step {}", trial, step));
      ++updates;
      // Every edited cell was rewritten; the edit reached cells outside the window itself (the
      // margin was needed).
      cv::Mat edited = g.cells != before;
      if (!u.written.empty()) edited(u.written).setTo(0);
      EXPECT_EQ(cv::countNonZero(edited), 0);
      EXPECT_TRUE((u.recomputed & u.written) == u.written);
      if (!inside.empty()) {
        cv::Mat diff = full.cost != build_costmap(Grid{g.geometry, before}, o).cost;
        diff(inside).setTo(0);
        changed_far += cv::countNonZero(diff) > 0;
      }
      // The same grid again: nothing differs, nothing written.
      EXPECT_TRUE(update_costmap(m, g, changed).written.empty());
    }
  }
  EXPECT_EQ(updates, 72);
  EXPECT_GT(changed_far, 20);  // most edits changed costs beyond their own window
  // An infinite cap: no window bounds a change's reach.
  Grid g = empty_grid(20, 20);
  Costmap m = build_costmap(g, {});
  EXPECT_THROW(update_costmap(m, g, cv::Rect(2, 2, 3, 3)), Error);
  // A grid of another size is refused, not read out of bounds.
  CostmapOptions o;
  o.max_distance_m = 1.0;
  Costmap small = build_costmap(g, o);
  EXPECT_THROW(update_costmap(small, empty_grid(21, 20), cv::Rect(2, 2, 3, 3)), Error);
  Grid moved = g;
  moved.geometry.origin.x() += 1.0;  // the same size elsewhere: another grid
  EXPECT_THROW(update_costmap(small, moved, cv::Rect(2, 2, 3, 3)), Error);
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

// The bucket queue's width and ring depend on the weights: large weights (wide buckets, more
// re-expansions), unknown costs, larger grids with long detours; one planner reused throughout
// (its stamps and buckets carried over between maps of different sizes).
TEST(GridPlanner, OptimalAgainstDijkstraAcrossWeightsAndUnknownCosts) {
  std::mt19937 rng(11);
  GridPlanner reused;
  int found = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const int rows = 50 + 20 * (trial % 4), cols = 120 - 10 * (trial % 3);
    Grid g = test::random_blob_grid(rows, cols, 0.05, 40, 300 + trial);
    // Unknown patches (traversable, charged u per metre).
    for (int k = 0; k < 4; ++k) {
      std::uniform_int_distribution<int> rr(0, rows - 10), cc(0, cols - 10);
      g.cells(cv::Rect(cc(rng), rr(rng), 9, 9)).setTo(mapping::kUnknown);
    }
    CostmapOptions co;
    co.clearance_m = 0.05 * (trial % 3);
    const Costmap m = build_costmap(g, co);
    std::uniform_int_distribution<int> pr(0, rows - 1), pc(0, cols - 1);
    for (const auto& [w, u] : {std::pair{0.0, 0.0}, std::pair{1.0, 0.0}, std::pair{0.0, 3.0},
                               std::pair{7.5, 1.0}, std::pair{1e4, 0.0}}) {
      GridPlanner planner({w, u});
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2i s(pr(rng), pc(rng)), t(pr(rng), pc(rng));
        if (!m.allowed(s.x(), s.y()) || !m.allowed(t.x(), t.y())) continue;
        const double ref = dijkstra_cost(m, s, t, w, u);
        const GridPath p = planner.plan(m, m.geometry.cell_centre(s.x(), s.y()),
                                        m.geometry.cell_centre(t.x(), t.y()));
        if (std::isinf(ref)) {
          EXPECT_EQ(p.status, PlanStatus::kNoPath);
          continue;
        }
        ASSERT_EQ(p.status, PlanStatus::kFound) << "trial " << trial << " w " << w;
        ++found;
        EXPECT_NEAR(p.cost, ref, 1e-9 * std::max(1.0, ref)) << "trial " << trial << " w " << w;
        // The reported cost is the sum of the path's own steps.
        double sum = 0.0;
        for (std::size_t i = 1; i < p.cells.size(); ++i) {
          const Eigen::Vector2i& b = p.cells[i];
          const bool diagonal = (b - p.cells[i - 1]).cwiseAbs().sum() == 2;
          sum += (diagonal ? std::numbers::sqrt2 : 1.0) * 0.05 *
                 (1.0 + w / 252.0 * m.cost.at<uint8_t>(b.x(), b.y()) +
                  u * m.unknown.at<uint8_t>(b.x(), b.y()));
        }
        EXPECT_NEAR(sum, p.cost, 1e-9 * std::max(1.0, ref));
        const GridPath again = reused.plan(m, m.geometry.cell_centre(s.x(), s.y()),
                                           m.geometry.cell_centre(t.x(), t.y()));
        ASSERT_EQ(again.status, PlanStatus::kFound);
        EXPECT_NEAR(again.cost, dijkstra_cost(m, s, t, 1.0), 1e-9 * std::max(1.0, ref));
      }
    }
  }
  EXPECT_GT(found, 150);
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
