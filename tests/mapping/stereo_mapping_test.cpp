// Map and trajectory evaluation on constructed grids and poses with known answers, and the
// StereoMapper's input checks (the rendered sequence is in tests/sim/stereo_mapping_test.cpp).
#include "visnav/mapping/stereo_mapping.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/mapping/stereo_perception.hpp"

namespace visnav::mapping {
namespace {

Grid grid_of(const std::vector<std::vector<int>>& rows) {
  Grid g;
  g.geometry = {0.5, {0.0, 0.0}, static_cast<int>(rows[0].size()), static_cast<int>(rows.size())};
  g.cells = cv::Mat(g.geometry.rows, g.geometry.cols, CV_8U);
  for (int r = 0; r < g.geometry.rows; ++r)
    for (int c = 0; c < g.geometry.cols; ++c)
      g.cells.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(rows[r][c]);
  return g;
}

TEST(CompareMaps, CountsEachStateAgainstTheTruth) {
  // 0 unknown, 1 free, 2 occupied.
  const Grid truth = grid_of({{2, 2, 1, 1}, {1, 1, 1, 0}});
  const Grid est = grid_of({{2, 1, 2, 1}, {1, 1, 0, 0}});
  const MapQuality q = compare_maps(est, truth);
  EXPECT_EQ(q.cells, 8);
  // occupied: both {0,0}; either {0,0},{0,1},{0,2} -> 1/3.
  EXPECT_DOUBLE_EQ(q.occupied_iou, 1.0 / 3.0);
  // free: both {0,3},{1,0},{1,1}; either + {0,1},{0,2},{1,2} -> 3/6.
  EXPECT_DOUBLE_EQ(q.free_iou, 0.5);
  // unknown: both {1,3}; either + {1,2} -> 1/2.
  EXPECT_DOUBLE_EQ(q.unknown_iou, 0.5);
  EXPECT_DOUBLE_EQ(q.occupied_precision, 0.5);  // said {0,0},{0,2}; right {0,0}
  EXPECT_DOUBLE_EQ(q.occupied_recall, 0.5);     // real {0,0},{0,1}; found {0,0}
  EXPECT_EQ(q.confusion[kOccupied][kFree], 1);
  // The same map is perfect; a mask restricts the count.
  const MapQuality self = compare_maps(truth, truth);
  EXPECT_DOUBLE_EQ(self.occupied_iou, 1.0);
  EXPECT_DOUBLE_EQ(self.free_iou, 1.0);
  EXPECT_DOUBLE_EQ(self.occupied_recall, 1.0);
  cv::Mat mask = cv::Mat::zeros(2, 4, CV_8U);
  mask.at<std::uint8_t>(0, 0) = 1;
  EXPECT_EQ(compare_maps(est, truth, mask).cells, 1);
  EXPECT_DOUBLE_EQ(compare_maps(est, truth, mask).occupied_iou, 1.0);
}

TEST(CompareMaps, RejectsGridsThatDoNotMatch) {
  const Grid a = grid_of({{1, 1}, {1, 1}});
  Grid b = grid_of({{1, 1, 1}, {1, 1, 1}});
  EXPECT_THROW(compare_maps(a, b), Error);
  Grid c = a;
  c.geometry.origin.x() = 1.0;
  EXPECT_THROW(compare_maps(a, c), Error);
  Grid d = grid_of({{1, 7}, {1, 1}});
  EXPECT_THROW(compare_maps(d, a), Error);
}

std::vector<Eigen::Isometry3d> straight(int n, double step, double heading_rate = 0.0) {
  std::vector<Eigen::Isometry3d> v;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int k = 0; k < n; ++k) {
    v.push_back(T);
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.translation() = Eigen::Vector3d(0, 0, step);  // optical z forward
    m.linear() = Eigen::AngleAxisd(heading_rate, -Eigen::Vector3d::UnitY()).toRotationMatrix();
    T = T * m;
  }
  return v;
}

TEST(EvaluateDrift, ScaleErrorGivesItsPercentAndWorldFramesCancel) {
  const auto truth = straight(101, 0.1);  // 10 m
  auto est = straight(101, 0.102);        // 2 % too long
  // A different world frame for the estimate changes nothing.
  Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
  w.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  w.translation() = Eigen::Vector3d(3, -2, 1);
  for (auto& T : est) T = w * T;
  const DriftResult d = evaluate_drift(est, truth);
  EXPECT_EQ(d.frames, 101);
  EXPECT_NEAR(d.path_length_m, 10.0, 1e-9);
  EXPECT_NEAR(d.final_error_m, 0.2, 1e-9);
  EXPECT_NEAR(d.drift_percent, 2.0, 1e-7);
  EXPECT_NEAR(d.final_heading_error_deg, 0.0, 1e-9);
  EXPECT_NEAR(d.error_m[50], 0.1, 1e-9);
  EXPECT_NEAR(d.distance_m[50], 5.0, 1e-9);
  // Control: the truth against itself.
  EXPECT_NEAR(evaluate_drift(truth, truth).drift_percent, 0.0, 1e-12);
}

TEST(EvaluateDrift, HeadingErrorIsTheYawDifference) {
  const auto truth = straight(11, 0.1, 0.0);
  const auto est = straight(11, 0.1, 0.01);  // 10 steps of 0.01 rad about the vertical
  const DriftResult d = evaluate_drift(est, truth);
  EXPECT_NEAR(d.final_heading_error_deg, 0.1 * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(d.final_rotation_error_deg, 0.1 * 180.0 / M_PI, 1e-9);
  EXPECT_THROW(evaluate_drift(est, straight(10, 0.1)), Error);
}

TEST(StereoMapper, RejectsBadOptionsAndImages) {
  StereoMappingOptions o;
  o.geometry.baseline_m = -1.0;
  EXPECT_THROW(StereoMapper{o}, Error);
  StereoMapper m{StereoMappingOptions{}};
  const cv::Mat a(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)), b(40, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(m.step(a, b), Error);
}

TEST(StereoMapper, BlankImagesNeverStartTheWorld) {
  StereoMapper m{StereoMappingOptions{}};
  const cv::Mat a(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  for (int k = 0; k < 3; ++k) {
    const StereoMappingStep& s = m.step(a, a);
    EXPECT_FALSE(s.ok);
    EXPECT_FALSE(s.plane_found);
    EXPECT_FALSE(s.fused);
    EXPECT_EQ(s.frame, k);
  }
  EXPECT_TRUE(m.trajectory().empty());
  EXPECT_EQ(m.map().updates(), 0);
  EXPECT_EQ(m.odometry_failures(), 1);  // the first pair is held back, the second has no motion
}

TEST(StereoMappingPerception, NeedsAPairAndIsValidOnlyOnceTheWorldStarts) {
  StereoMapper m{StereoMappingOptions{}};
  StereoMappingPerception p(m);
  camera::Frame f;
  f.image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  f.stamp = 0.5;
  f.index = 7;
  vision::Observation o = p.process(f);  // mono frame: no right image
  EXPECT_FALSE(o.valid);
  EXPECT_NE(o.status.find("no right image"), std::string::npos) << o.status;
  EXPECT_EQ(m.trajectory().size(), 0u);
  f.right = f.image;
  o = p.process(f);  // the first pair: held back until the next shows it is not degraded
  EXPECT_FALSE(o.valid);
  EXPECT_EQ(o.status, "first frames (their sharpness not judged yet)");
  ++f.index;
  o = p.process(f);  // blank pair: the mapper runs, finds no ground
  EXPECT_FALSE(o.valid);
  EXPECT_EQ(o.status, "no ground plane yet");
  EXPECT_EQ(o.stamp, 0.5);
  EXPECT_EQ(o.frame_index, 8);
  ASSERT_NE(o.payload_as<StereoMappingStep>(), nullptr);
  EXPECT_EQ(o.payload_as<StereoMappingStep>()->frame, 1);
  EXPECT_EQ(o.diagnostics.size(), stereo_mapping_diagnostics(m.last()).size());
}

}  // namespace
}  // namespace visnav::mapping
