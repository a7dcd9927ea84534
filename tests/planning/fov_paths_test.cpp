// Extremals, arc lengths, synthesis and FOV feasibility of the shortest FOV paths.
#include "visnav/planning/fov_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

Eigen::Vector2d at(double rho, double psi_deg) {
  return rho * Eigen::Vector2d(std::cos(psi_deg * kDeg), std::sin(psi_deg * kDeg));
}

// Bearing of the landmark (origin) from a pose, wrapped to (-pi, pi].
double bearing(const Eigen::Vector2d& x, double theta) {
  return std::remainder(std::atan2(-x.y(), -x.x()) - theta, 2 * kPi);
}

TEST(FovSpiral, ArcLengthMatchesNumericIntegration) {
  for (double delta_deg : {10.0, 30.0, 60.0, 85.0}) {
    const double d = delta_deg * kDeg, t = std::tan(d);
    for (int s : {-1, 1}) {
      // rho(psi) = rho1 exp(-s (psi - psi1) cot Delta): integrate |dr| along psi (midpoint rule).
      const double rho1 = 2.0, rho2 = 0.3;
      const double psi_end = -s * std::log(rho2 / rho1) * t;
      const int n = 200000;
      double len = 0.0;
      Eigen::Vector2d prev = at(rho1, 0.0);
      for (int i = 1; i <= n; ++i) {
        const double psi = psi_end * i / n;
        const Eigen::Vector2d x =
            rho1 * std::exp(-s * psi / t) * Eigen::Vector2d(std::cos(psi), std::sin(psi));
        len += (x - prev).norm();
        prev = x;
      }
      EXPECT_NEAR(prev.norm(), rho2, 1e-9);
      EXPECT_NEAR(len, spiral_arc_length(rho1, rho2, d), 1e-6 * len) << delta_deg << " " << s;
      // Control: the same radii on a straight radial line are shorter by cos(Delta).
      EXPECT_GT(spiral_arc_length(rho1, rho2, d), (rho1 - rho2) * (1 + 1e-3));
    }
  }
}

TEST(FovSegment, ExactTestMatchesDenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const double d = 30 * kDeg;
  int feasible = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
    const Eigen::Vector2d dir = (b - a).normalized();
    // Dense sampling: every point must see the origin within Delta of +dir (forward) or -dir.
    bool fwd = true, back = true;
    for (int i = 0; i <= 2000; ++i) {
      const Eigen::Vector2d x = a + (b - a) * (i / 2000.0);
      fwd = fwd && std::abs(bearing(x, std::atan2(dir.y(), dir.x()))) <= d;
      back = back && std::abs(bearing(x, std::atan2(-dir.y(), -dir.x()))) <= d;
    }
    const bool exact = straight_segment_in_fov(a, b, Eigen::Vector2d::Zero(), d);
    feasible += exact;
    EXPECT_EQ(exact, fwd || back) << a.transpose() << " -> " << b.transpose();
  }
  EXPECT_GT(feasible, 100);  // both outcomes are exercised
}

TEST(FovPath, StraightLineRegionsMatchSegmentFeasibility) {
  // Region I U I' (word SL) is exactly where the straight segment to the goal stays in view.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  FovPathOptions o;
  o.half_fov_rad = 30 * kDeg;
  const Eigen::Vector2d goal(1.0, 0.0);
  int in_sl = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector2d q(u(rng), u(rng));
    const FovPath p = shortest_fov_path(q, goal, o);
    const bool sl = straight_segment_in_fov(q, goal, Eigen::Vector2d::Zero(), o.half_fov_rad);
    EXPECT_EQ(p.word == "SL", sl) << q.transpose() << " " << p.word;
    if (sl) {
      ++in_sl;
      EXPECT_NEAR(p.length_m, (q - goal).norm(), 1e-12);
      EXPECT_EQ(p.region, q.norm() > 1.0 ? "I" : "I'");  // lens I' lies inside |q| < rho_P
    }
  }
  EXPECT_GT(in_sl, 10);
}

TEST(FovPath, RegionsOfTheChapter) {
  FovPathOptions o;
  o.half_fov_rad = 30 * kDeg;
  const Eigen::Vector2d goal(1.0, 0.0);
  struct Case {
    Eigen::Vector2d start;
    const char* region;
    const char* word;
  };
  for (const Case& c :
       {Case{at(2.5, 5), "I", "SL"}, Case{at(0.5, 5), "I'", "SL"},
        Case{at(3.5, 35), "III", "SL-T1_P"}, Case{at(3.5, -35), "III'", "SL-T2_P"},
        Case{at(0.6, 15), "II", "T2-SL"}, Case{at(0.6, -15), "II'", "T1-SL"},
        Case{at(1.5, 45), "V", "T1*T2_P"}, Case{at(1.5, -45), "IV", "T2*T1_P"},
        Case{at(2.5, 90), "VII", "SL-T1*T2_P"}, Case{at(2.5, -90), "VI", "SL-T2*T1_P"},
        Case{at(0.3, 90), "II", "T1*T2-SL"}, Case{at(0.3, -90), "II'", "T2*T1-SL"}}) {
    const FovPath p = shortest_fov_path(c.start, goal, o);
    EXPECT_EQ(p.region, c.region) << c.start.transpose();
    EXPECT_EQ(p.word, c.word) << c.start.transpose();
  }
}

