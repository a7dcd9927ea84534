// Closed loop on rendered images: the chapter's two FOV-optimal experiments (section 1.4.2) —
// SL from region I and SL-T1_P from region III — planned from the first frame and tracked in the
// image, converge with the feature never outside the camera's view.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "visnav/core/error.hpp"
#include "tests/cli/cli_helpers.hpp"
#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::runtime;

namespace {

std::string scenario_path(const std::string& name) {
  return std::string(VISNAV_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

nlohmann::json run(const std::string& name, std::vector<std::string> overrides = {}) {
  overrides.push_back("run.video=false");
  const Scenario s = load_scenario(scenario_path(name), overrides);
  RunScenarioOptions o;
  o.write_outputs = false;
  return run_scenario(s, o).metrics;
}

struct Experiment {
  const char* scenario;
  const char* word;
  const char* region;
};

class FovPathExperiment : public ::testing::TestWithParam<Experiment> {};

TEST_P(FovPathExperiment, ConvergesWithoutLeavingTheView) {
  const Experiment& e = GetParam();
  const auto m = run(e.scenario);
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_TRUE(m["success"].get<bool>());
  EXPECT_EQ(m["word"], e.word);
  EXPECT_EQ(m["region"], e.region);
  EXPECT_EQ(m["fov"]["violations"].get<int>(), 0);
  EXPECT_EQ(m["fov"]["lost_frames"].get<int>(), 0);
  // The plan keeps 22 deg; tracking noise may add a fraction of a degree, never the camera's 28.
  EXPECT_LT(m["fov"]["max_bearing_deg"].get<double>(), 23.0);
  // The final errors follow Omega's error (seeds 1-5: up to 3.3 cm and 1.9 deg, region III).
  EXPECT_LT(m["final"]["position_error_m"].get<double>(), 0.05);
  EXPECT_LT(m["final"]["heading_error_deg"].get<double>(), 3.0);
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 2.0);
  // The executed path is the planned one: lengths within 5 %.
  const double planned = m["planned_length_m"].get<double>();
  EXPECT_NEAR(m["path_length_m"].get<double>(), planned, 0.05 * planned);
  // Omega from F against the truth.
  EXPECT_NEAR(m["plan"]["omega_rad"].get<double>(), m["plan"]["omega_true_rad"].get<double>(),
              0.03);
}

INSTANTIATE_TEST_SUITE_P(Chapter, FovPathExperiment,
                         ::testing::Values(Experiment{"fov-path-region-i", "SL", "I"},
                                           Experiment{"fov-path-region-iii", "SL-T1_P", "III"}));

// Start 32 of the docs' sweep, exactly (rounded, Omega's error changes and so does the word).
const std::vector<std::string> kStart32{
    "robot.start.x=0.47383298480834768", "robot.start.y=0.56007498860151428",
    "robot.start.theta_deg=7.8434893214124486", "run.seed=33"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// One feature's pixel fixes two of the pose's three coordinates: with Omega measured once, start
// 32's comes out 4.3 deg off from F and the run converges below 1 px 7.9 cm from the goal. Not a
// success (the control, a success, is the experiments above and the next test).
TEST(FovPathIbvs, ConvergedInTheImageButOffTheGoalIsNoSuccess) {
  const auto m = run("fov-path-region-iii",
                     with(kStart32, {"perception.omega_every_frames=0",
                                     "controller.replan_omega_rad=0"}));
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 2.0);
  EXPECT_EQ(m["fov"]["violations"].get<int>(), 0);
  EXPECT_GT(m["final"]["position_error_m"].get<double>(), 0.05);
  EXPECT_FALSE(m["success"].get<bool>());
  EXPECT_TRUE(m["omega_along_path"]["replans"].empty());
}

// Issue 24, class "converged off the goal": the same start with Omega re-measured while it drives
// (the default) re-plans from the fused Omega and parks on the truth.
TEST(FovPathIbvs, OmegaReestimatedAlongThePathParksOnTheGoal) {
  const auto m = run("fov-path-region-iii", kStart32);
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_TRUE(m["success"].get<bool>()) << m["checks"].dump(2);
  EXPECT_FALSE(m["omega_along_path"]["replans"].empty());
  EXPECT_EQ(m["fov"]["violations"].get<int>(), 0);
}

// Issue 24, class "not a quadrilateral": start 57, 2.7 m from the 0.1 m square (12 px), whose
// corner pixels fall out of the hue range; the square is found in every frame and the run parks.
TEST(FovPathIbvs, FarSmallSquareIsTrackedToTheGoal) {
  const auto m = run("fov-path-region-iii",
                     {"robot.start.x=0.32290005818502421", "robot.start.y=0.03426258701476026",
                      "robot.start.theta_deg=8.5189817165995017", "run.seed=58"});
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_EQ(m["fov"]["lost_frames"].get<int>(), 0);
  EXPECT_TRUE(m["success"].get<bool>()) << m["checks"].dump(2);
}

TEST(FovPathIbvs, FeatureNeverSeenStopsTheRobot) {
  // Control: facing away from the poster the feature is never seen; nothing is planned.
  const auto m = run("fov-path-region-i", {"robot.start.theta_deg=180", "run.max_time=3"});
  EXPECT_EQ(m["status"], "lost") << m.dump(2);
  EXPECT_LT(m["path_length_m"].get<double>(), 1e-6);
  EXPECT_TRUE(m["word"].is_null());
}

TEST(FovPathIbvs, BadInputIsExitCode2WithOneLine) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_fov_path_ibvs_test";
  std::filesystem::create_directories(dir);
  const std::vector<std::pair<std::string, std::string>> cases{
      {"controller.gain_rotaton=2", "gain_rotation"},  // unknown key, nearest named
      {"perception.hue_range=1", "hue_range"},
      {"controller.plan_half_fov_deg=30", "plan_half_fov_deg"},  // outside the camera's view
      {"controller.feature_height_m=0", "feature_height_m"},
      {"camera.mount.position=[0.1,0,0.3]", "rotation axis"},
  };
  for (const auto& [set, expect] : cases) {
    SCOPED_TRACE(set);
    EXPECT_THROW(run("fov-path-region-i", {set}), visnav::Error);
    const visnav::test::CliResult r = visnav::test::run_cli(
        "run fov-path-region-i --quiet --set " + set + " --out " + (dir / "run").string());
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(visnav::test::line_count(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
  }
}

}  // namespace

// The chapter's configuration of its second experiment (`visnav reproduce pbvs`, paper): the
// feature is the goal image's SIFT keypoint at the square's centre, recognised by its descriptor
// (and carried by optical flow where SIFT misses it), Omega from the general F once, 7 Hz,
// Delta = pi/6 with an f = 200 px camera, from a start in region III for that Delta.
TEST(FovPathIbvs, SiftFeatureAndGeneralOmegaDriveTheChaptersSecondExperiment) {
  const auto m = run("paper/pbvs/fov-sl-t1",
                     {"perception.omega_model=general", "perception.feature=sift",
                      "perception.omega_every_frames=0", "controller.replan_omega_rad=0",
                      "run.dt=0.142857", "controller.plan_half_fov_deg=30", "camera.fx=200",
                      "camera.fy=200", "robot.start={x: 0.8, y: -0.9, theta_deg: 10}"});
  EXPECT_TRUE(m["success"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["word"], "SL-T1_P");
  EXPECT_EQ(m["fov"]["lost_frames"].get<int>(), 0);  // the SIFT feature is followed throughout
  EXPECT_LT(m["plan"]["omega_error_rad"].get<double>(), 0.03);
}
