// Trifocal tensors, point transfer and the ISPKF motion estimator (the paper's visual odometry,
// section 3.2) on synthetic views. The rendered-sequence comparison with the reprojection
// estimator is in tests/sim/outdoor_scene_test.cpp.
#include "visnav/vision/trifocal.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::vision {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

Eigen::Isometry3d random_motion(std::mt19937& rng, double t_scale, double r_scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(r_scale * n(rng), r_scale * n(rng), r_scale * n(rng));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(t_scale * n(rng), t_scale * n(rng), t_scale * n(rng));
  return T;
}

CameraMatrix camera_matrix(const Eigen::Matrix3d& K, const Eigen::Isometry3d& cam_T_world) {
  CameraMatrix P;
  P << K * cam_T_world.rotation(), K * cam_T_world.translation();
  return P;
}

Eigen::Vector2d project(const CameraMatrix& P, const Eigen::Vector3d& X) {
  return (P * X.homogeneous()).hnormalized();
}

double max_abs_diff(const TrifocalTensor& a, const TrifocalTensor& b) {
  double d = 0.0;
  for (int i = 0; i < 3; ++i) d = std::max(d, (a[i] - b[i]).cwiseAbs().maxCoeff());
  return d;
}

TEST(Trifocal, TensorHasCanonicalFormAndTransfersExactly) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  // Canonical cameras: T_i = a_i b_4^T - a_4 b_i^T (H&Z eq. 15.1) from the general eq. (17.12).
  CameraMatrix P1 = CameraMatrix::Zero(), P2, P3;
  P1.leftCols<3>().setIdentity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      P2(r, c) = n(rng);
      P3(r, c) = n(rng);
    }
  TrifocalTensor canonical;
  for (int i = 0; i < 3; ++i)
    canonical[i] = P2.col(i) * P3.col(3).transpose() - P2.col(3) * P3.col(i).transpose();
  EXPECT_LT(max_abs_diff(trifocal_tensor(P1, P2, P3), canonical), 1e-12);

  // Three general views (none [I | 0]): projected points transfer onto their third image.
  Eigen::Matrix3d K;
  K << 420.0, 0.0, 310.0, 0.0, 410.0, 245.0, 0.0, 0.0, 1.0;
  const Eigen::Isometry3d c1 = random_motion(rng, 0.3, 0.1);
  const Eigen::Isometry3d c2 = random_motion(rng, 0.5, 0.1) * c1;
  const Eigen::Isometry3d c3 = random_motion(rng, 0.5, 0.2) * c1;
  const CameraMatrix Q1 = camera_matrix(K, c1), Q2 = camera_matrix(K, c2),
                     Q3 = camera_matrix(K, c3);
  const TrifocalTensor T = trifocal_tensor(Q1, Q2, Q3);
  const Eigen::Matrix3d F21 = fundamental_from_trifocal(T);
  double worst = 0.0, epipolar = 0.0;
  std::uniform_real_distribution<double> ux(-3, 3), uz(4, 20);
  int tested = 0;
  while (tested < 200) {
    const Eigen::Vector3d X = c1.inverse() * Eigen::Vector3d(ux(rng), ux(rng), uz(rng));
    if ((c2 * X).z() < 0.5 || (c3 * X).z() < 0.5) continue;
    const Eigen::Vector2d x1 = project(Q1, X), x2 = project(Q2, X), x3 = project(Q3, X);
    worst = std::max(worst, (transfer_point(T, F21, x1, x2).x3 - x3).norm());
    epipolar = std::max(epipolar, std::abs(x2.homogeneous().dot(F21 * x1.homogeneous())) /
                                      (F21 * x1.homogeneous()).head<2>().norm());
    ++tested;
  }
  std::printf("transfer error max %.3g px, epipolar distance max %.3g px\n", worst, epipolar);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(epipolar, 1e-9);  // F21 recovered from the tensor is the true one
  // The one-shot overload agrees.
  const Eigen::Vector3d X = c1.inverse() * Eigen::Vector3d(0.5, -0.2, 8.0);
  EXPECT_LT((transfer_point(T, project(Q1, X), project(Q2, X)) - project(Q3, X)).norm(), 1e-9);
}

