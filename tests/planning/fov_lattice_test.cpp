// Synthesised shortest FOV paths against the brute-force lattice (fov_lattice.hpp).
//
// Every lattice path is FOV-feasible, so the lattice length is an upper bound on the optimum: our
// length must never exceed it (that would mean a shorter feasible path exists than our word's,
// i.e. a wrong word). The other way the gap is the lattice's discretisation error: it is largest
// where the optimum dips close to the landmark (rho ~ 0.1 m, a few cells, where the view cone
// turns fast), and shrinks with the cell: measured below (and in docs/fov-optimal-paths.md) at
// most 17 % at 2 cm cells, at most 3.5 % at 5 mm cells; the bounds asserted are 20 % and 5 %.
#include "visnav/planning/fov_lattice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "visnav/core/error.hpp"
#include "visnav/planning/fov_paths.hpp"

namespace visnav::planning {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

FovLatticeOptions lattice_options(double delta, double cell, double extent, int radius) {
  FovLatticeOptions o;
  o.half_fov_rad = delta;
  o.cell_m = cell;
  o.half_extent_m = extent;
  o.radius_cells = radius;
  return o;
}

// The grid of starts: every region, both sides of the feature-goal axis.
std::vector<Eigen::Vector2d> starts(const FovLattice& lattice) {
  std::vector<Eigen::Vector2d> out;
  for (double rho : {0.3, 0.6, 1.5, 2.2}) {
    for (double psi :
         {5.0, 20.0, 35.0, 60.0, 90.0, 135.0, 180.0, -5.0, -20.0, -35.0, -60.0, -90.0, -135.0}) {
      out.push_back(
          lattice.node(rho * Eigen::Vector2d(std::cos(psi * kDeg), std::sin(psi * kDeg))));
    }
  }
  return out;
}

// Prints the verification table of docs/fov-optimal-paths.md and checks both bounds.
TEST(FovLattice, SynthesisIsNeverLongerThanTheLatticeAndConvergesToIt) {
  const double delta = 30 * kDeg;
  const Eigen::Vector2d goal(1.0, 0.0);
  const FovLattice coarse(goal, lattice_options(delta, 0.02, 2.5, 12));
  const FovLattice fine(goal, lattice_options(delta, 0.005, 2.5, 16));
  FovPathOptions po;
  po.half_fov_rad = delta;
  std::printf(
      "| start (x, y) | region | word | ours (m) | lattice 2 cm (m) | lattice 5 mm (m) |"
      " excess 5 mm |\n|---|---|---|---|---|---|---|\n");
  double worst_coarse = 0.0, worst_fine = 0.0;
  std::vector<std::string> regions;
  for (const Eigen::Vector2d& s : starts(coarse)) {  // coarse nodes are fine nodes too
    const FovPath p = shortest_fov_path(s, goal, po);
    const double lc = coarse.distance(s), lf = fine.distance(s);
    std::printf("| (%.3f, %.3f) | %s | %s | %.4f | %.4f | %.4f | %+.2f %% |\n", s.x(), s.y(),
                p.region.c_str(), p.word.c_str(), p.length_m, lc, lf,
                100 * (lf - p.length_m) / p.length_m);
    EXPECT_LE(p.length_m, lc + 1e-9) << s.transpose() << " " << p.word;
    EXPECT_LE(p.length_m, lf + 1e-9) << s.transpose() << " " << p.word;
    worst_coarse = std::max(worst_coarse, (lc - p.length_m) / p.length_m);
    worst_fine = std::max(worst_fine, (lf - p.length_m) / p.length_m);
    regions.push_back(p.region);
  }
  std::printf("worst excess: %.2f %% (2 cm), %.2f %% (5 mm)\n", 100 * worst_coarse,
              100 * worst_fine);
  EXPECT_LT(worst_coarse, 0.20);
  EXPECT_LT(worst_fine, 0.05);
  EXPECT_LT(worst_fine, worst_coarse);  // the refinement converges towards our lengths
  for (const char* r :
       {"I", "I'", "II", "II'", "III", "III'", "IV", "V", "VI", "VII", "VIII", "VIII'"}) {
    EXPECT_NE(std::find(regions.begin(), regions.end(), r), regions.end()) << r;
  }
}

TEST(FovLattice, OtherFieldsOfView) {
  // Coarse only (fast): the hard bound (ours <= lattice) for a narrow and a wide view. No bound
  // the other way: at 15 degrees the optimum swings round the landmark at radii far below a cell.
  const Eigen::Vector2d goal(1.0, 0.0);
  for (double deg : {15.0, 50.0}) {
    const FovLattice lattice(goal, lattice_options(deg * kDeg, 0.02, 2.5, 12));
    FovPathOptions po;
    po.half_fov_rad = deg * kDeg;
    for (const Eigen::Vector2d& s : starts(lattice)) {
      const double lat = lattice.distance(s);
      const FovPath p = shortest_fov_path(s, goal, po);
      EXPECT_LE(p.length_m, lat + 1e-9) << deg << " " << s.transpose() << " " << p.word;
    }
  }
}

TEST(FovLattice, BehindTheLandmarkTheInfimumPassesThroughIt) {
  // Q on the far side of the feature: SL to the feature, a vanishing spiral swing, SL to P. The
  // infimum |Q| + |P| is approached, never reached; the lattice stays above it.
  const FovLattice lattice({1.0, 0.0}, lattice_options(30 * kDeg, 0.02, 2.5, 12));
  FovPathOptions po;
  po.half_fov_rad = 30 * kDeg;
  for (double rho : {0.3, 1.0, 2.2}) {
    const FovPath p = shortest_fov_path({-rho, 0.0}, {1.0, 0.0}, po);
    EXPECT_NEAR(p.length_m, rho + 1.0, 1e-3) << rho << " " << p.word;
    EXPECT_GT(p.length_m, rho + 1.0);
    EXPECT_GT(lattice.distance({-rho, 0.0}), rho + 1.0);
  }
}

TEST(FovLattice, StraightLineNeighboursOnly) {
  // Control: with the view cone at almost 90 degrees nothing constrains the path, and the lattice
  // returns the octile-like straight-line distance within its angular resolution.
  const FovLattice lattice({1.0, 0.0}, lattice_options(89.9 * kDeg, 0.02, 2.0, 12));
  const Eigen::Vector2d s = lattice.node({1.6, 1.2});
  EXPECT_NEAR(lattice.distance(s), (s - Eigen::Vector2d(1, 0)).norm(), 1e-9);
  EXPECT_THROW(FovLattice({0.0, 0.0}, lattice_options(0.5, 0.02, 2.0, 12)), Error);
  EXPECT_THROW(lattice.distance({5.0, 0.0}), Error);
}

}  // namespace
}  // namespace visnav::planning
