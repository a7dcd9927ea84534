// `visnav train --paper`: the paper's network (feature changes -> posture changes, backprop) is
// trained and saved with its training report beside it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"

using visnav::test::run_cli;

TEST(TrainCli, PaperFlagTrainsThePapersNetworkWithItsReport) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_train_paper_test";
  std::filesystem::remove_all(dir);
  const auto model = dir / "paper.yml";
  const auto r =
      run_cli("train learned-servo --paper --samples 300 --json --out " + model.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"], model.string());
  EXPECT_EQ(j["samples"], 300);
  ASSERT_TRUE(std::filesystem::exists(model));
  std::ifstream in(dir / "paper.json");
  ASSERT_TRUE(in);
  const auto report = nlohmann::json::parse(in);
  EXPECT_EQ(report["train_mse"], j["train_mse"]);
  EXPECT_GT(report["wheels"].size(), 0u);
  // The paper's network runs the paper's scenario (its controller takes the file).
  const auto run = run_cli(
      "run paper/learned/servo --json --set run.max_time=1 --set "
      "controller.model=" +
      model.string() + " --out " + (dir / "run").string());
  EXPECT_NE(run.code, 2) << run.err;
  EXPECT_NE(run.out.find("\"controller\": \"network\""), std::string::npos);
}