TEST(Trifocal, TransferIsTheTriangulatedPointReprojectedAndItsJacobianIsExact) {
  // A rectified rig: with the previous pair on a common row the transfer is eq. (1)'s
  // triangulation projected into the current cameras, even when the two rows disagree.
  const StereoGeometry g{400.0, 0.12, 319.5, 239.5};
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.7);
  const Eigen::Isometry3d motion = random_motion(rng, 0.2, 0.05);  // prev_T_curr
  const StereoTensors T = stereo_trifocal_tensors(g, motion);
  const Eigen::Matrix3d F21 = stereo_fundamental(g);
  // The rig's F21 is the tensors' (up to sign), and makes the epipolar lines rows.
  const Eigen::Matrix3d Ft = fundamental_from_trifocal(T.right);
  EXPECT_LT(std::min((Ft - F21).norm(), (Ft + F21).norm()), 1e-9);
  const Eigen::Vector3d line = F21 * Eigen::Vector3d(100.0, 50.0, 1.0);
  EXPECT_NEAR(line(0), 0.0, 1e-12);
  EXPECT_NEAR(-line(2) / line(1), 50.0, 1e-9);
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d X(std::uniform_real_distribution<double>(-3, 3)(rng),
                            std::uniform_real_distribution<double>(-1, 1)(rng),
                            std::uniform_real_distribution<double>(3, 15)(rng));
    const double row = g.focal_px * X.y() / X.z() + g.cv + noise(rng);
    const Eigen::Vector2d xl(g.focal_px * X.x() / X.z() + g.cu + noise(rng), row);
    const Eigen::Vector2d xr(g.focal_px * (X.x() - g.baseline_m) / X.z() + g.cu + noise(rng), row);
    const double Z = g.depth(xl.x() - xr.x());
    const Eigen::Vector3d Y(Z * (xl.x() - g.cu) / g.focal_px, Z * (row - g.cv) / g.focal_px, Z);
    const Eigen::Vector3d p = motion.inverse() * Y;
    const Eigen::Vector2d want_l(g.focal_px * p.x() / p.z() + g.cu,
                                 g.focal_px * p.y() / p.z() + g.cv);
    const Eigen::Vector2d want_r(g.focal_px * (p.x() - g.baseline_m) / p.z() + g.cu, want_l.y());
    worst = std::max(worst, (transfer_point(T.left, F21, xl, xr).x3 - want_l).norm());
    worst = std::max(worst, (transfer_point(T.right, F21, xl, xr).x3 - want_r).norm());
  }
  EXPECT_LT(worst, 1e-8);

  // The analytic d x3 / d (x1, x2) against central differences, on general views (x2 off its
  // epipolar line too, where l' moves with both inputs).
  Eigen::Matrix3d K;
  K << 400.0, 0.0, 320.0, 0.0, 400.0, 240.0, 0.0, 0.0, 1.0;
  const CameraMatrix P1 = camera_matrix(K, Eigen::Isometry3d::Identity());
  const CameraMatrix P2 = camera_matrix(K, random_motion(rng, 0.5, 0.1));
  const CameraMatrix P3 = camera_matrix(K, random_motion(rng, 0.5, 0.1));
  const TrifocalTensor G = trifocal_tensor(P1, P2, P3);
  const Eigen::Matrix3d F = fundamental_from_trifocal(G);
  const Eigen::Vector3d X(0.4, -0.3, 6.0);
  const Eigen::Vector2d x1 = project(P1, X), x2 = project(P2, X) + Eigen::Vector2d(0.8, -0.6);
  const PointTransfer t = transfer_point(G, F, x1, x2);
  Eigen::Matrix<double, 2, 4> numeric;
  const double h = 1e-4;
  for (int c = 0; c < 4; ++c) {
    Eigen::Vector4d d = Eigen::Vector4d::Zero();
    d(c) = h;
    const Eigen::Vector2d plus = transfer_point(G, F, x1 + d.head<2>(), x2 + d.tail<2>()).x3;
    const Eigen::Vector2d minus = transfer_point(G, F, x1 - d.head<2>(), x2 - d.tail<2>()).x3;
    numeric.col(c) = (plus - minus) / (2 * h);
  }
  EXPECT_GT(t.jacobian.norm(), 0.1);  // not trivially zero
  EXPECT_LT((t.jacobian - numeric).cwiseAbs().maxCoeff(), 1e-6) << t.jacobian << "\n" << numeric;
}

