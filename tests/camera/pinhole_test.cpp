#include "visnav/camera/pinhole.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/geometry/numeric_diff.hpp"

using visnav::camera::Distortion;
using visnav::camera::Intrinsics;
using visnav::camera::Matrix23d;
using visnav::camera::PinholeCamera;

namespace {

// A realistic wide lens (OpenCV sample calibration magnitudes) with all five terms nonzero.
PinholeCamera distorted_camera() {
  Intrinsics K{535.9, 531.2, 342.3, 235.6, 640, 480};
  Distortion D;
  D.k = {-0.266, -0.0386, 0.00178, -0.00028, 0.238};
  return PinholeCamera(K, D);
}

// Random point in front of the camera inside roughly the field of view.
Eigen::Vector3d random_point(visnav::Rng& rng, double spread = 0.6) {
  const double z = rng.uniform(0.3, 10.0);
  return {rng.uniform(-spread, spread) * z, rng.uniform(-spread, spread) * z, z};
}

}  // namespace

TEST(Pinhole, ProjectMatchesOpenCvProjectPoints) {
  visnav::Rng rng(7);
  for (const PinholeCamera& cam : {distorted_camera(), PinholeCamera(Intrinsics{})}) {
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p = random_point(rng);
      pts.emplace_back(p.x(), p.y(), p.z());
    }
    const Intrinsics& K = cam.intrinsics();
    const cv::Matx33d Kcv(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
    std::vector<double> d(cam.distortion().k.begin(), cam.distortion().k.end());
    std::vector<cv::Point2d> ref;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Kcv, d, ref);
    double worst = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d px = cam.project({pts[i].x, pts[i].y, pts[i].z});
      worst = std::max(worst, std::hypot(px.x() - ref[i].x, px.y() - ref[i].y));
    }
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(Pinhole, ProjectJacobianMatchesNumeric) {
  visnav::Rng rng(11);
  const PinholeCamera cam = distorted_camera();
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p = random_point(rng, 0.5);
    Matrix23d J;
    cam.project(p, &J);
    const Eigen::MatrixXd Jn = visnav::geometry::numeric_jacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          return cam.project(Eigen::Vector3d(x[0], x[1], x[2]));
        },
        Eigen::VectorXd(p), 1e-6);
    // Relative to the Jacobian's scale (fx / z), central differences are good to ~1e-7.
    EXPECT_LT((J - Jn).norm(), 1e-6 * std::max(1.0, J.norm())) << "point " << p.transpose();
  }
}

TEST(Pinhole, DistortAndNormalizedJacobiansMatchNumeric) {
  visnav::Rng rng(12);
  const PinholeCamera cam = distorted_camera();
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d xn(rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5));
    Eigen::Matrix2d Jd, Jp;
    cam.distort(xn, &Jd);
    cam.normalized_to_pixel(xn, &Jp);
    const Eigen::MatrixXd Jd_num = visnav::geometry::numeric_jacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return cam.distort(x); },
        Eigen::VectorXd(xn));
    const Eigen::MatrixXd Jp_num = visnav::geometry::numeric_jacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return cam.normalized_to_pixel(x); },
        Eigen::VectorXd(xn));
    EXPECT_LT((Jd - Jd_num).norm(), 1e-8);
    EXPECT_LT((Jp - Jp_num).norm(), 1e-8 * Jp.norm());
  }
}

TEST(Pinhole, UndistortInvertsDistort) {
  visnav::Rng rng(13);
  const PinholeCamera cam = distorted_camera();
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    // Inside the image of this lens (|x| <~ 0.65 where distortion is still monotonic).
    const Eigen::Vector2d xn(rng.uniform(-0.6, 0.6), rng.uniform(-0.45, 0.45));
    worst = std::max(worst, (cam.undistort(cam.distort(xn)) - xn).norm());
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(Pinhole, UnprojectProjectRoundTrip) {
  visnav::Rng rng(14);
  const PinholeCamera cam = distorted_camera();
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d px(rng.uniform(0, 639), rng.uniform(0, 479));
    const Eigen::Vector3d ray = cam.unproject(px);
    EXPECT_DOUBLE_EQ(ray.z(), 1.0);
    const double depth = rng.uniform(0.5, 20.0);
    EXPECT_LT((cam.project(depth * ray) - px).norm(), 1e-7) << px.transpose();
  }
  // And point -> pixel -> ray recovers the direction.
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = random_point(rng, 0.4);
    const Eigen::Vector3d ray = cam.unproject(cam.project(p));
    EXPECT_LT((ray - p / p.z()).norm(), 1e-9);
  }
}

