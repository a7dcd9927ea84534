// Sweeps: the Wilson interval, deterministic starts, threads and shards that change nothing but
// the wall time, and failed starts written out as scenarios that reproduce them.
#include "visnav/runtime/sweep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "../support/temp_dir_test.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/runtime/scenario.hpp"

using namespace visnav;
using namespace visnav::runtime;

namespace {

/// A run record without its wall-time field (the one thing that differs between two runs).
nlohmann::json without_timing(nlohmann::json r) {
  r.erase("frame_ms_median");
  return r;
}

SweepOptions short_sweep(int starts) {
  SweepOptions o;
  o.starts = starts;
  o.seed = 5;
  o.domain = SweepDomain{-12, -8, -2, 2, -10, 10};
  return o;
}

class SweepTest : public test::TempDirTest {
 protected:
  SweepTest() : TempDirTest("visnav_sweep_") {}
};

}  // namespace

TEST(Wilson, KnownValues) {
  // Wilson (1927) score interval, z = 1.96: 5/10 -> [0.2366, 0.7634]; 8/8 -> [0.6756, 1].
  auto a = wilson_interval(5, 10);
  EXPECT_NEAR(a[0], 0.2366, 1e-4);
  EXPECT_NEAR(a[1], 0.7634, 1e-4);
  auto b = wilson_interval(8, 8);
  EXPECT_NEAR(b[0], 0.6756, 1e-4);
  EXPECT_DOUBLE_EQ(b[1], 1.0);
  auto c = wilson_interval(0, 20);
  EXPECT_DOUBLE_EQ(c[0], 0.0);
  EXPECT_NEAR(c[1], 0.1611, 1e-4);
  auto d = wilson_interval(0, 0);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_EQ(d[1], 1.0);
}

TEST(SweepStarts, DeterministicInTheDomainAndGridded) {
  const auto a = sweep_starts("epipolar-homing-points", short_sweep(50));
  const auto b = sweep_starts("epipolar-homing-points", short_sweep(50));
  ASSERT_EQ(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose.x, b[i].pose.x);
    EXPECT_EQ(a[i].seed, 5 + static_cast<int>(i));
    EXPECT_GE(a[i].pose.x, -12);
    EXPECT_LE(a[i].pose.x, -8);
    EXPECT_LE(std::abs(a[i].pose.theta), geometry::deg2rad(10) + 1e-12);
  }
  SweepOptions g = short_sweep(1);
  g.grid = std::array<int, 3>{2, 3, 1};
  const auto grid = sweep_starts("epipolar-homing-points", g);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_DOUBLE_EQ(grid[0].pose.x, -11.0);  // cell centres
  EXPECT_DOUBLE_EQ(grid[5].pose.y, 2.0 - 4.0 / 6.0);
  EXPECT_THROW(parse_sweep_domain("1:2,3"), Error);
  EXPECT_THROW(parse_sweep_domain("2:1,0:1,0:1"), Error);
  EXPECT_THROW(parse_sweep_domain("a:1,0:1,0:1"), Error);
  EXPECT_EQ(parse_sweep_domain("-1:2.5,0:1,-30:30").th0_deg, -30);
}

TEST_F(SweepTest, ThreadsAndShardsChangeNothing) {
  SweepOptions one = short_sweep(4);
  one.jobs = 1;
  const SweepResult serial = run_sweep("epipolar-homing-points", one);
  SweepOptions two = one;
  two.jobs = 2;
  std::vector<nlohmann::json> reported;  // on_run: each record once, as it finishes
  two.on_run = [&](const nlohmann::json& r) { reported.push_back(r); };
  const SweepResult threaded = run_sweep("epipolar-homing-points", two);
  ASSERT_EQ(serial.runs.size(), 4u);
  ASSERT_EQ(reported.size(), 4u);
  std::sort(reported.begin(), reported.end(),
            [](const auto& a, const auto& b) { return a["index"] < b["index"]; });
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(reported[i], threaded.runs[i]);
  EXPECT_EQ(serial.summary["successes"], 4) << serial.summary.dump(2);
  std::vector<std::string> dirs;
  for (int k = 1; k <= 3; ++k) {
    SweepOptions s = one;
    s.shard = k;
    s.shards = 3;
    const SweepResult shard = run_sweep("epipolar-homing-points", s);
    dirs.push_back(file("shard" + std::to_string(k)));
    write_sweep(dirs.back(), shard);
  }
  bool complete = false;
  const SweepResult merged = merge_sweeps(dirs, &complete);
  EXPECT_TRUE(complete);
  ASSERT_EQ(merged.runs.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(without_timing(serial.runs[i]), without_timing(threaded.runs[i]));
    EXPECT_EQ(without_timing(serial.runs[i]), without_timing(merged.runs[i]));
  }
  auto a = serial.summary, b = merged.summary;
  a.erase("timing");
  b.erase("timing");
  EXPECT_EQ(a, b);
  // Two shards of different sweeps do not merge; nor does a start present twice.
  SweepOptions other = one;
  other.seed = 9;
  write_sweep(file("other"), run_sweep("epipolar-homing-points", [&] {
                auto o = other;
                o.starts = 1;
                return o;
              }()));
  EXPECT_THROW(merge_sweeps({dirs[0], file("other")}), Error);
  EXPECT_THROW(merge_sweeps({dirs[0], dirs[0]}), Error);
}

