// `visnav plan` end to end on the shipped ROS map: statuses, the shortest-path property at
// clearance weight 0, the picture, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using visnav::test::run_cli;
using visnav::test::temp_file;

const std::string kMap = std::string(VISNAV_SOURCE_DIR) + "/data/maps/two-rooms.yaml";

TEST(PlanCli, FindsAPathThroughTheDoorAndWritesThePicture) {
  const fs::path out = fs::temp_directory_path() / ("visnav_plan_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const auto r = run_cli("plan " + kMap + " --start 1,1 --goal 11,1 --clearance 0.3 --json --out " +
                         out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "found");
  // The wall at x = 6 m has a door at y in [6, 7] m (image rows 20-40) and a 0.5 m gap near the
  // bottom that a 0.3 m clearance cannot pass: the path must go up through the door.
  double max_y = 0.0;
  for (const auto& p : j["path"]) max_y = std::max(max_y, p[1].get<double>());
  EXPECT_GT(max_y, 6.0);
  EXPECT_GE(j["min_clearance_m"].get<double>(), 0.3 - 1e-6);
  EXPECT_GE(j["smoothed"]["min_clearance_m"].get<double>(), 0.3 - 1e-6);
  EXPECT_LT(j["smoothed"]["length_m"].get<double>(), j["length_m"].get<double>());
  EXPECT_GT(fs::file_size(out / "plan.png"), 1000u);
  EXPECT_TRUE(fs::exists(out / "plan.json"));
  fs::remove_all(out);

  // A small clearance lets it through the gap: shorter.
  const auto narrow = run_cli("plan " + kMap + " --start 1,1 --goal 11,1 --clearance 0.1 --json");
  ASSERT_EQ(narrow.code, 0) << narrow.err;
  EXPECT_LT(nlohmann::json::parse(narrow.out)["length_m"].get<double>(),
            j["length_m"].get<double>() - 5.0);
}

TEST(PlanCli, WeightZeroIsTheShortestAndWeightsLengthen) {
  const auto shortest = run_cli("plan " + kMap + " --start 1,7 --goal 11,7 --clearance-weight 0 --json");
  const auto careful = run_cli("plan " + kMap + " --start 1,7 --goal 11,7 --clearance-weight 5 --json");
  ASSERT_EQ(shortest.code, 0) << shortest.err;
  ASSERT_EQ(careful.code, 0) << careful.err;
  const auto a = nlohmann::json::parse(shortest.out), b = nlohmann::json::parse(careful.out);
  EXPECT_NEAR(a["cost"].get<double>(), a["length_m"].get<double>(), 1e-9);  // cost = length
  EXPECT_LE(a["length_m"].get<double>(), b["length_m"].get<double>() + 1e-9);
  EXPECT_GE(b["min_clearance_m"].get<double>(), a["min_clearance_m"].get<double>());
}

TEST(PlanCli, StatusesAndExitCodes) {
  auto status = [](const std::string& args) {
    const auto r = run_cli("plan " + kMap + " " + args + " --json");
    EXPECT_EQ(r.code, 1) << r.err;
    return r.code == 1 ? nlohmann::json::parse(r.out)["status"].get<std::string>() : "";
  };
  EXPECT_EQ(status("--start 0.05,0.05 --goal 5,5"), "start-blocked");  // in the outer wall
  EXPECT_EQ(status("--start 5,5 --goal 3.0,5.0"), "goal-blocked");     // furniture at (1.5-3.5, 4.5-5.5)
  EXPECT_EQ(status("--start 5,5 --goal 50,5"), "goal-blocked");        // outside the map
  EXPECT_EQ(status("--start 1,1 --goal 11,1 --clearance 0.7"), "no-path");  // the door is 1 m wide
  const auto text = run_cli("plan " + kMap + " --start 1,1 --goal 2,2");
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("status: found"), std::string::npos);
  EXPECT_NE(text.out.find("length_m: "), std::string::npos);
}

TEST(PlanCli, BadInputExitsTwoWithOneLine) {
  const std::string pgm = std::string(VISNAV_SOURCE_DIR) + "/data/maps/two-rooms.pgm";
  const std::vector<std::string> bad = {
      "plan /nonexistent.yaml --start 1,1 --goal 2,2",
      "plan " + temp_file("bad.yaml", "image: [x\n") + " --start 1,1 --goal 2,2",
      "plan " + temp_file("noimg.yaml", "image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n") +
          " --start 1,1 --goal 2,2",
      "plan " + temp_file("thr.yaml", "image: " + pgm +
                                          "\nresolution: 0.05\norigin: [0, 0, 0]\nfree_thresh: 0.9\n") +
          " --start 1,1 --goal 2,2",
      "plan " + kMap + " --start 1 --goal 2,2",
      "plan " + kMap + " --start 1,1 --goal nan,2",
      "plan " + kMap + " --start 1,1 --goal 2,2 --clearance -1",
      "plan " + kMap + " --start 1,1 --goal 2,2 --unknown maybe",
  };
  for (const std::string& args : bad) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(visnav::test::line_count(r.err), 1u) << args << "\n" << r.err;
  }
}

}  // namespace
