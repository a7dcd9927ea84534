#include "visnav/planning/path_smoothing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "grid_test_maps.hpp"
#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

bool samples_free(const Costmap& m, const SmoothPath& s) {
  for (const geometry::Pose2& p : s.samples) {
    int r, c;
    if (!m.geometry.cell_of({p.x, p.y}, r, c) || !m.allowed(r, c)) return false;
  }
  return true;
}

TEST(PathSmoothing, SmoothedPathStaysFreeWhereTheRawPathWas) {
  std::mt19937 rng(3);
  int paths = 0, splines = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const mapping::Grid g = test::random_blob_grid(80, 80, 0.05, 30, 200 + trial);
    const Costmap m = build_costmap(g, {0.15, 3.0, true});
    std::uniform_real_distribution<double> u(0.1, 3.9);
    GridPlanner planner({1.0, 0.0});
    for (int k = 0; k < 4; ++k) {
      const GridPath p = planner.plan(m, {u(rng), u(rng)}, {u(rng), u(rng)});
      if (p.status != PlanStatus::kFound || p.cells.size() < 3) continue;
      ++paths;
      const std::vector<Eigen::Vector2d> kept = prune_path(m, p);
      for (std::size_t i = 1; i < kept.size(); ++i) EXPECT_TRUE(segment_is_free(m, kept[i - 1], kept[i]));
      const SmoothPath s = smooth_path(m, p, {0.02, 20});
      splines += s.spline;
      EXPECT_TRUE(samples_free(m, s)) << "trial " << trial;
      EXPECT_NEAR(s.samples.front().x, p.points.front().x(), 1e-9);
      EXPECT_NEAR(s.samples.back().y, p.points.back().y(), 1e-9);
      EXPECT_LE(s.length_m, p.length_m + 1e-9);  // never longer than the staircase
      EXPECT_GE(s.min_clearance_m, 0.15 - 1e-6);
      for (std::size_t i = 1; i < s.samples.size(); ++i) {
        EXPECT_LE(std::hypot(s.samples[i].x - s.samples[i - 1].x, s.samples[i].y - s.samples[i - 1].y),
                  0.02 + 1e-9);
      }
    }
  }
  EXPECT_GT(paths, 40);
  EXPECT_GT(splines, paths * 9 / 10);  // the polyline fallback is the exception
  std::printf("smoothing: %d paths, %d B-splines, %d polyline fallbacks\n", paths, splines,
              paths - splines);
}

TEST(PathSmoothing, CornerIsRoundedAndShorter) {
  // An L-shaped corridor 1 m wide.
  mapping::Grid g;
  g.geometry = {0.05, {0.0, 0.0}, 80, 80};
  g.cells = cv::Mat(80, 80, CV_8U, cv::Scalar(mapping::kOccupied));
  g.cells(cv::Rect(0, 0, 80, 20)).setTo(mapping::kFree);   // along x, y in [0, 1)
  g.cells(cv::Rect(60, 0, 20, 80)).setTo(mapping::kFree);  // along y, x in [3, 4)
  const Costmap m = build_costmap(g, {0.2, 3.0, true});
  const GridPath p = GridPlanner({3.0, 0.0}).plan(m, {0.3, 0.5}, {3.5, 3.7});
  ASSERT_EQ(p.status, PlanStatus::kFound);
  const SmoothPath s = smooth_path(m, p);
  EXPECT_TRUE(s.spline);
  EXPECT_TRUE(samples_free(m, s));
  EXPECT_LT(s.length_m, p.length_m);
  double max_k = 0.0;
  for (double k : s.curvature) max_k = std::max(max_k, std::abs(k));
  EXPECT_LT(max_k, 10.0);  // no kinks: a staircase would have unbounded turning per metre
  EXPECT_GT(max_k, 0.3);   // but it does turn the corner
}

TEST(TimedPath, RespectsSpeedAccelerationAndCurvatureLimits) {
  SmoothPath s;
  // A quarter circle of radius 1 m between two straight metres.
  for (int i = 0; i <= 300; ++i) {
    const double d = i * 0.01;
    geometry::Pose2 p;
    double k = 0.0;
    if (d < 1.0) {
      p = {d, 0.0, 0.0};
    } else if (d < 1.0 + M_PI / 2) {
      const double a = d - 1.0;
      p = {1.0 + std::sin(a), 1.0 - std::cos(a), a};
      k = 1.0;
    } else {
      p = {2.0, 1.0 + (d - 1.0 - M_PI / 2), M_PI / 2};
    }
    s.samples.push_back(p);
    s.curvature.push_back(k);
  }
  SpeedProfileOptions o{0.5, 0.4, 0.1};
  const TimedPath t(s, o);
  EXPECT_EQ(t.speeds().front(), 0.0);
  EXPECT_EQ(t.speeds().back(), 0.0);
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    EXPECT_LE(t.speeds()[i], 0.5 + 1e-12);
    EXPECT_LE(t.speeds()[i] * t.speeds()[i] * s.curvature[i], 0.1 + 1e-9);
  }
  // Sampled in time: speed changes at most max_accel dt (plus interpolation slack).
  double prev_v = 0.0;
  for (double tt = 0.0; tt <= t.duration(); tt += 0.05) {
    const ReferenceState r = t.at(tt);
    EXPECT_LE(std::abs(r.v - prev_v), 0.4 * 0.05 * 1.05 + 1e-9);
    EXPECT_NEAR(r.omega, r.v * (r.s > 1.0 && r.s < 1.0 + M_PI / 2 ? 1.0 : 0.0), 0.35);
    prev_v = r.v;
  }
  EXPECT_EQ(t.at(t.duration() + 1.0).v, 0.0);
  EXPECT_NEAR(t.at(1e9).pose.y, 1.0 + (3.0 - 1.0 - M_PI / 2), 1e-9);
  EXPECT_THROW(TimedPath(SmoothPath{}, o), Error);
}

}  // namespace
}  // namespace visnav::planning
