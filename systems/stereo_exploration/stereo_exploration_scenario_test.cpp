// The stereo-exploration system end to end: on two generated fields (seeds 1 and 10) the robot,
// knowing only its stereo pair, wheels and one sample image, finds the ball without collision;
// the field changes with the seed; its sections are parsed strictly.
#include <gtest/gtest.h>

#include <filesystem>

#include "systems/stereo_exploration/stereo_exploration.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::runtime;
namespace fs = std::filesystem;

namespace {

TEST(StereoExplorationScenario, FindsTheBallWithoutCollisionOnTwoFields) {
  std::vector<double> ball_x;
  // Seed 4's ball is found in the first turn on the spot (3 s, nothing planned or explored):
  // seed 10 explores and approaches (found at 24.4 s, 2026-12-24).
  for (int seed : {1, 10}) {
    const fs::path out =
        fs::temp_directory_path() / ("visnav_explore_test_" + std::to_string(seed));
    fs::remove_all(out);
    const Scenario s =
        load_scenario("stereo-explore", {"run.seed=" + std::to_string(seed), "run.video=false"});
    RunScenarioOptions o;
    o.out_dir = out.string();
    const nlohmann::json m = run_scenario(s, o).metrics;
    std::printf("seed %d: %s\n", seed, m["exploration"].dump().c_str());
    EXPECT_EQ(m["status"], "converged") << m.dump(2);
    EXPECT_TRUE(m["found"].get<bool>());
    EXPECT_TRUE(m["success"].get<bool>());
    EXPECT_EQ(m["collisions"], 0);
    EXPECT_GT(m["min_clearance_m"].get<double>(), 0.25);
    // Measured 2026-12-24: 0.06 m (seed 1) and 0.25 m (seed 10, first seen from 5.9 m).
    EXPECT_LT(m["object_position_error_m"].get<double>(), 0.6);
    EXPECT_GT(m["explored_area_m2"].get<double>(), 20.0);
    EXPECT_LT(m["odometry_drift_percent"].get<double>(), 2.0);
    EXPECT_TRUE(m["map"].contains("occupied_iou"));
    EXPECT_TRUE(fs::exists(out / "exploration.svg"));
    ball_x.push_back(m["exploration"]["ball"][0].get<double>());
    fs::remove_all(out);
  }
  EXPECT_NE(ball_x[0], ball_x[1]);  // the seed moves the ball
}

TEST(StereoExplorationScenario, StrictSections) {
  EXPECT_THROW(load_scenario("stereo-explore", {"controller.clearence_m=0.3"}), visnav::Error);
  EXPECT_THROW(load_scenario("stereo-explore", {"controller.area_max=[-6, -7]"}), visnav::Error);
  EXPECT_THROW(load_scenario("stereo-explore", {"controller.type=waypoints"}), visnav::Error);
  EXPECT_THROW(load_scenario("stereo-explore", {"world.type=room"}), visnav::Error);
  EXPECT_NO_THROW(load_scenario("stereo-explore", {"controller.clearance_m=0.3"}));
}

}  // namespace
