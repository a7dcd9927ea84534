#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace {

const std::string kCli = VISNAV_CLI;
const std::string kData = std::string(VISNAV_SOURCE_DIR) + "/data/";

int run(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = kCli + " epipolar " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::string s;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) s.append(buf, n);
  const int status = pclose(p);
  if (out) *out = s;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EpipolarCli, BoxPairJsonAndPictures) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_epipolar_cli_test";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run(kData + "box.png " + kData + "box_in_scene.png --json --out " + dir.string(), &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_GE(j["matches"].get<int>(), 30);
  EXPECT_GE(j["inliers"].get<int>(), 20);
  EXPECT_TRUE(j["model"] == "F" || j["model"] == "H");
  EXPECT_EQ(j["F"].size(), 9u);
  EXPECT_EQ(j["H"].size(), 9u);
  EXPECT_TRUE(j["epipoles"].contains("image1") && j["epipoles"].contains("image2"));
  EXPECT_TRUE(j["gric"].contains("F") && j["gric"].contains("H"));
  for (const char* k : {"detect", "match", "estimate"}) EXPECT_GE(j["timing_ms"][k].get<double>(), 0);
  for (const char* f : {"matches.png", "epipolar_image1.png", "epipolar_image2.png"})
    EXPECT_FALSE(cv::imread((dir / f).string()).empty()) << f;
}

TEST(EpipolarCli, BadInputsExitTwo) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_epipolar_cli_bad";
  std::filesystem::create_directories(dir);
  const std::string empty = (dir / "empty.png").string(), text = (dir / "text.png").string(),
                    flat = (dir / "flat.png").string();
  std::ofstream(empty).close();
  std::ofstream(text) << "not an image\n";
  cv::imwrite(flat, cv::Mat(120, 160, CV_8UC1, cv::Scalar(90)));
  EXPECT_EQ(run("/nonexistent/a.png " + kData + "box.png"), 2);
  EXPECT_EQ(run(empty + " " + kData + "box.png"), 2);
  EXPECT_EQ(run(text + " " + kData + "box.png"), 2);
  EXPECT_EQ(run(flat + " " + flat), 2);  // textureless
  EXPECT_EQ(run(kData + "box.png " + kData + "box_in_scene.png --features surf"), 2);
}

}  // namespace