struct Synthetic {
  StereoTracks tracks;
  Eigen::Isometry3d truth;  // prev_T_curr
};

Synthetic make_tracks(const StereoGeometry& g, const Eigen::Isometry3d& prev_T_curr, int n,
                      double noise_px, double outlier_fraction, std::mt19937& rng) {
  std::uniform_real_distribution<double> ux(-5, 5), uy(-1.5, 1.5), uz(3, 20), uu(0, 640),
      uv(0, 480), u01(0, 1);
  std::normal_distribution<double> nn(0.0, noise_px);
  Synthetic s;
  s.truth = prev_T_curr;
  const Eigen::Isometry3d c = prev_T_curr.inverse();
  auto pix = [&](const Eigen::Vector3d& p, double shift) {
    return cv::Point2f(static_cast<float>(g.focal_px * (p.x() - shift) / p.z() + g.cu + nn(rng)),
                       static_cast<float>(g.focal_px * p.y() / p.z() + g.cv + nn(rng)));
  };
  while (static_cast<int>(s.tracks.size()) < n) {
    const Eigen::Vector3d X(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d p = c * X;
    if (p.z() < 2.0) continue;
    s.tracks.prev_left.push_back(pix(X, 0.0));
    s.tracks.prev_right.push_back(pix(X, g.baseline_m));
    if (u01(rng) < outlier_fraction) {  // a wrong temporal match: anywhere in the image
      const float u = static_cast<float>(uu(rng)), v = static_cast<float>(uv(rng));
      s.tracks.curr_left.emplace_back(u, v);
      s.tracks.curr_right.emplace_back(u - 10.0f, v);
    } else {
      s.tracks.curr_left.push_back(pix(p, 0.0));
      s.tracks.curr_right.push_back(pix(p, g.baseline_m));
    }
  }
  return s;
}

// Right-perturbation error of the estimate: truth = estimate * exp(e).
Vector6d motion_error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth) {
  const Eigen::Matrix3d R = est.rotation();
  const Eigen::AngleAxisd aa(R.transpose() * truth.rotation());
  Vector6d e;
  e << R.transpose() * (truth.translation() - est.translation()), aa.angle() * aa.axis();
  return e;
}

// The constant-velocity prediction: the truth off by a draw of the stated prior.
Eigen::Isometry3d draw_prior(const Eigen::Isometry3d& truth, const TrifocalIspkfOptions& o,
                             std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d dt(n(rng), n(rng), n(rng)), dr(n(rng), n(rng), n(rng));
  const Eigen::AngleAxisd aa(truth.rotation());
  const Eigen::Vector3d r = aa.angle() * aa.axis() + o.prior_sigma_rad * dr;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  T.translation() = truth.translation() + o.prior_sigma_m * dt;
  return T;
}

TrifocalIspkfOptions options(double sigma) {
  TrifocalIspkfOptions o;
  o.geometry = {400.0, 0.12, 319.5, 239.5};
  o.pixel_sigma_px = sigma;
  return o;
}

Eigen::Isometry3d drive(double forward_m, double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // optical frame: z forward, y down
  T.linear() = geometry::rot_y(yaw_rad);
  T.translation() = Eigen::Vector3d(0.02, 0.005, forward_m);
  return T;
}

