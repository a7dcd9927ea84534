// `visnav calibrate`, `calibrate-stereo` and `stereo` end to end: outputs, JSON and exit codes.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <algorithm>
#include <string>

#include "cli_helpers.hpp"
#include "visnav/vision/stereo.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kCli = VISNAV_CLI;
const std::string kData = std::string(VISNAV_SOURCE_DIR) + "/data/chessboard/";

using CliRun = visnav::test::CliResult;
// Each call has its own stdout/stderr files: tests run in parallel processes under ctest -j.
CliRun run(const std::string& args) { return visnav::test::run_cli(args); }

std::string images(const std::string& side) {
  std::string s;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14})
    s += " " + kData + side + (i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
  return s;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("visnav_stereo_cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(StereoCli, CalibrateOpenCvSamples) {
  const fs::path d = temp_dir("calib");
  const CliRun r = run("calibrate" + images("left") + " --board 9x6 --square 0.025 --json --out " +
                    (d / "left.yml").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["rms_px"].get<double>(), 0.45);
  EXPECT_GE(j["views_used"].get<int>(), 12);
  EXPECT_NEAR(j["fx"].get<double>(), 535.9, 5.4);
  EXPECT_EQ(j["distortion"].size(), 5u);
  EXPECT_TRUE(fs::exists(d / "left.yml"));
  EXPECT_TRUE(fs::exists(d / "left_camera_info.yaml"));
}

TEST(StereoCli, CalibrateStereoAndUseIt) {
  const fs::path d = temp_dir("rig");
  const std::string rig = (d / "rig.yml").string();
  const CliRun r = run("calibrate-stereo" + images("left") + " --right" + images("right") +
                    " --board 9x6 --square 0.025 --json --out " + rig);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["baseline_m"].get<double>(), 0.0);
  EXPECT_EQ(j["R"].size(), 3u);
  EXPECT_EQ(j["T"].size(), 3u);
  const CliRun s = run("stereo " + kData + "left01.jpg " + kData + "right01.jpg --calib " + rig +
                    " --json --out " + (d / "out").string());
  ASSERT_EQ(s.code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_TRUE(js["rectified"].get<bool>());
  EXPECT_TRUE(fs::exists(d / "out" / "disparity.pfm"));
  EXPECT_TRUE(fs::exists(d / "out" / "disparity.png"));
  EXPECT_TRUE(fs::exists(d / "out" / "cloud.ply"));
}

TEST(StereoCli, SequenceRenderOdometryAndMap) {
  const fs::path d = temp_dir("seq");
  const CliRun g = run("stereo --render-sequence " + (d / "seq").string() + " --frames 24 --json");
  ASSERT_EQ(g.code, 0) << g.err;
  const CliRun s = run("stereo --sequence " + (d / "seq").string() + " --json --out " +
                    (d / "run").string());
  ASSERT_EQ(s.code, 0) << s.err;
  const auto j = nlohmann::json::parse(s.out);
  EXPECT_EQ(j["frames"].get<int>(), 24);
  EXPECT_EQ(j["failed_steps"].get<int>(), 0);
  ASSERT_TRUE(j.contains("truth"));
  EXPECT_LT(j["truth"]["drift_percent"].get<double>(), 2.0);
  EXPECT_GT(j["map"]["free"].get<int>(), 100);
  EXPECT_TRUE(fs::exists(d / "run" / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(d / "run" / "global_map.png"));
  // Single rendered pair with --focal/--baseline: disparity, cloud and grid picture.
  const CliRun p = run("stereo " + (d / "seq" / "left_0000.png").string() + " " +
                    (d / "seq" / "right_0000.png").string() +
                    " --focal 400 --baseline 0.12 --json --out " + (d / "pair").string());
  ASSERT_EQ(p.code, 0) << p.err;
  const auto jp = nlohmann::json::parse(p.out);
  EXPECT_TRUE(jp["ground"]["found"].get<bool>());
  EXPECT_NEAR(jp["ground"]["camera_height_m"].get<double>(), 0.6, 0.05);
  EXPECT_GT(jp["grid"]["free"].get<int>(), 500);
  EXPECT_TRUE(fs::exists(d / "pair" / "grid.png"));
  // Without geometry: disparity only.
  const CliRun q = run("stereo " + (d / "seq" / "left_0000.png").string() + " " +
                    (d / "seq" / "right_0000.png").string() + " --json --out " +
                    (d / "disp").string());
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_TRUE(fs::exists(d / "disp" / "disparity.pfm"));
  EXPECT_FALSE(fs::exists(d / "disp" / "cloud.ply"));
  // Dense by default: a disparity and a confidence of the image's size, confidence in [0, 1].
  const cv::Mat disp = visnav::vision::read_pfm((d / "disp" / "disparity.pfm").string());
  const cv::Mat conf = visnav::vision::read_pfm((d / "disp" / "confidence.pfm").string());
  EXPECT_EQ(disp.size(), cv::Size(640, 480));
  EXPECT_EQ(conf.size(), disp.size());
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(conf, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  const auto jq = nlohmann::json::parse(q.out);
  EXPECT_TRUE(jq["dense"].get<bool>());
  EXPECT_GT(jq["filled"].get<int>(), 0);
  // --plain: the old pipeline, with holes (control for the density above).
  const CliRun q2 = run("stereo " + (d / "seq" / "left_0000.png").string() + " " +
                     (d / "seq" / "right_0000.png").string() + " --plain --json");
  ASSERT_EQ(q2.code, 0) << q2.err;
  EXPECT_LT(nlohmann::json::parse(q2.out)["density"].get<double>(), jq["density"].get<double>());
}

TEST(StereoCli, BadInputsExitWithCode2AndOneLine) {
  const fs::path d = temp_dir("bad");
  auto expect_bad = [](const std::string& args, const std::string& needle) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    const std::string e = r.err;
    EXPECT_NE(e.find(needle), std::string::npos) << args << " -> " << e;
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
  };
  expect_bad("calibrate /nonexistent/a.jpg --board 9x6 --square 0.025", "no such image");
  std::ofstream(d / "junk.jpg") << "not an image";
  expect_bad("calibrate " + (d / "junk.jpg").string() + " --board 9x6 --square 0.025",
             "cannot be read");
  expect_bad("calibrate " + kData + "left01.jpg " + kData + "left02.jpg " + kData +
                 "left03.jpg --board 5x4 --square 0.025",
             "found in 0 of 3");
  expect_bad("stereo " + kData + "left01.jpg /nonexistent/r.png", "no such image");
  // Different sizes.
  const std::string small = (d / "small.png").string();
  cv::imwrite(small, cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 120, 30)));
  expect_bad("stereo " + kData + "left01.jpg " + small, "is 640x480 but");
  // All black, and a zero baseline.
  const std::string black = (d / "black.png").string();
  cv::imwrite(black, cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
  expect_bad("stereo " + black + " " + black, "is uniform");
  expect_bad("stereo " + kData + "left01.jpg " + kData + "right01.jpg --focal 500 --baseline 0",
             "must both be > 0");
  const std::string rig = (d / "partial.yml").string();
  std::ofstream(rig) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\nM1: !!opencv-matrix\n"
                        "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., "
                        "240., 0., 0., 1. ]\n";
  expect_bad("stereo " + kData + "left01.jpg " + kData + "right01.jpg --calib " + rig,
             "missing required field 'D1'");
}

}  // namespace