TEST(Pinhole, FieldOfViewHelpers) {
  const Intrinsics K{400.0, 300.0, 319.5, 239.5, 640, 480};
  const PinholeCamera cam(K);
  EXPECT_NEAR(cam.half_fov_x(), std::atan(320.0 / 400.0), 1e-12);
  EXPECT_NEAR(cam.half_fov_y(), std::atan(240.0 / 300.0), 1e-12);
  // A point at exactly the half field of view lands on the image border.
  const Eigen::Vector3d edge(std::tan(cam.half_fov_x()), 0.0, 1.0);
  EXPECT_NEAR(cam.project(edge).x(), 639.5, 1e-9);
  // Off-centre principal point: the wider side decides.
  const PinholeCamera off(Intrinsics{400.0, 400.0, 100.0, 239.5, 640, 480});
  EXPECT_NEAR(off.half_fov_x(), std::atan((640 - 0.5 - 100.0) / 400.0), 1e-12);

  EXPECT_TRUE(cam.in_image({0.0, 0.0}));
  EXPECT_TRUE(cam.in_image({639.4, 479.4}));
  EXPECT_FALSE(cam.in_image({639.6, 100.0}));
  EXPECT_FALSE(cam.in_image({-0.6, 100.0}));
  EXPECT_FALSE(cam.in_image({10.0, 10.0}, 20.0));
  EXPECT_TRUE(cam.project_if_visible({0.0, 0.0, 2.0}).has_value());
  EXPECT_FALSE(cam.project_if_visible({0.0, 0.0, -2.0}).has_value());
  EXPECT_FALSE(cam.project_if_visible({0.0, 0.0, 0.0}).has_value());
  EXPECT_FALSE(cam.project_if_visible({5.0, 0.0, 1.0}).has_value());  // outside the image
}

TEST(Pinhole, ScaledKeepsRays) {
  const PinholeCamera cam(Intrinsics{400.0, 410.0, 319.5, 239.5, 640, 480});
  const PinholeCamera half(cam.intrinsics().scaled(320, 240));
  // The ray through the image centre and through a corner is the same at both resolutions.
  const Eigen::Vector3d r1 = cam.unproject({-0.5, -0.5});
  const Eigen::Vector3d r2 = half.unproject({-0.5, -0.5});
  EXPECT_LT((r1 - r2).norm(), 1e-12);
  EXPECT_NEAR(half.half_fov_x(), cam.half_fov_x(), 1e-12);
}

TEST(Pinhole, ValidateRejectsImpossibleIntrinsics) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(Intrinsics{}.validate());
  EXPECT_THROW((Intrinsics{400, 400, 319.5, 239.5, 0, 480}.validate()), visnav::Error);
  EXPECT_THROW((Intrinsics{400, 400, 319.5, 239.5, 640, -1}.validate()), visnav::Error);
  EXPECT_THROW((Intrinsics{400, 400, 319.5, 239.5, 100000, 480}.validate()), visnav::Error);
  EXPECT_THROW((Intrinsics{nan, 400, 319.5, 239.5, 640, 480}.validate()), visnav::Error);
  EXPECT_THROW((Intrinsics{400, inf, 319.5, 239.5, 640, 480}.validate()), visnav::Error);
  EXPECT_THROW((Intrinsics{-400, 400, 319.5, 239.5, 640, 480}.validate()), visnav::Error);
  EXPECT_THROW((Intrinsics{400, 400, nan, 239.5, 640, 480}.validate()), visnav::Error);
  EXPECT_THROW(PinholeCamera(Intrinsics{0, 400, 319.5, 239.5, 640, 480}), visnav::Error);
  Distortion bad;
  bad.k[2] = nan;
  EXPECT_THROW(PinholeCamera(Intrinsics{}, bad), visnav::Error);
}
