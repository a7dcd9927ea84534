#include "visnav/mapping/map_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "../support/temp_dir_test.hpp"
#include "visnav/core/error.hpp"

namespace visnav::mapping {
namespace {

class MapFile : public test::TempDirTest {
 protected:
  MapFile() : TempDirTest("visnav_map_file_") {}
  void write(const std::string& name, const std::string& text) { std::ofstream(file(name)) << text; }
};

TEST_F(MapFile, RoundTripKeepsEveryCellAndTheGeometry) {
  Grid g;
  g.geometry = {0.05, {-2.0, 1.5}, 7, 5};
  g.cells = cv::Mat(5, 7, CV_8U, cv::Scalar(kFree));
  g.cells.at<uint8_t>(0, 0) = kOccupied;  // lower-left corner of the map
  g.cells.at<uint8_t>(4, 6) = kUnknown;   // upper-right
  g.cells.at<uint8_t>(2, 3) = kOccupied;
  write_ros_map(g, file("m.yaml"));
  // The image is upside down with respect to our rows: row 0 of the PGM is the top (largest y).
  const cv::Mat pgm = cv::imread(file("m.pgm"), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(pgm.at<uint8_t>(4, 0), 0);
  EXPECT_EQ(pgm.at<uint8_t>(0, 6), 205);
  const Grid back = read_ros_map(file("m.yaml"));
  EXPECT_EQ(back.geometry.rows, 5);
  EXPECT_EQ(back.geometry.cols, 7);
  EXPECT_DOUBLE_EQ(back.geometry.resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(back.geometry.origin.x(), -2.0);
  EXPECT_DOUBLE_EQ(back.geometry.origin.y(), 1.5);
  EXPECT_EQ(cv::countNonZero(back.cells != g.cells), 0);
}

TEST_F(MapFile, ThresholdsAndNegateFollowMapServer) {
  // Grey values 0, 100, 128, 200, 255 -> p = 1, 0.61, 0.5, 0.22, 0 (negated: 0, 0.39, 0.5, ...).
  cv::Mat img(1, 5, CV_8U);
  const uint8_t v[5] = {0, 100, 128, 200, 255};
  for (int i = 0; i < 5; ++i) img.at<uint8_t>(0, i) = v[i];
  cv::imwrite(file("g.png"), img);
  write("a.yaml", "image: g.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                  "occupied_thresh: 0.6\nfree_thresh: 0.3\n");
  Grid a = read_ros_map(file("a.yaml"));
  const uint8_t want[5] = {kOccupied, kOccupied, kUnknown, kFree, kFree};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.cells.at<uint8_t>(0, i), want[i]) << i;
  write("b.yaml", "image: g.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\n"
                  "occupied_thresh: 0.6\nfree_thresh: 0.3\n");
  Grid b = read_ros_map(file("b.yaml"));
  const uint8_t negated[5] = {kFree, kUnknown, kUnknown, kOccupied, kOccupied};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(b.cells.at<uint8_t>(0, i), negated[i]) << i;
}

TEST_F(MapFile, MalformedFilesAreClearErrors) {
  cv::imwrite(file("g.pgm"), cv::Mat(3, 3, CV_8U, cv::Scalar(254)));
  const std::string ok = "image: g.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n";
  write("ok.yaml", ok);
  EXPECT_NO_THROW(read_ros_map(file("ok.yaml")));
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"image: g.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nresolutoin: 2\n", "resolution"},
      {"image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "not found"},
      {"image: g.pgm\nresolution: 0\norigin: [0, 0, 0]\n", "resolution"},
      {"image: g.pgm\nresolution: 0.1\norigin: [0, 0]\n", "origin"},
      {"image: g.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n", "yaw"},
      {ok + "free_thresh: 0.7\noccupied_thresh: 0.6\n", "free_thresh"},
      {ok + "occupied_thresh: 1.5\n", "occupied_thresh"},
      {ok + "negate: 2\n", "negate"},
      {ok + "mode: scale\n", "mode"},
      {"image: [g.pgm\n", "m.yaml"},
      {"resolution: 0.1\norigin: [0, 0, 0]\n", "image"},
      {"image: garbage.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "decode"},
  };
  write("garbage.pgm", "P5 not really an image");
  for (const auto& [text, word] : bad) {
    write("m.yaml", text);
    try {
      read_ros_map(file("m.yaml"));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_ros_map(file("absent.yaml")), Error);
}

}  // namespace
}  // namespace visnav::mapping
