#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "../vision/rendered_pair.hpp"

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

// Renders the scene from two known poses into dir/{a,b}.png (image 1 = a, image 2 = b).
void write_rendered_pair(const visnav::sim::World& world, const Eigen::Isometry3d& Ta,
                         const Eigen::Isometry3d& Tb, const std::filesystem::path& dir) {
  visnav::sim::Renderer r(visnav::test::test_camera());
  cv::Mat img;
  std::filesystem::create_directories(dir);
  r.render(world, Ta, img);
  ASSERT_TRUE(cv::imwrite((dir / "a.png").string(), img));
  r.render(world, Tb, img);
  ASSERT_TRUE(cv::imwrite((dir / "b.png").string(), img));
}

TEST(EpipolarCli, RenderedMultiPlaneSceneGivesFAndTrueEpipoles) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_epipolar_cli_rendered";
  // Forward and sideways with a little yaw: both epipoles fall inside the 640x480 images.
  const Eigen::Isometry3d Ta = visnav::test::camera_pose({0, 0, 1}, 0);
  const Eigen::Isometry3d Tb = visnav::test::camera_pose({0.7, 0.3, 1}, 5 * M_PI / 180);
  write_rendered_pair(visnav::test::textured_scene(false), Ta, Tb, dir);
  const auto K = visnav::test::test_camera().intrinsics();
  const Eigen::Vector2d e1 = visnav::test::true_epipole(K, Ta, Tb);  // image 1: centre of b
  const Eigen::Vector2d e2 = visnav::test::true_epipole(K, Tb, Ta);
  ASSERT_TRUE(e1.x() > 0 && e1.x() < 640 && e1.y() > 0 && e1.y() < 480) << e1.transpose();
  ASSERT_TRUE(e2.x() > 0 && e2.x() < 640 && e2.y() > 0 && e2.y() < 480) << e2.transpose();
  std::string out;
  ASSERT_EQ(run((dir / "a.png").string() + " " + (dir / "b.png").string() + " --json", &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["model"], "F");
  EXPECT_GE(j["inliers"].get<int>(), 150);
  ASSERT_TRUE(j["epipoles"]["image1"].is_array());
  ASSERT_TRUE(j["epipoles"]["image2"].is_array());
  const Eigen::Vector2d m1(j["epipoles"]["image1"][0].get<double>(),
                           j["epipoles"]["image1"][1].get<double>());
  const Eigen::Vector2d m2(j["epipoles"]["image2"][0].get<double>(),
                           j["epipoles"]["image2"][1].get<double>());
  std::printf("epipole errors: image1 %.2f px, image2 %.2f px, inliers %d of %d\n",
              (m1 - e1).norm(), (m2 - e2).norm(), j["inliers"].get<int>(),
              j["matches"].get<int>());
  EXPECT_LT((m1 - e1).norm(), 15.0) << "measured " << m1.transpose() << " true " << e1.transpose();
  EXPECT_LT((m2 - e2).norm(), 15.0) << "measured " << m2.transpose() << " true " << e2.transpose();
}

TEST(EpipolarCli, RenderedSinglePlanePicksHomography) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_epipolar_cli_planar";
  const Eigen::Isometry3d Ta = visnav::test::camera_pose({0, 0, 1}, 0);
  const Eigen::Isometry3d Tb = visnav::test::camera_pose({0.5, 0.3, 1}, 5 * M_PI / 180);
  write_rendered_pair(visnav::test::textured_scene(true), Ta, Tb, dir);
  std::string out;
  ASSERT_EQ(run((dir / "a.png").string() + " " + (dir / "b.png").string() + " --json", &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["model"], "H") << "GRIC F " << j["gric"]["F"] << " H " << j["gric"]["H"];
  EXPECT_GE(j["inliers_H"].get<int>(), 150);
  EXPECT_EQ(j["H"].size(), 9u);
}

}  // namespace
