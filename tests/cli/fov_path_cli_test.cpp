// `visnav fov-path` end to end: word, region, length and samples; SVG output; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using visnav::test::run_cli;

TEST(FovPathCli, JsonHasWordRegionLengthAndDenseSamples) {
  const auto r = run_cli("fov-path --half-fov-deg 30 --goal 1,0 --start 2.06,0.76 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["word"], "SL-T1_P");
  EXPECT_EQ(j["region"], "III");
  EXPECT_NEAR(j["length_m"].get<double>(), 1.3047, 1e-3);
  EXPECT_LE(j["max_bearing_deg"].get<double>(), 30.0 + 1e-6);
  const auto& s = j["samples"];
  ASSERT_GT(s.size(), 130u);  // >= one per cm over 1.3 m
  EXPECT_NEAR(s.front()[0].get<double>(), 2.06, 1e-9);
  EXPECT_NEAR(s.back()[0].get<double>(), 1.0, 1e-8);
  for (std::size_t i = 1; i < s.size(); ++i) {
    EXPECT_LE(std::hypot(s[i][0].get<double>() - s[i - 1][0].get<double>(),
                         s[i][1].get<double>() - s[i - 1][1].get<double>()),
              0.01);
  }
}

TEST(FovPathCli, LandmarkMovesTheProblem) {
  // The same geometry shifted by (3, -2) and with the goal rotated: same word and length.
  const auto a = run_cli("fov-path --half-fov-deg 30 --goal 1,0 --start 0,1.5 --json");
  const auto b =
      run_cli("fov-path --half-fov-deg 30 --landmark 3,-2 --goal 3,-1 --start 1.5,-2 --json");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja["word"], jb["word"]);
  EXPECT_EQ(ja["region"], "VII");
  EXPECT_NEAR(ja["length_m"].get<double>(), jb["length_m"].get<double>(), 1e-6);
}

TEST(FovPathCli, TextOutputAndSvg) {
  const fs::path d = fs::path(::testing::TempDir()) / "visnav_fov_path_cli";
  fs::remove_all(d);
  const auto r = run_cli(
      "fov-path --half-fov-deg 30 --goal 1,0 --start 0.5,0.05 --map-cells 8 "
      "--out " +
      d.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("word: SL\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("region: I'\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("length_m: 0.502494"), std::string::npos) << r.out;
  const std::string svg = visnav::test::slurp((d / "fov_path.svg").string());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  for (const char* s : {"T1_P", "T2_P", "C1_P", "C2_P", "L1_P", "L2_P", "I&#39;: SL"}) {
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  }
  EXPECT_TRUE(fs::exists(d / "fov_path.json"));
}

TEST(FovPathCli, BadInputIsOneLineAndExitTwo) {
  for (const std::string args :
       {"--half-fov-deg 30 --goal 1,0 --start 0,0", "--half-fov-deg 30 --goal 0,0 --start 1,1",
        "--half-fov-deg 0 --goal 1,0 --start 2,1", "--half-fov-deg -5 --goal 1,0 --start 2,1",
        "--half-fov-deg 90 --goal 1,0 --start 2,1", "--half-fov-deg nan --goal 1,0 --start 2,1",
        "--half-fov-deg 30 --goal nan,0 --start 2,1", "--half-fov-deg 30 --goal 1 --start 2,1",
        "--half-fov-deg 30 --goal 1,0 --start 2,x",
        "--half-fov-deg 30 --goal 1,0 --start 2,1 --landmark 1,0",
        "--half-fov-deg 30 --goal 1,0 --start 2,1 --landmark 5,inf"}) {
    const auto r = run_cli("fov-path " + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  // A missing option is CLI11's usage error (two lines, like every command's): exit 2 as well.
  EXPECT_EQ(run_cli("fov-path --half-fov-deg 30 --goal 1,0").code, 2);
  // Control: a valid call next to the bad ones.
  EXPECT_EQ(run_cli("fov-path --half-fov-deg 30 --goal 1,0 --start 2,1").code, 0);
}

}  // namespace
