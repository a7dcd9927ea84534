// The corridor scenario end to end on rendered (distorted, then undistorted) images: a planned
// approach along the corridor on odometry, the handover where the target is seen, the colour
// servo to below a pixel, and never nearer a wall than the robot's radius.
#include <gtest/gtest.h>

#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::runtime;

TEST(IbvsCorridor, ApproachThenServoConvergesWithoutCollision) {
  const Scenario s = load_scenario(
      std::string(VISNAV_SOURCE_DIR) + "/scenarios/ibvs-colour-corridor.yaml", {"run.video=false"});
  RunScenarioOptions o;
  o.write_outputs = false;
  const auto m = run_scenario(s, o).metrics;
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_TRUE(m["success"].get<bool>());
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 1.0);
  EXPECT_LT(m["final"]["position_error_m"].get<double>(), 0.05);
  const auto& a = m["approach"];
  EXPECT_TRUE(a["handed_over"].get<bool>());
  EXPECT_FALSE(a["collision"].get<bool>());
  EXPECT_GT(a["min_clearance_m"].get<double>(), 0.25);
  EXPECT_LT(a["handover_error_m"].get<double>(), 0.15);
  // The target is around the corner: the handover cannot come before the second leg.
  EXPECT_GT(a["handover_pose"]["y"].get<double>(), 2.0);
  EXPECT_GT(a["approach_time_s"].get<double>(), 20.0);
}
