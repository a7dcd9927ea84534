// The whole table (issue 24): every system's swept scenario gets its row, clean and with the
// standard fault profile, and shards of the table merge into the unsharded one.
#include "visnav/runtime/sweep_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "../support/temp_dir_test.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/runner.hpp"
#include "visnav/runtime/system.hpp"

using namespace visnav;
using namespace visnav::runtime;

namespace {

class SweepTableTest : public test::TempDirTest {
 protected:
  SweepTableTest() : TempDirTest("visnav_sweep_table_") {}
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A table without its wall-clock parts.
nlohmann::json without_timing(nlohmann::json table) {
  for (auto& row : table["rows"])
    for (const char* profile : {"clean", "faults"})
      if (row[profile].is_object()) row[profile].erase("timing");
  return table;
}

}  // namespace

TEST(SweptScenarios, EverySystemButTheControlCaseHasADomain) {
  std::set<std::string> swept_systems;
  for (const auto& name : swept_scenarios()) {
    // A paper's scenarios (scenarios/paper/) are its experiments, not a system's domain.
    EXPECT_NE(name.rfind("paper/", 0), 0u) << name << " has a sweep: section";
    swept_systems.insert(load_scenario(name, {}).system);
  }
  for (const auto& info : systems()) {
    if (info.name == "pbvs-single-law") continue;  // the paper's control case: it loses features
    EXPECT_TRUE(swept_systems.count(info.name)) << info.name << " has no swept scenario";
  }
}

TEST_F(SweepTableTest, EverySweptScenarioHasItsRowCleanAndWithFaults) {
  SweepTableOptions o;
  o.sweep.starts = 1;
  o.fault_starts = 1;
  const nlohmann::json table = run_sweep_table(dir_.string(), o);
  const std::vector<std::string> names = swept_scenarios();
  ASSERT_EQ(table["rows"].size(), names.size()) << table.dump(1);
  const std::string md = read_text(file("table.md"));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const nlohmann::json& row = table["rows"][i];
    EXPECT_EQ(row["scenario"], names[i]);
    EXPECT_EQ(row["clean"]["runs"], 1);
    EXPECT_EQ(row["faults"]["runs"], 1);
    // The fault sweep's runs carry the profile (so its failures reproduce with it).
    EXPECT_EQ(row["faults"]["sweep"]["faults"], kFaultProfile);
    EXPECT_TRUE(row["clean"]["sweep"]["faults"].is_null());
    EXPECT_TRUE(row["clean"]["checks"].is_object());
    EXPECT_FALSE(row["clean"]["checks"].empty()) << names[i];
    EXPECT_NE(md.find("`" + names[i] + "`"), std::string::npos) << md;
  }
}

TEST_F(SweepTableTest, ShardsMergeIntoTheWholeTable) {
  SweepTableOptions o;
  o.sweep.starts = 3;
  o.sweep.jobs = 1;
  o.faults = false;
  o.scenarios = {"fov-path-region-iii"};
  const nlohmann::json whole = run_sweep_table(file("whole"), o);
  std::vector<std::string> dirs;
  for (int k = 1; k <= 2; ++k) {
    SweepTableOptions s = o;
    s.sweep.shard = k;
    s.sweep.shards = 2;
    dirs.push_back(file("shard" + std::to_string(k)));
    run_sweep_table(dirs.back(), s);
  }
  bool complete = false;
  const nlohmann::json merged = merge_sweep_tables(dirs, file("merged"), &complete);
  EXPECT_TRUE(complete);
  EXPECT_EQ(without_timing(merged), without_timing(whole));
  EXPECT_EQ(read_text(file("merged/table.md")), read_text(file("whole/table.md")));
  bool half = true;
  merge_sweep_tables({dirs[0]}, file("half"), &half);
  EXPECT_FALSE(half);
}

TEST_F(SweepTableTest, AnInterruptedSweepLeavesTheWholeOneInPlace) {
  SweepTableOptions o;
  o.sweep.starts = 3;
  o.sweep.jobs = 1;
  o.faults = false;
  o.scenarios = {"fov-path-region-iii"};
  const nlohmann::json whole = run_sweep_table(file("t"), o);
  const std::string summary = read_text(file("t/fov-path-region-iii/clean/summary.json"));
  // Run it again and interrupt it after its first run (as SIGINT would).
  o.sweep.on_run = [](const nlohmann::json&) { request_interrupt(); };
  const nlohmann::json again = run_sweep_table(file("t"), o);
  clear_interrupt();
  EXPECT_EQ(read_text(file("t/fov-path-region-iii/clean/summary.json")), summary);
  EXPECT_EQ(without_timing(again), without_timing(whole));
  const nlohmann::json partial =
      nlohmann::json::parse(read_text(file("t/fov-path-region-iii/clean.interrupted/summary.json")));
  EXPECT_TRUE(partial["sweep"].value("interrupted", false));
  // Where there was none, the interrupted sweep is the folder's (the table says it is partial).
  run_sweep_table(file("fresh"), o);
  clear_interrupt();
  EXPECT_TRUE(std::ifstream(file("fresh/fov-path-region-iii/clean/summary.json")).good());
}

TEST_F(SweepTableTest, BadInputIsAnErrorBeforeAnyRun) {
  SweepTableOptions o;
  o.scenarios = {"fov-path-region-iii", "no-such-scenario"};
  EXPECT_THROW(run_sweep_table(dir_.string(), o), Error);
  o.scenarios = {"fov-path-region-iii"};
  o.clean = o.faults = false;
  EXPECT_THROW(run_sweep_table(dir_.string(), o), Error);
  EXPECT_THROW(merge_sweep_tables({file("none")}, file("out")), Error);
}

TEST(SweepTableMarkdown, AFixedStartShowsItsPoseAndWhyNotARangeOfZeroWidth) {
  const nlohmann::json ranged = {{"x", {-0.3, 1.7}}, {"y", {-1, 1}}, {"theta_deg", {-10, 10}},
                                 {"face", {3, 0}},   {"why", "a user stands here"}};
  const nlohmann::json fixed = {{"x", {0, 0}},
                                {"y", {0, 0}},
                                {"theta_deg", {17.4, 17.4}},
                                {"face", nullptr},
                                {"why", "40 drives, each its own noise"}};
  const nlohmann::json table = {
      {"rows",
       {{{"scenario", "a"}, {"system", "s"}, {"domain", ranged}, {"clean", nullptr},
         {"faults", nullptr}},
        {{"scenario", "b"}, {"system", "s"}, {"domain", fixed}, {"clean", nullptr},
         {"faults", nullptr}}}}};
  const std::string md = sweep_table_markdown(table);
  EXPECT_NE(md.find("| x -0.3..1.7 m, y -1..1 m, heading -10..10 deg facing (3, 0) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| start fixed at (0 m, 0 m, 17.4 deg): 40 drives, each its own noise |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("x 0..0 m"), std::string::npos) << md;
}
