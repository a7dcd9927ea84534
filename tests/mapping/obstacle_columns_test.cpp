#include "visnav/mapping/obstacle_columns.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::mapping {
namespace {

// A level camera 0.6 m above flat ground (camera frame: x right, y down, z forward; ground
// frame: x forward, y left, z up), 160x120, f = 100 px, b = 0.1 m.
struct Scene {
  vision::StereoGeometry g{100.0, 0.1, 79.5, 59.5};
  Eigen::Isometry3d camera_T_ground = [] {
    Eigen::Isometry3d ground_T_camera = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d R;
    R << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera z -> ground x, camera x -> -y, camera y -> -z
    ground_T_camera.linear() = R;
    ground_T_camera.translation() = Eigen::Vector3d(0, 0, 0.6);
    return ground_T_camera.inverse();
  }();
  // Ground below the horizon (d = f b y_n / h), a wall 4 m ahead in columns 60..99 up to 1.5 m.
  cv::Mat disparity() const {
    cv::Mat d(120, 160, CV_32F, cv::Scalar(0));
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        const double yn = (y - g.cv) / g.focal_px;
        const double wall_h = 0.6 - 4.0 * yn;  // height of the wall point seen by this row
        if (x >= 60 && x < 100 && wall_h >= 0.0 && wall_h <= 1.5)
          d.at<float>(y, x) = static_cast<float>(g.disparity(4.0));
        else if (yn > 0.0)
          d.at<float>(y, x) = static_cast<float>(g.focal_px * g.baseline_m * yn / 0.6);
      }
    return d;
  }
};

TEST(ObstacleColumns, RemovesOnlyPixelsOffTheirColumnsRange) {
  const Scene s;
  cv::Mat d = s.disparity();
  // Control: a clean wall loses nothing.
  ObstacleColumnStats st;
  cv::Mat out = reject_column_outliers(d, s.g, s.camera_T_ground, {}, &st);
  EXPECT_EQ(st.removed_pixels, 0);
  EXPECT_EQ(cv::norm(out, d, cv::NORM_INF), 0.0);
  EXPECT_EQ(st.runs, 40);  // one run per wall column
  // A mismatch inside the wall (range 3.6 m instead of 4: a step of 0.28 px, inside one run)
  // is removed; its neighbours and the ground stay.
  const float bad = static_cast<float>(s.g.disparity(3.6));
  d.at<float>(50, 70) = bad;
  out = reject_column_outliers(d, s.g, s.camera_T_ground, {}, &st);
  EXPECT_EQ(st.removed_pixels, 1);
  EXPECT_EQ(out.at<float>(50, 70), 0.0f);
  EXPECT_EQ(out.at<float>(49, 70), d.at<float>(49, 70));
  EXPECT_EQ(out.at<float>(110, 70), d.at<float>(110, 70));
  // With a tolerance wider than the error it stays: the check is what removed it.
  ObstacleColumnOptions wide;
  wide.max_range_error_m = 0.5;
  out = reject_column_outliers(d, s.g, s.camera_T_ground, wide, &st);
  EXPECT_EQ(st.removed_pixels, 0);
  EXPECT_EQ(out.at<float>(50, 70), bad);
}

TEST(ObstacleColumns, DropsRunsTooShortToJudge) {
  const Scene s;
  cv::Mat d = s.disparity();
  // Three obstacle pixels 2 m ahead in an empty column above the horizon: too short.
  for (int y = 20; y < 23; ++y) d.at<float>(y, 20) = static_cast<float>(s.g.disparity(2.0));
  ObstacleColumnStats st;
  const cv::Mat out = reject_column_outliers(d, s.g, s.camera_T_ground, {}, &st);
  EXPECT_EQ(st.removed_pixels, 3);
  for (int y = 20; y < 23; ++y) EXPECT_EQ(out.at<float>(y, 20), 0.0f);
}

TEST(ObstacleColumns, BadInputsAreErrors) {
  const Scene s;
  EXPECT_THROW(reject_column_outliers(cv::Mat(10, 10, CV_8U), s.g, s.camera_T_ground), Error);
  ObstacleColumnOptions o;
  o.max_range_error_m = std::nan("");
  EXPECT_THROW(reject_column_outliers(s.disparity(), s.g, s.camera_T_ground, o), Error);
  Eigen::Isometry3d nan_pose = s.camera_T_ground;
  nan_pose.translation().x() = std::nan("");
  EXPECT_THROW(reject_column_outliers(s.disparity(), s.g, nan_pose), Error);
}

}  // namespace
}  // namespace visnav::mapping