TEST(FovPath, SamplesStayInViewAreDenseAndJoinStartToGoal) {
  for (double delta_deg : {15.0, 30.0, 60.0}) {
    FovPathOptions o;
    o.half_fov_rad = delta_deg * kDeg;
    o.landmark = Eigen::Vector2d(0.5, -1.0);  // world frame: landmark and goal anywhere
    const Eigen::Vector2d goal = o.landmark + Eigen::Vector2d(-0.6, 0.8);
    for (double rho : {0.2, 0.7, 1.4, 3.0}) {
      for (double psi = -180; psi < 180; psi += 30) {
        const Eigen::Vector2d q = o.landmark + at(rho, psi + 127.0);
        const FovPath p = shortest_fov_path(q, goal, o);
        ASSERT_GE(p.samples.size(), 2u);
        EXPECT_LT((p.samples.front().head<2>() - q).norm(), 1e-9);
        EXPECT_LT((p.samples.back().head<2>() - goal).norm(), 1e-8);
        EXPECT_LE(max_feature_bearing(p.samples, o.landmark), o.half_fov_rad + 1e-7);
        double along = 0.0, gap = 0.0;
        for (std::size_t i = 1; i < p.samples.size(); ++i) {
          const double step = (p.samples[i] - p.samples[i - 1]).head<2>().norm();
          along += step;
          gap = std::max(gap, step);
          // Motion is along the heading (forward or backward): no sideways slip. The chord is
          // compared with the mean heading of its ends (second-order exact on a curve).
          const double turn = std::remainder(p.samples[i].z() - p.samples[i - 1].z(), 2 * kPi);
          if (step > 1e-9 && std::abs(turn) < 0.2) {
            const Eigen::Vector2d dir = (p.samples[i] - p.samples[i - 1]).head<2>() / step;
            const double th = p.samples[i - 1].z() + 0.5 * turn;
            EXPECT_GT(std::abs(dir.dot(Eigen::Vector2d(std::cos(th), std::sin(th)))),
                      std::cos(0.02));
          }
        }
        EXPECT_LE(gap, 0.01);
        EXPECT_NEAR(along, p.length_m, 2e-4 * p.length_m + 1e-9);
        double arcs = 0.0;
        for (const FovArc& a : p.arcs) arcs += a.length;
        EXPECT_NEAR(arcs, p.length_m, 1e-12);
        EXPECT_GE(p.length_m, (q - goal).norm() - 1e-12);  // never beats the straight line
      }
    }
  }
}

TEST(FovPath, MirrorStartMirrorsRegionAndKeepsLength) {
  FovPathOptions o;
  o.half_fov_rad = 25 * kDeg;
  const Eigen::Vector2d goal(2.0, 0.0);
  for (double rho : {0.4, 1.2, 3.0, 5.0}) {
    for (double psi : {10.0, 40.0, 80.0, 120.0, 160.0}) {
      const FovPath a = shortest_fov_path(at(rho, psi), goal, o);
      const FovPath b = shortest_fov_path(at(rho, -psi), goal, o);
      EXPECT_NEAR(a.length_m, b.length_m, 1e-7 * a.length_m);
      const std::map<std::string, std::string> mirror = {
          {"I", "I"},  {"I'", "I'"},  {"II", "II'"},    {"III", "III'"},
          {"V", "IV"}, {"VII", "VI"}, {"VIII", "VIII'"}};
      if (a.region.starts_with("VIII")) {
        // Behind the feature the swing round it costs ~nothing either way: either side may win.
        EXPECT_TRUE(b.region.starts_with("VIII")) << b.region;
        continue;
      }
      ASSERT_TRUE(mirror.count(a.region)) << a.region << " " << a.word << " " << rho << " " << psi;
      EXPECT_EQ(mirror.at(a.region), b.region) << rho << " " << psi;
    }
  }
}

TEST(FovPath, ReversedProblemHasTheSameLength) {
  // Paths are reversible, so Q -> P and P -> Q (same landmark) are equally long.
  FovPathOptions o;
  o.half_fov_rad = 30 * kDeg;
  for (const auto& [q, p] :
       {std::pair{at(0.4, 100), at(1, 0)}, {at(2, 70), at(0.7, -20)}, {at(3, 170), at(1.5, 10)}}) {
    EXPECT_NEAR(shortest_fov_path(q, p, o).length_m, shortest_fov_path(p, q, o).length_m, 1e-6);
  }
}

TEST(FovPath, BadInputIsAnError) {
  FovPathOptions o;
  const Eigen::Vector2d goal(1, 0);
  EXPECT_THROW(shortest_fov_path({0, 0}, goal, o), Error);
  EXPECT_THROW(shortest_fov_path({1, 1}, {0, 0}, o), Error);
  EXPECT_THROW(shortest_fov_path({NAN, 1}, goal, o), Error);
  for (double d : {0.0, -0.1, kPi / 2, 2.0, std::nan("")}) {
    o.half_fov_rad = d;
    EXPECT_THROW(shortest_fov_path({2, 1}, goal, o), Error) << d;
  }
  o.half_fov_rad = 0.3;
  EXPECT_EQ(shortest_fov_path(goal, goal, o).length_m, 0.0);  // control: start at the goal
}

}  // namespace
}  // namespace visnav::planning
