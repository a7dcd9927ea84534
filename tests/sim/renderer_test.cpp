#include "visnav/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::sim {
namespace {

using camera::Distortion;
using camera::Intrinsics;
using camera::PinholeCamera;

/// Camera at `pos` looking along the body x axis after yaw (about z) and pitch (about y,
/// positive = looking down).
Eigen::Isometry3d camera_pose(const Eigen::Vector3d& pos, double yaw, double pitch) {
  return geometry::make_isometry(
      geometry::rot_z(yaw) * geometry::rot_y(pitch) * geometry::body_R_optical(), pos);
}

Intrinsics intrinsics(int w, int h, double f) {
  return {f, f, (w - 1) / 2.0 + 3.3, (h - 1) / 2.0 - 2.1, w, h};
}

struct Board {
  World world;
  std::vector<Eigen::Vector3d> inner_corners;  // world positions, 9 x 6
};

/// A 10 x 7 squares board (9 x 6 inner corners) with a white border, seen obliquely.
Board make_board() {
  Board b;
  constexpr int kSq = 10, kSqY = 7, kPx = 32, kBorderPx = 32;
  const int tex = b.world.add_texture(make_checkerboard_texture(kSq, kSqY, kPx, kBorderPx));
  const double sq_m = 0.06;
  const double w = kSq * sq_m + 2 * sq_m, h = kSqY * sq_m + 2 * sq_m;
  const Eigen::Vector3d n = geometry::rot_z(M_PI + 0.55) * geometry::rot_y(0.25) *
                            Eigen::Vector3d::UnitX();
  b.world.add_plane({1.1, 0.05, 0.55}, n, Eigen::Vector3d::UnitZ(), w, h, tex);
  const auto& t0 = b.world.triangles()[0];
  const auto& t1 = b.world.triangles()[1];
  const Eigen::Vector3d tl = t0.p[0], tr = t0.p[1], bl = t1.p[2];
  const double tw = kSq * kPx + 2 * kBorderPx, th = kSqY * kPx + 2 * kBorderPx;
  for (int j = 0; j < kSqY - 1; ++j)
    for (int i = 0; i < kSq - 1; ++i) {
      const double u = (kBorderPx + (i + 1) * kPx) / tw, v = (kBorderPx + (j + 1) * kPx) / th;
      b.inner_corners.push_back(tl + u * (tr - tl) + v * (bl - tl));
    }
  return b;
}

struct CornerError {
  bool found = false;
  double max_px = 0.0;     // worst corner
  Eigen::Vector2d mean{0, 0};  // mean (detected - true): a systematic shift
};

/// Detected sub-pixel chessboard corners against the projected truth. `blur_sigma` > 0 blurs the
/// grey image first: cornerSubPix's gradient estimator itself is off by up to ~0.15 px on sharp,
/// exactly area-sampled edges (measured: the same at 8 x 8 supersampling), while a mild optical
/// blur like a real lens's brings it to a few hundredths.
CornerError corner_error(const cv::Mat& bgr, const PinholeCamera& cam,
                         const Eigen::Isometry3d& world_T_camera,
                         const std::vector<Eigen::Vector3d>& truth, double blur_sigma) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  CornerError e;
  std::vector<cv::Point2f> found;
  if (!cv::findChessboardCorners(grey, {9, 6}, found,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return e;
  if (blur_sigma > 0) cv::GaussianBlur(grey, grey, {0, 0}, blur_sigma);
  cv::cornerSubPix(grey, found, {4, 4}, {-1, -1},
                   {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4});
  e.found = true;
  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  for (const auto& X : truth) {
    const Eigen::Vector2d px = cam.project(camera_T_world * X);
    double best = 1e9;
    Eigen::Vector2d d(0, 0);
    for (const auto& f : found) {
      const Eigen::Vector2d di(f.x - px.x(), f.y - px.y());
      if (di.norm() < best) {
        best = di.norm();
        d = di;
      }
    }
    e.max_px = std::max(e.max_px, best);
    e.mean += d / static_cast<double>(truth.size());
  }
  return e;
}

struct CornerCase {
  int width, height, supersample;
  bool distorted;
};

class CheckerboardCorners : public ::testing::TestWithParam<CornerCase> {};

TEST_P(CheckerboardCorners, LandWhereProjectionPutsThem) {
  const CornerCase c = GetParam();
  Distortion d;
  if (c.distorted) d.k = {-0.28, 0.09, 0.0008, -0.0005, 0.0};
  const PinholeCamera cam(intrinsics(c.width, c.height, 0.9 * c.width), d);
  RenderOptions opt;
  opt.supersample = c.supersample;
  Renderer r(cam, opt);
  const Board b = make_board();
  for (const auto& pose : {camera_pose({0.0, 0.0, 0.5}, 0.02, -0.03),
                           camera_pose({0.15, -0.12, 0.62}, 0.12, 0.08)}) {
    cv::Mat img;
    r.render(b.world, pose, img);
    ASSERT_EQ(img.size(), cv::Size(c.width, c.height));
    const CornerError sharp = corner_error(img, cam, pose, b.inner_corners, 0.0);
    const CornerError blurred = corner_error(img, cam, pose, b.inner_corners, 1.2);
    ASSERT_TRUE(sharp.found && blurred.found) << "board not detected";
    const std::string what = ::testing::PrintToString(c.width) + "x" +
                             ::testing::PrintToString(c.height) +
                             " ss=" + ::testing::PrintToString(c.supersample) +
                             " distorted=" + ::testing::PrintToString(c.distorted);
    EXPECT_LT(blurred.max_px, 0.1) << what;
    std::printf("%s: max %.3f px (sharp %.3f px), mean shift %.4f px\n", what.c_str(), blurred.max_px, sharp.max_px, sharp.mean.norm());
    EXPECT_LT(sharp.max_px, 0.2) << what;
    EXPECT_LT(sharp.mean.norm(), 0.02) << what;  // no systematic offset (e.g. half a pixel)
  }
}

INSTANTIATE_TEST_SUITE_P(Renderer, CheckerboardCorners,
                         ::testing::Values(CornerCase{320, 240, 1, false},
                                           CornerCase{640, 480, 1, false},
                                           CornerCase{320, 240, 2, false},
                                           CornerCase{640, 480, 2, false},
                                           CornerCase{320, 240, 1, true},
                                           CornerCase{640, 480, 1, true},
                                           CornerCase{320, 240, 2, true}));

}  // namespace
}  // namespace visnav::sim
