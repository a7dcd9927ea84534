// The stereo-mapping system end to end: the built-in scenario (shortened to 8 m of its route)
// through the loop, its metrics (drift, map quality, stage timings) and its run folder, and the
// strict parsing of its sections.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "systems/stereo_mapping/stereo_mapping.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::systems;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(StereoMappingScenario, RunsEndToEndWithDriftAndMapQuality) {
  const fs::path out = fs::temp_directory_path() / "visnav_stereo_mapping_test";
  fs::remove_all(out);
  const Scenario s = load_scenario("stereo-mapping", {"controller.length_m=8", "run.video=false"});
  RunScenarioOptions o;
  o.out_dir = out.string();
  const RunScenarioResult r = run_scenario(s, o);
  const nlohmann::json& m = r.metrics;
  const nlohmann::json& st = m["stereo"];
  std::printf("%s\n", st.dump(2).c_str());
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_TRUE(r.success);
  EXPECT_LT(m["final"]["position_error_m"].get<double>(), 0.5);
  EXPECT_GT(m["path_length_m"].get<double>(), 7.5);
  EXPECT_EQ(st["vo_failures"].get<int>(), 0);
  // Every pair but the first, which the sharpness gate holds back (vision::SharpnessGate).
  EXPECT_EQ(st["mapped_frames"].get<int>() + 1, st["frames"].get<int>());
  // Measured on 8 m (111 frames): drift 0.094 %, heading 0.15 deg; occupied IoU 0.435
  // (precision 0.56, recall 0.66; with SGBM's own sub-pixel fit 0.41 at recall 0.89: the
  // equiangular re-fit trades smeared cells for precision), free IoU 0.60. Bounds with room for
  // other OpenCV builds; the 20 m run: 0.32 %.
  EXPECT_LT(st["drift"]["drift_percent"].get<double>(), 0.5);
  EXPECT_LT(st["drift"]["heading_error_deg"].get<double>(), 1.0);
  EXPECT_GT(st["map"]["occupied_iou"].get<double>(), 0.3);
  EXPECT_GT(st["map"]["free_iou"].get<double>(), 0.45);
  EXPECT_GT(st["map"]["occupied_precision"].get<double>(), 0.5);
  EXPECT_GT(st["map"]["occupied_recall"].get<double>(), 0.6);
  EXPECT_GT(st["stage_ms_median"]["disparity_ms"].get<double>(), 0.0);
  // The VO covariance's consistency on this run: 3 when consistent, but one run's frames are
  // correlated, so only a wide band (measured 0.54 here, 2.40 on the 20 m run); the Monte-Carlo
  // test in tests/sim checks the chi2 interval.
  EXPECT_GT(st["vo"]["nees_frames"].get<int>(), 100);
  EXPECT_GT(st["vo"]["nees_mean"].get<double>(), 0.2);
  EXPECT_LT(st["vo"]["nees_mean"].get<double>(), 12.0);
  // The run folder: metrics, the map with the paths, drift against distance, the report.
  for (const char* f :
       {"metrics.json", "stereo_map.svg", "drift.svg", "report.html", "trajectory.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const std::string svg = read(out / "stereo_map.svg");
  EXPECT_NE(svg.find("visual odometry"), std::string::npos);
  EXPECT_NE(svg.find("occupied (map)"), std::string::npos);
  fs::remove_all(out);
}

TEST(StereoMappingScenario, BadSectionsFailBeforeAnyRun) {
  auto parse = [](std::vector<std::string> overrides) {
    return parse_stereo_mapping_config(load_scenario("stereo-mapping", overrides));
  };
  EXPECT_NO_THROW(parse({}));
  EXPECT_THROW(parse({"perception.max_disparty=64"}), visnav::Error);
  EXPECT_THROW(parse({"controller.route=spiral"}), visnav::Error);
  EXPECT_THROW(parse({"controller.lookahead_m=-1"}), visnav::Error);
  EXPECT_THROW(parse({"world.type=room"}), visnav::Error);
  EXPECT_THROW(parse({"camera.fy=300"}), visnav::Error);
  // The matcher: SGBM by default, the paper's SGM-MI on request, nothing else.
  EXPECT_EQ(parse({}).mapping.disparity.cost, visnav::vision::DisparityCost::kSgbm);
  EXPECT_EQ(parse({"perception.disparity_cost=mi"}).mapping.disparity.cost,
            visnav::vision::DisparityCost::kMutualInformation);
  try {
    parse({"perception.disparity_cost=census"});
    ADD_FAILURE() << "disparity_cost=census accepted";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("disparity_cost"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mi"), std::string::npos) << e.what();
  }
  // The odometry: ours by default, the paper's trifocal ISPKF on request, nothing else.
  EXPECT_EQ(parse({}).mapping.odometry.estimator, visnav::vision::MotionEstimator::kReprojection);
  EXPECT_EQ(parse({"perception.odometry=trifocal"}).mapping.odometry.estimator,
            visnav::vision::MotionEstimator::kTrifocalIspkf);
  try {
    parse({"perception.odometry=p3p"});
    ADD_FAILURE() << "odometry=p3p accepted";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("odometry"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trifocal"), std::string::npos) << e.what();
  }
  // The corridor route follows the scene's centre line from the start.
  const StereoMappingConfig c = parse({"controller.length_m=10"});
  ASSERT_EQ(c.waypoints.size(), 11u);
  EXPECT_NEAR(c.waypoints.back().x(), 10.0, 1e-9);
  EXPECT_NEAR(c.waypoints.back().y(), 2.0 * std::sin(2 * M_PI * 10 / 40), 1e-9);
}

}  // namespace
