// Closed loop of "Nonholonomic epipolar visual servoing" (teach-by-showing homing): point mode
// (ideal projected points, sigma = 1 px) from the paper's start and from other starts, image mode
// from the paper's start, and the degenerate cases ending in a defined status.
#include <gtest/gtest.h>

#include <cmath>

#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::runtime;

namespace {

nlohmann::json run(const std::string& name, std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "run.video=false");
  const Scenario s =
      load_scenario(std::string(VISNAV_SOURCE_DIR) + "/scenarios/" + name + ".yaml", overrides);
  RunScenarioOptions o;
  o.write_outputs = false;
  return run_scenario(s, o).metrics;
}

void expect_at_goal(const nlohmann::json& m, double pos_m = 0.10, double head_deg = 2.0) {
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_LE(m["final"]["position_error_m"].get<double>(), pos_m) << m["final"].dump(2);
  EXPECT_LE(m["final"]["heading_error_deg"].get<double>(), head_deg) << m["final"].dump(2);
  EXPECT_TRUE(m["success"].get<bool>());
}

bool defined_final_status(const nlohmann::json& m) {
  const std::string s = m["status"];
  return s == "converged" || s == "failed" || s == "lost" || s == "timed_out";
}

}  // namespace

TEST(EpipolarHoming, PointModePaperStart) { expect_at_goal(run("epipolar-homing-points")); }

struct Start {
  double x, y, theta_deg;
};

class PointModeStart : public ::testing::TestWithParam<Start> {};

TEST_P(PointModeStart, ReachesTheGoal) {
  const Start s = GetParam();
  const auto m = run("epipolar-homing-points",
                     {fmt::format("robot.start.x={}", s.x), fmt::format("robot.start.y={}", s.y),
                      fmt::format("robot.start.theta_deg={}", s.theta_deg), "run.max_time=120"});
  expect_at_goal(m);
}

// Both sides, headings up to +-30 deg, distances 3 to 12 m.
INSTANTIATE_TEST_SUITE_P(Starts, PointModeStart,
                         ::testing::Values(Start{-12, 3, 20}, Start{-8, -2.5, -30},
                                           Start{-5, 1.5, 30}, Start{-3, -0.6, 10},
                                           Start{-6, 2.5, -25}, Start{-10, -3, 15}));

TEST(EpipolarHoming, PointModeSurvivesDroppedFrames) {
  expect_at_goal(run("epipolar-homing-points", {"faults.drop_probability=0.2"}));
}

TEST(EpipolarHoming, ImageModePaperStart) {
  // The scenario as shipped (supersample 2; KLT tracks, detection in a worker thread).
  expect_at_goal(run("epipolar-homing"));
}

TEST(EpipolarHoming, ImageModeWithTrackingPaperStart) {
  // Synchronous variant: SIFT re-detected in the loop every 10 frames, KLT between.
  expect_at_goal(run("epipolar-homing-tracking"));
}

TEST(EpipolarHoming, ImageModeWithTheDetectionWorkerIsReproducible) {
  // The default image mode detects in a worker thread; its results merge at a fixed frame, so
  // two runs are identical to the last bit whatever the threads' timing (6 s: 12 detections).
  const auto a = run("epipolar-homing", {"run.max_time=6"});
  const auto b = run("epipolar-homing", {"run.max_time=6"});
  EXPECT_EQ(a["final"].dump(), b["final"].dump());
  EXPECT_EQ(a["path_length_m"].get<double>(), b["path_length_m"].get<double>());
  EXPECT_GT(a["path_length_m"].get<double>(), 0.3);  // it did drive
  EXPECT_GE(a["epipolar"]["perception"]["detections"].get<double>(), 10.0);
}

TEST(EpipolarHoming, StartOnTheBaselineEndsDefined) {
  // e_c = e_t = 0: E is singular from the start; the alignment has nothing to do.
  const auto m = run("epipolar-homing-points", {"robot.start.y=0", "robot.start.theta_deg=0"});
  EXPECT_TRUE(defined_final_status(m)) << m.dump(2);
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
}