TEST(TrifocalIspkf, RecoversAKnownMotionFromNoisyTracks) {
  const TrifocalIspkfOptions o = options(0.5);
  std::mt19937 rng(3);
  const Synthetic s = make_tracks(o.geometry, drive(0.25, 0.06), 100, 0.5, 0.0, rng);
  const Eigen::Isometry3d prior = draw_prior(s.truth, o, rng);
  const TrifocalIspkfResult r = ispkf_motion(s.tracks, prior, o);
  ASSERT_TRUE(r.ok);
  const Vector6d e = motion_error(r.prev_T_curr, s.truth);
  const Vector6d sd = r.covariance.diagonal().cwiseSqrt();
  std::printf(
      "ISPKF: error t %.4f m r %.5f rad; sigma t %.4f m r %.5f rad; %d iterations, "
      "rms %.3f px, chi2 %.1f\n",
      e.head<3>().norm(), e.tail<3>().norm(), sd.head<3>().norm(), sd.tail<3>().norm(),
      r.iterations, r.rms_px, r.chi2);
  EXPECT_LT(e.head<3>().norm(), 0.02);
  EXPECT_LT(e.tail<3>().norm(), 2e-3);
  EXPECT_LT(sd.head<3>().norm(), 0.03);   // the measurements, not the 0.1 m prior, dominate
  EXPECT_LT(r.iterations, o.iterations);  // it converged
  // The residuals carry the previous pixels' noise too (through the transfer): whitened by
  // that covariance they average one per measurement.
  const double per_dof = r.chi2 / (4.0 * 100 - 6);
  EXPECT_GT(per_dof, 0.75);
  EXPECT_LT(per_dof, 1.3);
  EXPECT_GT(r.rms_px, 0.5);
  // Each error within 4 of its own standard deviation.
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(e(i)), 4.0 * sd(i)) << i;
  // Control: without the update (one iteration from a prior 0.3 m off) the error is large.
  EXPECT_GT(motion_error(draw_prior(s.truth, options(0.5), rng), s.truth).head<3>().norm(), 0.02);
}

// The measurement information the filter reports (its sigma-point linearisation, mapped to the
// right-perturbation convention) against J^T R^-1 J from central differences: J of the
// transfers in the motion, and R from the transfers' numeric sensitivity to the previous pixels.
TEST(TrifocalIspkf, SigmaPointLinearisationMatchesNumericJacobian) {
  const TrifocalIspkfOptions o = options(0.5);
  std::mt19937 rng(4);
  const Synthetic s = make_tracks(o.geometry, drive(0.25, 0.3), 40, 0.5, 0.0, rng);
  const TrifocalIspkfResult r = ispkf_motion(s.tracks, s.truth, o);
  ASSERT_TRUE(r.ok);
  const Eigen::Isometry3d T0 = r.prev_T_curr;
  const Eigen::Matrix3d F21 = stereo_fundamental(o.geometry);
  auto h = [&](const StereoTracks& t, const Eigen::Isometry3d& T, std::size_t i) {
    return Eigen::Vector4d(
        Eigen::Vector4d(t.curr_left[i].x, t.curr_left[i].y, t.curr_right[i].x, t.curr_right[i].y) -
        transfer_residual(t, i, stereo_trifocal_tensors(o.geometry, T), F21));
  };
  auto perturbed = [&](const Vector6d& d) {  // T0 exp(d), translation then rotation
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d w = d.tail<3>();
    if (w.norm() > 0) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    D.translation() = d.head<3>();
    return T0 * D;
  };
  Matrix6d info = Matrix6d::Zero();
  const double e = 1e-6, ep = 0.05;  // the pixels are floats: a wider step for them
  for (std::size_t i = 0; i < s.tracks.size(); ++i) {
    Eigen::Matrix<double, 4, 6> J;
    for (int c = 0; c < 6; ++c) {
      Vector6d d = Vector6d::Zero();
      d(c) = e;
      J.col(c) = (h(s.tracks, perturbed(d), i) - h(s.tracks, perturbed(-d), i)) / (2 * e);
    }
    Eigen::Matrix4d A;
    for (int c = 0; c < 4; ++c) {
      StereoTracks plus = s.tracks, minus = s.tracks;
      cv::Point2f& p = c < 2 ? plus.prev_left[i] : plus.prev_right[i];
      cv::Point2f& m = c < 2 ? minus.prev_left[i] : minus.prev_right[i];
      (c % 2 == 0 ? p.x : p.y) += static_cast<float>(ep);
      (c % 2 == 0 ? m.x : m.y) -= static_cast<float>(ep);
      A.col(c) = (h(plus, T0, i) - h(minus, T0, i)) / (2 * ep);
    }
    const Eigen::Matrix4d R = 0.25 * (Eigen::Matrix4d::Identity() + A * A.transpose());
    info += J.transpose() * R.inverse() * J;
  }
  const double rel = (r.information - info).norm() / info.norm();
  std::printf("information: sigma points vs numeric Jacobian, relative difference %.2g\n", rel);
  EXPECT_LT(rel, 1e-3);
  // Control: the state's own coordinates (t, r) differ from the right perturbation by
  // blockdiag(R^T, Jr): without that mapping the two disagree.
  Matrix6d M = Matrix6d::Identity();
  M.topLeftCorner<3, 3>() = T0.rotation();
  EXPECT_GT((M.transpose() * r.information * M - info).norm() / info.norm(), 1e-2);
}

