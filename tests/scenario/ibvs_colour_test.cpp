// Closed loop on rendered images: the three cases of "Set-Point Control of a Mobile Robot with
// Real-Time Visual Servoing" (target left, ahead, right) converge; the lateral-offset case shows
// the residual that a two-input robot cannot remove (Brockett).
#include <gtest/gtest.h>

#include "visnav/app/run_scenario.hpp"

using namespace visnav::app;

namespace {

nlohmann::json run(const std::string& name, std::vector<std::string> overrides = {}) {
  overrides.push_back("run.video=false");
  const Scenario s =
      load_scenario(std::string(VISNAV_SOURCE_DIR) + "/scenarios/" + name + ".yaml", overrides);
  RunScenarioOptions o;
  o.write_outputs = false;
  return run_scenario(s, o).metrics;
}

}  // namespace

class PaperCase : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperCase, ConvergesBelowOnePixel) {
  const auto m = run(GetParam());
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_TRUE(m["success"].get<bool>());
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 1.0);
  EXPECT_LT(m["final"]["position_error_m"].get<double>(), 0.05);
  EXPECT_LT(m["final"]["heading_error_deg"].get<double>(), 3.0);
}

INSTANTIATE_TEST_SUITE_P(IbvsColour, PaperCase,
                         ::testing::Values("ibvs-colour-left", "ibvs-colour-ahead",
                                           "ibvs-colour-right"));

TEST(IbvsColour, LateralOffsetLeavesResidual) {
  // The robot starts 0.3 m to the side of the goal, facing the poster. No (v, omega) law can
  // reach the goal pose along the poster's normal from there; IBVS settles where N^T e = 0.
  const auto m = run("ibvs-colour-lateral");
  EXPECT_EQ(m["status"], "failed") << m.dump(2);
  EXPECT_EQ(m["reason"], "stalled") << m.dump(2);
  EXPECT_FALSE(m["success"].get<bool>());
  EXPECT_GT(m["final"]["feature_error_px"].get<double>(), 1.0);
  EXPECT_GT(m["final"]["position_error_m"].get<double>(), 0.1);
}

TEST(IbvsColour, ConvergesWithCameraLatency) {
  // Two frames (0.1 s) of camera latency: the loop still converges, a little later.
  const auto m = run("ibvs-colour-ahead", {"camera.latency_frames=2"});
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 1.0);
}

TEST(IbvsColour, ApparentSizeDepthWithoutRangeFinder) {
  // No range finder: depth from the square's known side and its apparent size.
  const auto m = run("ibvs-colour-left", {"controller.depth=apparent_size"});
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 1.0);
}

TEST(IbvsColour, SameSeedSameRun) {
  const auto a = run("ibvs-colour-ahead", {"run.max_time=3"});
  const auto b = run("ibvs-colour-ahead", {"run.max_time=3"});
  EXPECT_EQ(a["final"]["pose"], b["final"]["pose"]);
  const auto c = run("ibvs-colour-ahead", {"run.max_time=3", "run.seed=2"});
  EXPECT_NE(a["final"]["pose"], c["final"]["pose"]);
}

TEST(IbvsColour, LostTargetStopsTheRobot) {
  // Poster hidden behind the robot's start: the target is never seen; the robot must not move.
  const auto m = run("ibvs-colour-ahead", {"robot.start.theta_deg=180", "run.max_time=3"});
  EXPECT_EQ(m["status"], "lost") << m.dump(2);
  EXPECT_LT(m["path_length_m"].get<double>(), 1e-6);
  EXPECT_FALSE(m["success"].get<bool>());
}