TEST(EpipolarHoming, PlanarSceneNeverClaimsSuccess) {
  // A single plane: F is not determined by the data (GRIC prefers H), so the epipoles steer the
  // robot wrong. Over seeds 1-4 (2026-12-15): seed 2 ends "lost" (too few matches) at 3.8 s;
  // seeds 1, 3, 4 wander (2.6-6.9 m) until the time limit: the degenerate-scene check runs only
  // before the approach starts (a known gap, docs/epipolar-servoing.md). What is asserted: it
  // never claims success, it names why it ended, and it does not drive off.
  for (int seed = 1; seed <= 4; ++seed) {
    const auto m = run("epipolar-homing-points",
                       {"world.planes=[{centre: [8.0, 0.0, 1.5], yaw_deg: 180, size: [12.0, 4.0]}]",
                        "run.max_time=30", "run.seed=" + std::to_string(seed)});
    const std::string status = m["status"];
    EXPECT_TRUE(status == "lost" || status == "failed" || status == "timed_out") << m.dump(2);
    EXPECT_FALSE(m["success"].get<bool>());
    EXPECT_FALSE(m.value("reason", std::string()).empty()) << m.dump(2);
    EXPECT_LT(m["path_length_m"].get<double>(), 10.0) << m.dump(2);
  }
}

TEST(EpipolarHoming, TooFewMatchesStopsSafely) {
  // Facing away from the scene: nothing matches; the robot must not drive off.
  const auto m = run("epipolar-homing-points", {"robot.start.theta_deg=180", "run.max_time=5"});
  EXPECT_EQ(m["status"], "lost") << m.dump(2);
  EXPECT_EQ(m["reason"], "too few matches") << m.dump(2);
  EXPECT_LT(m["path_length_m"].get<double>(), 0.05);
}

TEST(EpipolarHoming, PrincipalPointErrorDoesNotBecomeAForwardError) {
  // Assumed c_x 20 px off. One last-metre pass (the control case) fits the scale through a
  // de-rotation by the whole heading difference (13.5 deg) about the wrong centre: the scale is
  // biased by ~2 rho delta / f = 3 % and the robot stops ~30 cm past the goal (measured 31.9 cm).
  // The second pass, at rho ~ 0, removes it (measured -1.9 / -0.4 / +1.2 cm over seeds 1-3). The
  // lateral error (8.5-11.6 cm) comes from the approach's bearing, biased by delta / f.
  const auto one = run("epipolar-homing-principal-point", {"controller.scale_passes=1"});
  const auto two = run("epipolar-homing-principal-point");
  EXPECT_EQ(one["status"], "converged") << one.dump(2);
  EXPECT_EQ(two["status"], "converged") << two.dump(2);
  EXPECT_GT(one["final"]["goal_frame"]["forward_m"].get<double>(), 0.2) << one["final"].dump(2);
  EXPECT_LT(std::abs(two["final"]["goal_frame"]["forward_m"].get<double>()), 0.05)
      << two["final"].dump(2);
  EXPECT_LT(std::abs(two["final"]["goal_frame"]["left_m"].get<double>()), 0.15)
      << two["final"].dump(2);
  EXPECT_LE(two["final"]["heading_error_deg"].get<double>(), 2.0) << two["final"].dump(2);
}

TEST(EpipolarHoming, CameraOffsetCompensation) {
  // Over five noise seeds (one seed alone is not a measure: with seed 1 the plain run ends at
  // 0.8 cm and the compensated one at 5.5 cm; over seeds 1-5 the means are 5.1 and 2.7 cm).
  double plain_sum = 0.0, comp_sum = 0.0;
  for (int seed = 1; seed <= 5; ++seed) {
    const std::string s = "run.seed=" + std::to_string(seed);
    const auto plain = run("epipolar-homing-points", {"camera.mount.position=[0.3, 0.0, 0.5]", s});
    const auto comp = run("epipolar-homing-points", {"camera.mount.position=[0.3, 0.0, 0.5]",
                                                     "controller.compensate_offset=true", s});
    EXPECT_EQ(comp["status"], "converged") << comp.dump(2);
    EXPECT_LE(comp["final"]["position_error_m"].get<double>(), 0.10) << comp["final"].dump(2);
    plain_sum += plain["final"]["position_error_m"].get<double>();
    comp_sum += comp["final"]["position_error_m"].get<double>();
  }
  EXPECT_LT(comp_sum, 0.75 * plain_sum)
      << "mean plain " << plain_sum / 5 << " comp " << comp_sum / 5;
}