TEST(TrifocalIspkf, RansacRejectsThirtyPercentOutliers) {
  TrifocalIspkfOptions o = options(0.5);
  std::mt19937 rng(8);
  const Synthetic s = make_tracks(o.geometry, drive(0.3, -0.08), 150, 0.5, 0.3, rng);
  const Eigen::Isometry3d prior = draw_prior(s.truth, o, rng);
  const TrifocalIspkfResult r = ransac_ispkf_motion(s.tracks, prior, o);
  ASSERT_TRUE(r.ok);
  const Vector6d e = motion_error(r.prev_T_curr, s.truth);
  std::printf("RANSAC-ISPKF: %zu of 150 inliers, error t %.4f m r %.5f rad\n", r.inliers.size(),
              e.head<3>().norm(), e.tail<3>().norm());
  EXPECT_GT(r.inliers.size(), 90u);
  EXPECT_LT(r.inliers.size(), 115u);  // ~105 true inliers; outliers stay out
  EXPECT_LT(e.head<3>().norm(), 0.02);
  EXPECT_LT(e.tail<3>().norm(), 2e-3);
  // Control: the same tracks without RANSAC are pulled off by the outliers.
  const TrifocalIspkfResult all = ispkf_motion(s.tracks, prior, o);
  EXPECT_GT(motion_error(all.prev_T_curr, s.truth).head<3>().norm(), 0.05);
}

TEST(TrifocalIspkf, CovarianceIsConsistent) {
  // NEES of the 6-dof motion over Monte-Carlo trials (each its own points, noise and prior
  // draw): a consistent filter averages 6.
  const TrifocalIspkfOptions o = options(0.5);
  std::mt19937 rng(21);
  const int trials = 60;
  double mean = 0.0;
  for (int k = 0; k < trials; ++k) {
    const Synthetic s = make_tracks(o.geometry, drive(0.25, 0.05), 60, 0.5, 0.0, rng);
    const TrifocalIspkfResult r = ispkf_motion(s.tracks, draw_prior(s.truth, o, rng), o);
    ASSERT_TRUE(r.ok);
    const Vector6d e = motion_error(r.prev_T_curr, s.truth);
    mean += e.dot(r.covariance.ldlt().solve(e)) / trials;
  }
  std::printf("ISPKF NEES (6 dof, %d trials): mean %.2f\n", trials, mean);
  EXPECT_GT(mean, 3.0);
  EXPECT_LT(mean, 12.0);
}

TEST(TrifocalIspkf, BadInputsThrow) {
  TrifocalIspkfOptions o = options(0.5);
  std::mt19937 rng(1);
  Synthetic s = make_tracks(o.geometry, drive(0.2, 0.0), 20, 0.0, 0.0, rng);
  s.tracks.curr_right.pop_back();
  EXPECT_THROW(ispkf_motion(s.tracks, s.truth, o), Error);
  s.tracks.curr_right.push_back(s.tracks.curr_left.back());
  EXPECT_NO_THROW(ispkf_motion(s.tracks, s.truth, o));
  EXPECT_THROW(ispkf_motion(s.tracks, s.truth, o, {0, 1, 20}), Error);
  o.prior_sigma_m = 0.0;
  EXPECT_THROW(ransac_ispkf_motion(s.tracks, s.truth, o), Error);
  // A point on the epipole of view 2 has no perpendicular line.
  const StereoTensors T = stereo_trifocal_tensors(options(0.5).geometry, s.truth);
  EXPECT_THROW(
      transfer_point(T.left, Eigen::Matrix3d::Zero(), Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1)),
      Error);
}

}  // namespace
}  // namespace visnav::vision
