// Ground plane RANSAC, local grid classification and isolated-noise removal, log-odds fusion by
// eq. (4), on synthetic clouds with known answers.
#include "visnav/mapping/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/mapping/ground_plane.hpp"

namespace visnav::mapping {
namespace {

// Camera 0.6 m above flat ground, pitched down by `pitch`: ground points (and a 1 m tall wall
// segment at x = 4 m forward, y in [-0.5, 0.5]) in the optical frame, plus outliers.
vision::PointCloud synthetic_cloud(double pitch, Rng& rng, int outliers = 300) {
  vision::PointCloud c;
  const double h = 0.6;
  // ground frame (x fwd, y left, z up) -> optical: x_o = -y, y_o = -z, z_o = x, then pitch.
  auto to_cam = [&](const Eigen::Vector3d& g) {
    const Eigen::Vector3d o(-g.y(), -(g.z() - h), g.x());
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    // Pitching the camera down rotates the scene up in the optical frame (about optical x).
    return Eigen::Vector3f(static_cast<float>(o.x()), static_cast<float>(cp * o.y() - sp * o.z()),
                           static_cast<float>(sp * o.y() + cp * o.z()));
  };
  for (double x = 1.0; x < 9.0; x += 0.03)
    for (double y = -3.0; y < 3.0; y += 0.03)
      c.points.push_back(to_cam({x, y, rng.normal(0.0, 0.01)}));
  for (double y = -0.5; y <= 0.5; y += 0.02)
    for (double z = 0.0; z < 1.0; z += 0.02) c.points.push_back(to_cam({4.0, y, z}));
  // Outliers come in small clumps of 4 (a speckle of wrong disparities: enough points to mark
  // one cell, too few and too lonely to be an obstacle).
  for (int i = 0; i < outliers / 4; ++i) {
    const Eigen::Vector3d q(0.1 * std::floor(rng.uniform(10, 90)) + 0.05,
                            0.1 * std::floor(rng.uniform(-30, 30)) + 0.05, rng.uniform(0.3, 1.5));
    if (std::abs(q.x() - 4.0) < 1.0 && std::abs(q.y()) < 1.0) continue;  // away from the wall
    for (int k = 0; k < 4; ++k) c.points.push_back(to_cam(q + Eigen::Vector3d(0.01 * k, 0, 0)));
  }
  return c;
}

TEST(GroundPlane, RansacFindsTheGroundUnderPitchAndOutliers) {
  for (double pitch : {0.0, 0.2, -0.1}) {
    Rng rng(4);
    const auto cloud = synthetic_cloud(pitch, rng);
    Rng r2(9);
    const GroundPlaneResult g = fit_ground_plane(cloud, {}, r2);
    ASSERT_TRUE(g.found);
    EXPECT_NEAR(g.camera_height_m, 0.6, 0.01) << pitch;
    // The optical frame sees "up" as (0, -cos, -sin) for a camera pitched down by `pitch`.
    EXPECT_NEAR(g.normal.dot(Eigen::Vector3d(0, -std::cos(pitch), -std::sin(pitch))), 1.0, 1e-3);
    EXPECT_LT(g.rms_m, 0.02);
    // The ground frame's x axis points forward (its z component in the camera is positive).
    EXPECT_GT(g.camera_T_ground.rotation().col(0).z(), 0.9);
  }
  vision::PointCloud few;
  few.points.resize(10, Eigen::Vector3f(0, 1, 2));
  Rng r(1);
  EXPECT_FALSE(fit_ground_plane(few, {}, r).found);
}

TEST(LocalGrid, WallIsOccupiedGroundIsFreeAndNoiseIsRemoved) {
  Rng rng(4);
  const auto cloud = synthetic_cloud(0.15, rng, 40);
  Rng r2(9);
  const GroundPlaneResult g = fit_ground_plane(cloud, {}, r2);
  ASSERT_TRUE(g.found);
  LocalGridOptions o;
  const LocalGrid grid = build_local_grid(cloud, g.camera_T_ground, o);
  int r = 0, c = 0;
  ASSERT_TRUE(o.geometry.cell_of({4.0, 0.0}, r, c));
  EXPECT_EQ(grid.grid.cells.at<std::uint8_t>(r, c), kOccupied);
  ASSERT_TRUE(o.geometry.cell_of({2.0, 1.0}, r, c));
  EXPECT_EQ(grid.grid.cells.at<std::uint8_t>(r, c), kFree);
  ASSERT_TRUE(o.geometry.cell_of({9.5, 4.5}, r, c));  // never seen
  EXPECT_EQ(grid.grid.cells.at<std::uint8_t>(r, c), kUnknown);
  // The 40 random outliers are solitary: removed, so only the wall's cells stay occupied.
  EXPECT_GT(grid.removed_isolated, 0);
  for (int rr = 0; rr < o.geometry.rows; ++rr)
    for (int cc = 0; cc < o.geometry.cols; ++cc)
      if (grid.grid.cells.at<std::uint8_t>(rr, cc) == kOccupied) {
        const Eigen::Vector2d p = o.geometry.cell_centre(rr, cc);
        EXPECT_NEAR(p.x(), 4.0, 0.25);
        EXPECT_LT(std::abs(p.y()), 0.65);
      }
  LocalGridOptions keep = o;
  keep.remove_isolated = false;
  const LocalGrid noisy = build_local_grid(cloud, g.camera_T_ground, keep);
  EXPECT_GT(noisy.grid.count(kOccupied), grid.grid.count(kOccupied));
  EXPECT_NEAR(occupied_iou(grid.grid.cells, grid.grid.cells), 1.0, 1e-12);
}

TEST(LogOddsGrid, FusesRotatedLocalGridsByEquation4) {
  Grid local;
  local.geometry = GridGeometry{0.1, {0.0, -1.0}, 30, 20};  // 3 m forward, 1 m each side
  local.cells = cv::Mat(20, 30, CV_8U, cv::Scalar(kFree));
  local.cells(cv::Rect(20, 8, 2, 4)).setTo(kOccupied);  // x in [2.0, 2.2], y in [-0.2, 0.2]
  LogOddsOptions o;
  o.geometry = GridGeometry{0.1, {-5.0, -5.0}, 100, 100};
  LogOddsGrid map(o);
  const geometry::Pose2 pose{1.0, 0.5, M_PI / 2};  // facing world +y
  for (int i = 0; i < 3; ++i) map.fuse(local, pose);
  const Grid g = map.classify();
  int r = 0, c = 0;
  // Local (2.1, 0) -> world (1.0, 0.5 + 2.1).
  ASSERT_TRUE(g.geometry.cell_of({1.0, 2.6}, r, c));
  EXPECT_EQ(g.cells.at<std::uint8_t>(r, c), kOccupied);
  ASSERT_TRUE(g.geometry.cell_of({1.0, 1.5}, r, c));
  EXPECT_EQ(g.cells.at<std::uint8_t>(r, c), kFree);
  ASSERT_TRUE(g.geometry.cell_of({3.0, 0.5}, r, c));  // behind the local grid's side
  EXPECT_EQ(g.cells.at<std::uint8_t>(r, c), kUnknown);
  // No holes under rotation: every world cell inside the local footprint got evidence.
  int holes = 0;
  for (double x = 0.1; x < 1.9; x += 0.1)
    for (double y = 0.6; y < 3.4; y += 0.1)
      if (g.geometry.cell_of({x, y}, r, c) && g.cells.at<std::uint8_t>(r, c) == kUnknown) ++holes;
  EXPECT_EQ(holes, 0);
  // The window fuse reports holds every cell it changed (what a costmap update relies on).
  const cv::Mat before = map.log_odds().clone();
  const cv::Rect window = map.fuse(local, {1.3, 0.2, 0.7});
  cv::Mat touched = map.log_odds() != before;
  EXPECT_GT(cv::countNonZero(touched), 400);
  touched(window).setTo(0);
  EXPECT_EQ(cv::countNonZero(touched), 0);
  EXPECT_LT(window.area(), 45 * 45);  // the footprint's box, not the map
  // Free evidence later overrides (clamped log-odds keep the map changeable).
  Grid clear = local;
  clear.cells.setTo(kFree);
  for (int i = 0; i < 20; ++i) map.fuse(clear, pose);
  ASSERT_TRUE(map.classify().geometry.cell_of({1.0, 2.6}, r, c));
  EXPECT_EQ(map.classify().cells.at<std::uint8_t>(r, c), kFree);
  EXPECT_THROW(LogOddsGrid(LogOddsOptions{o.geometry, -1.0}), Error);
}

// Bad input that read out of bounds before (cells smaller than the geometry: at<>(lr, lc) past the
// Mat; a NaN pose: floor(NaN) cast to int) is an Error; a pose far off the map is a no-op.
TEST(LogOddsGrid, RejectsInconsistentLocalGridsAndNonFinitePoses) {
  LogOddsOptions o;
  o.geometry = GridGeometry{0.1, {-5.0, -5.0}, 100, 100};
  LogOddsGrid map(o);
  Grid local;
  local.geometry = GridGeometry{0.1, {0.0, -1.0}, 30, 20};
  local.cells = cv::Mat(2, 3, CV_8U, cv::Scalar(kOccupied));  // geometry says 20 x 30
  EXPECT_THROW(map.fuse(local, {}), Error);
  local.cells = cv::Mat(20, 30, CV_32F, cv::Scalar(1.0f));  // right size, wrong type
  EXPECT_THROW(map.fuse(local, {}), Error);
  local.cells = cv::Mat(20, 30, CV_8U, cv::Scalar(kOccupied));
  Grid zero_res = local;
  zero_res.geometry.resolution_m = 0.0;
  EXPECT_THROW(map.fuse(zero_res, {}), Error);
  EXPECT_THROW(map.fuse(local, {std::nan(""), 0.0, 0.0}), Error);
  EXPECT_THROW(map.fuse(local, {0.0, 0.0, INFINITY}), Error);
  EXPECT_TRUE(map.fuse(local, {1e30, -1e30, 0.3}).empty());  // control: far away, no update
  EXPECT_EQ(map.classify().count(kUnknown), 100 * 100);
  map.fuse(local, {});  // control: the same grid at the origin does mark cells
  EXPECT_EQ(map.classify().count(kOccupied), 30 * 20);
  EXPECT_EQ(map.updates(), 2);
}

TEST(Grid, PlanarPoseAndPicture) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  const auto p = planar_pose(T);
  EXPECT_NEAR(p.theta, 0.7, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  Grid g;
  g.geometry = GridGeometry{0.1, {0, 0}, 10, 5};
  g.cells = cv::Mat(5, 10, CV_8U, cv::Scalar(kUnknown));
  const cv::Mat pic = grid_picture(g, 2);
  EXPECT_EQ(pic.rows, 20);  // x (10 cells) up
  EXPECT_EQ(pic.cols, 10);
}

}  // namespace
}  // namespace visnav::mapping