TEST_F(SweepTest, FailedStartsAreWrittenAsReproducingScenarios) {
  SweepOptions o = short_sweep(2);
  o.overrides = {"run.max_time=2"};  // far too short to reach the goal: every start fails
  const SweepResult r = run_sweep("epipolar-homing-points", o);
  EXPECT_EQ(r.summary["successes"], 0);
  EXPECT_EQ(r.summary["failure_reasons"]["timed out"], 2) << r.summary.dump(2);
  write_sweep(dir_.string(), r);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "sweep.svg"));
  const std::string repro = file("failures/epipolar-homing-points-start-1.yaml");
  ASSERT_TRUE(std::filesystem::exists(repro));
  // Loaded as a user runs it (video on, while the sweep records none): recording must not change
  // the run (it once did: point mode split its camera noise stream only when rendering).
  const Scenario s = load_scenario(repro, {});
  EXPECT_TRUE(s.run.video);
  EXPECT_DOUBLE_EQ(s.start.x, r.runs[1]["start"]["x"].get<double>());
  EXPECT_EQ(s.run.seed, r.runs[1]["seed"].get<int>());
  RunScenarioOptions ro;
  ro.write_outputs = false;
  const auto m = run_scenario(s, ro).metrics;
  EXPECT_EQ(m["status"], r.runs[1]["status"]);
  EXPECT_EQ(m["final"]["position_error_m"], r.runs[1]["position_error_m"]);
}

TEST_F(SweepTest, FaultProfileReachesEveryRunAndItsReproducingScenario) {
  SweepOptions o = short_sweep(2);
  o.faults = "standard";
  o.overrides = {"run.max_time=2"};  // every start fails: both are written out
  const SweepResult r = run_sweep("epipolar-homing-points", o);
  EXPECT_EQ(r.summary["sweep"]["faults"], "standard");
  for (const auto& run : r.runs)
    EXPECT_EQ(run["overrides"][0], "faults.profile=standard") << run.dump();
  write_sweep(dir_.string(), r);
  const Scenario s = load_scenario(file("failures/epipolar-homing-points-start-0.yaml"), {});
  EXPECT_EQ(s.faults, sim::standard_fault_profile());
  // Without --faults the sweep says so.
  EXPECT_TRUE(run_sweep("epipolar-homing-points", short_sweep(1)).summary["sweep"]["faults"]
                  .is_null());
}

TEST(Sweep, BadInput) {
  SweepOptions o = short_sweep(2);
  o.shard = 3;
  o.shards = 2;
  EXPECT_THROW(run_sweep("epipolar-homing-points", o), Error);
  EXPECT_THROW(run_sweep("no-such-scenario", short_sweep(2)), Error);
  o = short_sweep(-1);  // (0 is the scenario's sweep.starts)
  EXPECT_THROW(run_sweep("epipolar-homing-points", o), Error);
  o = short_sweep(2);
  o.overrides = {"run.no_such_key=1"};
  EXPECT_THROW(run_sweep("epipolar-homing-points", o), Error);
  o = short_sweep(2);
  o.faults = "heavy";
  EXPECT_THROW(run_sweep("epipolar-homing-points", o), Error);
}

TEST(SweepSummary, CountsRunsThatLeftTheFieldOfView) {
  const std::vector<nlohmann::json> runs = {
      {{"success", true}, {"fov_violations", 0}},
      {{"success", true}, {"fov_violations", 3}},
      {{"success", false}, {"reason", "timed out"}, {"fov_violations", 0}}};
  const nlohmann::json s = summarize_sweep({}, runs);
  EXPECT_EQ(s["fov"]["runs"], 3);
  EXPECT_EQ(s["fov"]["runs_with_violations"], 1);
  // Systems without a field-of-view measure report none.
  EXPECT_TRUE(summarize_sweep({}, {{{"success", true}}})["fov"].is_null());
}
