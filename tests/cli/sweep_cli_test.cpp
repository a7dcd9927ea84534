// `visnav sweep` on the command line: four shards run by GNU parallel (Debian's `parallel`,
// installed by scripts/install-deps) and merged equal the unsharded sweep; bad input exits 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include "cli_helpers.hpp"

using visnav::test::run_cli;
namespace fs = std::filesystem;

namespace {

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

std::vector<nlohmann::json> read_runs(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    auto r = nlohmann::json::parse(line);
    r.erase("frame_ms_median");  // wall time: the one field that differs between two runs
    out.push_back(r);
  }
  return out;
}

const std::string kSweep =
    "sweep epipolar-homing-points --starts 6 --seed 3 --domain -11:-8,-1.5:1.5,-8:8";

}  // namespace

TEST(SweepCli, GnuParallelShardsMergeIntoTheUnshardedSweep) {
  const fs::path d = fs::temp_directory_path() / ("visnav_sweep_cli_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const auto whole = run_cli(fmt::format("{} --jobs 2 --out {}", kSweep, (d / "whole").string()));
  ASSERT_EQ(whole.code, 0) << whole.err;
  // The runs as they finished (runs.partial.jsonl) are replaced by the sorted runs.jsonl.
  EXPECT_FALSE(fs::exists(d / "whole" / "runs.partial.jsonl"));
  EXPECT_TRUE(fs::exists(d / "whole" / "runs.jsonl"));
  const std::string cmd =
      fmt::format("parallel --will-cite --jobs 2 {} {} --jobs 1 --shard {{}}/4 --out {} ::: 1 2 3 4 "
                  "> /dev/null",
                  VISNAV_CLI, kSweep, (d / "shard{}").string());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string s = d.string();
  const auto merged =
      run_cli(fmt::format("sweep merge {0}/shard1 {0}/shard2 {0}/shard3 {0}/shard4 --out {0}/merged", s));
  ASSERT_EQ(merged.code, 0) << merged.err;
  EXPECT_EQ(read_runs(d / "whole" / "runs.jsonl"), read_runs(d / "merged" / "runs.jsonl"));
  auto a = read_json(d / "whole" / "summary.json"), b = read_json(d / "merged" / "summary.json");
  EXPECT_EQ(a["runs"], 6);
  a.erase("timing");
  b.erase("timing");
  EXPECT_EQ(a, b);
  // Three of four shards: merged, but incomplete (exit 1).
  const auto partial =
      run_cli(fmt::format("sweep merge {0}/shard1 {0}/shard2 {0}/shard3 --out {0}/partial", s));
  EXPECT_EQ(partial.code, 1);
  EXPECT_NE(partial.out.find("incomplete"), std::string::npos) << partial.out;
  fs::remove_all(d);
}

TEST(SweepCli, BadInput) {
  auto expect_bad = [](const visnav::test::CliResult& r, const std::string& needle) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(visnav::test::line_count(r.err), 1u) << r.err;
  };
  expect_bad(run_cli("sweep epipolar-homing-points --starts 2"), "--out");
  expect_bad(run_cli("sweep epipolar-homing-points --starts 2 --out /tmp/x --domain 1:2"),
             "--domain");
  expect_bad(run_cli("sweep epipolar-homing-points --starts 2 --out /tmp/x --shard 5/4"), "5/4");
  expect_bad(run_cli("sweep epipolar-homing-points --starts 2 --out /tmp/x --grid 2,2"), "--grid");
  expect_bad(run_cli("sweep merge /nonexistent/shard --out /tmp/x"), "/nonexistent/shard");
  expect_bad(run_cli("sweep epipolar-homing-points --starts 2 --out /tmp/x --faults heavy"),
             "--faults 'heavy'");
}
