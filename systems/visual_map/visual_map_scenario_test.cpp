// The hybrid visual map closed loop ("from PBVS Towards IBVS", section 1.3.4) on rendered
// images: the exploration builds the map, the kidnapped robot recognises its node, follows the
// node path and parks at the goal node. The map it wrote is then loaded by a second run; a
// corrupt map or one from another camera is exit code 2 with one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "tests/cli/cli_helpers.hpp"
#include "tests/support/temp_dir_test.hpp"
#include "visnav/core/error.hpp"
#include "visnav/mapping/visual_map.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/runtime/sweep.hpp"

using namespace visnav::runtime;

namespace {

class VisualMapRun : public visnav::test::TempDirTest {
 protected:
  VisualMapRun() : TempDirTest("visnav_visual_map_run_", false) {}
};

void expect_one_line_exit_2(const std::string& args, const std::string& expected) {
  const visnav::test::CliResult r = visnav::test::run_cli(args);
  EXPECT_EQ(r.code, 2) << args << ": " << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
}

TEST_F(VisualMapRun, ParksAtTheGoalNodeFromAKidnappedStartAndItsMapLoads) {
  RunScenarioOptions o;
  o.out_dir = dir_.string();
  const nlohmann::json m =
      run_scenario(load_scenario("visual-map", {"run.video=false"}), o).metrics;
  EXPECT_EQ(m["status"], "converged") << m.dump(2);
  // Judged on the truth (5 cm, 2 deg): the law's 1.5 cm dead zone parks it 2.7 cm from the goal
  // node (the 0.08 m zone it had ended 7.9 cm off, a failure; issue 24).
  EXPECT_LT(m["final"]["position_error_m"].get<double>(), 0.05);
  EXPECT_LT(m["final"]["heading_error_deg"].get<double>(), 2.0);
  EXPECT_TRUE(m["success"].get<bool>());
  const nlohmann::json& map = m["map"];
  EXPECT_GE(map["nodes"].get<int>(), 8);
  EXPECT_GE(map["nodes_visited"].get<int>(), 3) << "the goal is several nodes away";
  EXPECT_EQ(map["visited"].back(), map["goal_node"]);
  EXPECT_NE(map["start_node"], map["goal_node"]);
  // The landmark EKF beside the triangulation (the chapter's "EKF outperforms least squares"),
  // both against the rendered truth: thousands of landmarks compared, both within a metre (the
  // odometry's drift included); measured 0.34 and 0.34 m (docs/visual-map.md). A truth cast
  // wrongly (another wall) or an EKF diverging would put them metres off.
  const nlohmann::json& lm = map["landmarks"];
  EXPECT_GE(lm["compared"].get<int>(), 1000) << lm.dump();
  EXPECT_LT(lm["ekf_median_error_m"].get<double>(), 1.0);
  EXPECT_LT(lm["triangulation_median_error_m"].get<double>(), 1.0);

  // The map file of the run: loaded, it has what the run reported.
  const std::string map_file = file("map.yml");
  const visnav::mapping::VisualMap vm = visnav::mapping::load_visual_map(map_file);
  EXPECT_EQ(static_cast<int>(vm.nodes.size()), map["nodes"].get<int>());
  EXPECT_EQ(static_cast<int>(vm.edges.size()), map["edges"].get<int>());

  // The kept sweep failure "the view turned away between nodes" in this map: approaching node 5
  // the robot turns to face a wall neither node 5 nor node 4 sees. Without the fallback to the
  // other nodes it is lost at 11.8 s; with it node 2 localises the view and it parks.
  const auto run_case = [&](const char* name, std::vector<std::string> overrides) {
    overrides.push_back("run.video=false");
    overrides.push_back("perception.map=" + map_file);
    RunScenarioOptions metrics_only;
    metrics_only.write_outputs = false;
    const std::string path =
        std::string(VISNAV_SOURCE_DIR) + "/systems/visual_map/cases/" + name + ".yaml";
    return run_scenario(load_scenario(path, overrides), metrics_only).metrics;
  };
  // (As recorded: without skip_start_behind, which gives this start another route.)
  const nlohmann::json lost = run_case(
      "view-turned-away", {"perception.fallback_nodes=false", "perception.skip_start_behind=false"});
  EXPECT_EQ(lost["status"], "lost") << lost.dump(2);
  const nlohmann::json parked = run_case("view-turned-away", {"perception.skip_start_behind=false"});
  EXPECT_TRUE(parked["success"].get<bool>()) << parked.dump(2);
  EXPECT_EQ(parked["map"]["visited"].back(), 8);
  // The kept failure "turned away from the start node": the start node lies behind the robot,
  // and servoing back to it turns the view away from every node (lost at 3.4 s). Skipping it,
  // the route starts at the next node, ahead, and the robot parks.
  const nlohmann::json behind =
      run_case("turned-away-from-start-node", {"perception.skip_start_behind=false"});
  EXPECT_EQ(behind["status"], "lost") << behind.dump(2);
  const nlohmann::json ahead = run_case("turned-away-from-start-node", {});
  EXPECT_TRUE(ahead["success"].get<bool>()) << ahead.dump(2);

  // Another camera: the map is refused, exit code 2, one line.
  expect_one_line_exit_2("run visual-map --quiet --set run.video=false --set perception.map=" +
                             map_file + " --set camera.fx=300",
                         "another camera");
  expect_one_line_exit_2("run visual-map --quiet --set run.video=false --set perception.map=" +
                             map_file + " --set camera.width=640 --set camera.height=480",
                         "another camera");
  // A corrupt map (cut in half) and a file that is no map.
  std::ifstream in(map_file, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  std::ofstream(file("cut.yml")) << text.substr(0, text.size() / 2);
  expect_one_line_exit_2("run visual-map --quiet --set perception.map=" + file("cut.yml"),
                         "cut.yml");
  std::ofstream(file("not.yml")) << "hello: [1, 2\n";
  expect_one_line_exit_2("run visual-map --quiet --set perception.map=" + file("not.yml"),
                         "not.yml");
  expect_one_line_exit_2(
      "run visual-map --quiet --set perception.map=" + map_file + " --set controller.goal_node=500",
      "goal_node");
}

// A sweep explores once and every start drives in that map (SystemInfo::share), as a user
// builds the map once: the map is written into the sweep's folder and each run, and so each
// failure's scenario, loads it. Two shards explore alike (the scenario's seed) and merge into
// one sweep. Control: with controller.explore.once_per_sweep=false each start explores its own
// and nothing is shared. (A short route and 1 s runs: only the wiring counts.)
TEST_F(VisualMapRun, ASweepExploresOnceAndEveryStartDrivesInThatMap) {
  SweepOptions o;
  o.starts = 2;
  o.jobs = 1;
  o.shards = 2;
  o.overrides = {"run.video=false", "run.max_time=1",
                 "controller.explore.waypoints=[[-3, -3], [-1, -3]]", "controller.goal_node=1"};
  auto text = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string{std::istreambuf_iterator<char>(in), {}};
  };
  for (int shard = 1; shard <= 2; ++shard) {
    o.shard = shard;
    o.shared_dir = file("shard" + std::to_string(shard));
    const SweepResult r = run_sweep("visual-map", o);
    const std::string map_file = o.shared_dir + "/map.yml";
    ASSERT_TRUE(std::filesystem::exists(map_file));
    EXPECT_GE(visnav::mapping::load_visual_map(map_file).nodes.size(), 2u);
    EXPECT_EQ(r.sweep["shared"], nlohmann::json::array({"perception.map=" + map_file}));
    ASSERT_EQ(r.runs.size(), 1u);
    const auto overrides = r.runs[0]["overrides"].get<std::vector<std::string>>();
    EXPECT_NE(std::find(overrides.begin(), overrides.end(), "perception.map=" + map_file),
              overrides.end())
        << r.runs[0].dump();
    write_sweep(o.shared_dir, r);
  }
  EXPECT_EQ(text(file("shard1") + "/map.yml"), text(file("shard2") + "/map.yml"));
  bool complete = false;
  EXPECT_EQ(merge_sweeps({file("shard1"), file("shard2")}, &complete).runs.size(), 2u);
  EXPECT_TRUE(complete);
  o.shards = o.shard = 1;
  o.overrides.push_back("controller.explore.once_per_sweep=false");
  o.shared_dir = file("own");
  const SweepResult own = run_sweep("visual-map", o);
  EXPECT_FALSE(own.sweep.contains("shared"));
  EXPECT_FALSE(std::filesystem::exists(file("own") + "/map.yml"));
  EXPECT_EQ(own.runs.size(), 2u);
}

TEST(VisualMapConfig, BadKeysAreErrors) {
  EXPECT_THROW(load_scenario("visual-map", {"perception.overlap=0.3"}), visnav::Error);
  EXPECT_THROW(load_scenario("visual-map", {"controller.explore.speed=1"}), visnav::Error);
  EXPECT_THROW(load_scenario("visual-map", {"perception.overlap_threshold=2"}), visnav::Error);
  EXPECT_THROW(load_scenario("visual-map", {"controller.explore.waypoints=[[0, 0]]"}),
               visnav::Error);
  EXPECT_NO_THROW(load_scenario("visual-map", {}));
}

}  // namespace
