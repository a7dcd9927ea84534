// The corridor approach's map and plan: the known layout rasterised where the boxes are, exact
// clearances, and a planned path that runs along the corridor's middle line (the report's
// control line), kept there by the costmap's inflation cost (controls: without it A* runs along
// the edge of the forbidden band; line-of-sight pruning before the B-spline cuts across).
#include "systems/ibvs_colour/corridor_approach.hpp"

#include <gtest/gtest.h>

#include "systems/ibvs_colour/ibvs_colour.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/scenario.hpp"

using namespace visnav;

namespace {

systems::Scenario corridor(std::vector<std::string> overrides = {}) {
  return systems::load_scenario(
      std::string(VISNAV_SOURCE_DIR) + "/scenarios/ibvs-colour-corridor.yaml", overrides);
}

const systems::ApproachConfig& approach_of(const systems::Scenario& s) {
  return systems::system_config<systems::IbvsConfig>(s).controller.approach.value();
}

/// Largest distance from the corridor's middle line over the straight parts of a path: the first
/// leg (y = 0, x in [0.5, 3.5]) and the second (x = 5, y in [1.5, 2.4]).
double max_off_middle(const std::vector<geometry::Pose2>& samples) {
  double worst = 0.0;
  for (const auto& p : samples) {
    if (p.x > 0.5 && p.x < 3.5 && p.y < 1.0) worst = std::max(worst, std::abs(p.y));
    if (p.y > 1.5 && p.y < 2.4 && p.x > 4.0) worst = std::max(worst, std::abs(p.x - 5.0));
  }
  return worst;
}

}  // namespace

TEST(CorridorApproach, RasterisedMapHasTheWalls) {
  const systems::Scenario s = corridor();
  const mapping::Grid g = systems::rasterise_world(s.world, 0.05);
  auto state = [&](double x, double y) {
    int r = 0, c = 0;
    EXPECT_TRUE(g.geometry.cell_of({x, y}, r, c));
    return g.cells.at<std::uint8_t>(r, c);
  };
  EXPECT_EQ(state(2.0, 0.0), mapping::kFree);        // the first leg's middle
  EXPECT_EQ(state(2.0, -0.65), mapping::kOccupied);  // its right wall
  EXPECT_EQ(state(2.0, 0.65), mapping::kOccupied);   // its left wall
  EXPECT_EQ(state(5.0, 3.0), mapping::kFree);        // the second leg
  EXPECT_EQ(state(5.65, 3.0), mapping::kOccupied);
  EXPECT_EQ(state(7.99, 0.0), mapping::kOccupied);  // the room's wall
  EXPECT_NEAR(systems::world_clearance(s.world, {2.0, 0.0}), 0.6, 1e-9);
  EXPECT_NEAR(systems::world_clearance(s.world, {5.0, 2.0}), 0.6, 1e-9);
  EXPECT_EQ(systems::world_clearance(s.world, {2.0, 0.65}), 0.0);
}

TEST(CorridorApproach, PlanFollowsTheMiddleLine) {
  const systems::Scenario s = corridor();
  const systems::CorridorApproach a(s, approach_of(s));
  ASSERT_EQ(a.grid_path().status, planning::PlanStatus::kFound);
  EXPECT_TRUE(a.smooth_path().spline);
  const double off = max_off_middle(a.smooth_path().samples);
  std::printf("planned path: %.2f m, %.1f s, min clearance %.3f m, off the middle line %.3f m\n",
              a.smooth_path().length_m, a.timed_path().duration(), a.smooth_path().min_clearance_m,
              off);
  EXPECT_LT(off, 0.05);
  EXPECT_GT(a.smooth_path().min_clearance_m, 0.3);  // the hard clearance holds along the spline
  // Control: without the inflation cost the shortest path cuts to the edge of the allowed band.
  systems::ApproachConfig shortest = approach_of(s);
  shortest.clearance_weight = 0.0;
  const systems::CorridorApproach b(s, shortest);
  const double min_grid_clearance = b.grid_path().min_clearance_m;
  std::printf("without inflation cost: grid path min clearance %.3f m\n", min_grid_clearance);
  EXPECT_LT(min_grid_clearance, 0.4);
  EXPECT_GT(a.grid_path().min_clearance_m, min_grid_clearance + 0.1);
  // Control: B-spline control points pruned by line of sight leave the middle line.
  systems::ApproachConfig pruned = approach_of(s);
  pruned.control_spacing_m = 0.0;
  const double pruned_off =
      max_off_middle(systems::CorridorApproach(s, pruned).smooth_path().samples);
  std::printf("pruned control points: off the middle line %.3f m\n", pruned_off);
  EXPECT_GT(pruned_off, 0.08);
}

TEST(CorridorApproach, BadApproachesAreErrors) {
  // The end inside a wall: no path (exit 2 before anything runs); unknown and missing keys.
  const systems::Scenario s = corridor({"controller.approach.end=[4.35, 3.0]"});
  EXPECT_THROW(systems::CorridorApproach(s, approach_of(s)), Error);
  EXPECT_THROW(corridor({"controller.approach.ends=[1, 1]"}), Error);
  EXPECT_THROW(corridor({"controller.approach.max_v=-1"}), Error);
}
