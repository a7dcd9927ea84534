#include "visnav/estimation/feature_ekf.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"

namespace visnav::estimation {

void FeatureEkfOptions::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  require(positive(axle_length_m), "feature EKF: axle_length_m {} must be > 0", axle_length_m);
  require(positive(sigma_xy0_m) && positive(sigma_theta0_rad) && positive(sigma_feature0_m),
          "feature EKF: the initial sigmas must be > 0");
  require(non_negative(wheel_sigma_fraction) && non_negative(wheel_sigma_floor_m),
          "feature EKF: wheel noise must be >= 0");
  require(non_negative(q_xy_m) && non_negative(q_theta_rad), "feature EKF: Q must be >= 0");
  require(positive(pixel_sigma), "feature EKF: pixel_sigma {} must be > 0", pixel_sigma);
  require(positive(sigma_v_offset0_px), "feature EKF: sigma_v_offset0_px {} must be > 0",
          sigma_v_offset0_px);
  require(positive(gate_chi2), "feature EKF: gate_chi2 {} must be > 0", gate_chi2);
  require(update_iterations >= 1 && update_iterations <= 50,
          "feature EKF: update_iterations {} must be in 1..50", update_iterations);
}

geometry::Pose2 unicycle_motion(const geometry::Pose2& p, double right_m, double left_m,
                                double axle_m, Eigen::Matrix3d* A, Eigen::Matrix<double, 3, 2>* B) {
  const double ds = 0.5 * (right_m + left_m);
  const double dth = (right_m - left_m) / axle_m;
  const double mid = p.theta + 0.5 * dth;
  const double c = std::cos(mid), s = std::sin(mid);
  if (A) *A << 1, 0, -ds * s, 0, 1, ds * c, 0, 0, 1;
  if (B) {
    // d mid / d right = 1 / (2 axle), d mid / d left = -1 / (2 axle).
    const double k = 0.5 / axle_m;
    *B << 0.5 * c - ds * s * k, 0.5 * c + ds * s * k,  //
        0.5 * s + ds * c * k, 0.5 * s - ds * c * k,    //
        1.0 / axle_m, -1.0 / axle_m;
  }
  return {p.x + ds * c, p.y + ds * s, p.theta + dth};
}

Eigen::Vector2d wheel_arcs(const geometry::Pose2& from, const geometry::Pose2& to, double axle_m) {
  const geometry::Pose2 d = from.inverse() * to;
  const double dth = d.theta;
  const double chord = std::hypot(d.x, d.y);
  // Arc length from the chord of a circular arc: chord = 2 R sin(dth/2), arc = R dth.
  const double half = 0.5 * dth;
  const double arc = std::abs(half) < 1e-9 ? chord : chord * half / std::sin(half);
  const double ds = d.x >= 0.0 ? arc : -arc;
  return {ds + 0.5 * axle_m * dth, ds - 0.5 * axle_m * dth};
}

std::optional<Eigen::Vector2d> feature_pixel(const camera::PinholeCamera& camera,
                                             const Eigen::Isometry3d& robot_T_camera,
                                             const geometry::Pose2& pose,
                                             const GroundFeature& feature,
                                             Eigen::Matrix<double, 2, 3>* J_pose,
                                             Eigen::Matrix2d* J_feature) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double dx = feature.position.x() - pose.x, dy = feature.position.y() - pose.y;
  // The feature in the robot frame: R(theta)^T (q - t), at its known height.
  const Eigen::Vector3d p_r(c * dx + s * dy, -s * dx + c * dy, feature.height_m);
  const Eigen::Isometry3d camera_T_robot = robot_T_camera.inverse();
  const Eigen::Vector3d p_c = camera_T_robot * p_r;
  if (!(p_c.z() > 1e-6)) return std::nullopt;
  camera::Matrix23d J_proj;
  const Eigen::Vector2d px = camera.project(p_c, &J_proj);
  const Eigen::Matrix<double, 2, 3> J_r = J_proj * camera_T_robot.linear();
  if (J_pose) {
    Eigen::Matrix3d d;  // d p_r / d (x, y, theta)
    d << -c, -s, p_r.y(), s, -c, -p_r.x(), 0, 0, 0;
    *J_pose = J_r * d;
  }
  if (J_feature) {
    Eigen::Matrix<double, 3, 2> d;  // d p_r / d (X, Y)
    d << c, s, -s, c, 0, 0;
    *J_feature = J_r * d;
  }
  return px;
}

FeatureEkf::FeatureEkf(const FeatureEkfOptions& options, const geometry::Pose2& pose,
                       std::vector<GroundFeature> features)
    : options_(options) {
  options_.validate();
  require(!features.empty(), "feature EKF: no features");
  const auto n = static_cast<Eigen::Index>(features.size());
  // The last state is the image's vertical offset (px): a calibrated principal point (or the
  // mount's pitch) a fraction of a pixel off. With the features at known heights it is what the
  // top and bottom corners move together by, observable; left out, a 0.17 px error of cy (a
  // good Zhang calibration) read as depth from elevation pulled the pose 7 cm and 4.5 deg along
  // the target's weak rotation (docs/ibvs-colour.md).
  x_.resize(3 + 2 * n + 1);
  x_.head<3>() << pose.x, pose.y, pose.theta;
  x_[3 + 2 * n] = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const GroundFeature& f = features[static_cast<std::size_t>(i)];
    require(f.position.allFinite() && std::isfinite(f.height_m),
            "feature EKF: feature {} is not "
            "finite",
            i);
    x_.segment<2>(3 + 2 * i) = f.position;
    heights_.push_back(f.height_m);
  }
  P_ = Eigen::MatrixXd::Zero(x_.size(), x_.size());
  const double sxy = options_.sigma_xy0_m, sth = options_.sigma_theta0_rad;
  P_.topLeftCorner<3, 3>().diagonal() << sxy * sxy, sxy * sxy, sth * sth;
  P_.block(3, 3, 2 * n, 2 * n)
      .diagonal()
      .setConstant(options_.sigma_feature0_m * options_.sigma_feature0_m);
  P_(3 + 2 * n, 3 + 2 * n) = options_.sigma_v_offset0_px * options_.sigma_v_offset0_px;
}

GroundFeature FeatureEkf::feature(std::size_t i) const {
  require(i < heights_.size(), "feature EKF: no feature {}", i);
  return {x_.segment<2>(3 + 2 * static_cast<Eigen::Index>(i)), heights_[i]};
}

void FeatureEkf::reset_pose(const geometry::Pose2& pose) {
  require(std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta),
          "feature EKF: the pose is not finite");
  x_.head<3>() << pose.x, pose.y, geometry::wrap_angle(pose.theta);
  const Eigen::Index m = x_.size() - 3;
  P_.topRightCorner(3, m).setZero();
  P_.bottomLeftCorner(m, 3).setZero();
  const double sxy = options_.sigma_xy0_m, sth = options_.sigma_theta0_rad;
  P_.topLeftCorner<3, 3>().setZero();
  P_.topLeftCorner<3, 3>().diagonal() << sxy * sxy, sxy * sxy, sth * sth;
}

void FeatureEkf::predict(double right_m, double left_m) {
  require(std::isfinite(right_m) && std::isfinite(left_m), "feature EKF: wheel arcs not finite");
  Eigen::Matrix3d A;
  Eigen::Matrix<double, 3, 2> B;
  const geometry::Pose2 next =
      unicycle_motion(pose(), right_m, left_m, options_.axle_length_m, &A, &B);
  x_.head<3>() << next.x, next.y, geometry::wrap_angle(next.theta);
  // P- = A P A^T + sigma_gamma^2 B B^T + Q, with A the identity on the (static) features.
  const Eigen::Index m = x_.size() - 3;
  P_.topLeftCorner<3, 3>() = A * P_.topLeftCorner<3, 3>() * A.transpose();
  P_.topRightCorner(3, m) = A * P_.topRightCorner(3, m);
  P_.bottomLeftCorner(m, 3) = P_.topRightCorner(3, m).transpose();
  const double sg = options_.wheel_sigma_fraction * std::max(std::abs(right_m), std::abs(left_m)) +
                    options_.wheel_sigma_floor_m;
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  Q.diagonal() << options_.q_xy_m * options_.q_xy_m, options_.q_xy_m * options_.q_xy_m,
      options_.q_theta_rad * options_.q_theta_rad;
  P_.topLeftCorner<3, 3>() += sg * sg * B * B.transpose() + Q;
}

EkfUpdate FeatureEkf::update(const std::vector<std::optional<Eigen::Vector2d>>& pixels) {
  return update_impl(pixels, false);
}

EkfUpdate FeatureEkf::update_from_goal(const std::vector<std::optional<Eigen::Vector2d>>& pixels) {
  return update_impl(pixels, true);
}

EkfUpdate FeatureEkf::update_impl(const std::vector<std::optional<Eigen::Vector2d>>& pixels,
                                  bool at_goal) {
  at_goal_ = at_goal;
  const std::size_t n = heights_.size();
  require(pixels.size() == n, "feature EKF: {} pixels for {} features", pixels.size(), n);
  EkfUpdate out;
  out.mahalanobis2.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.accepted.assign(n, false);
  const double r2 = options_.pixel_sigma * options_.pixel_sigma;
  const Eigen::Index dim = x_.size();
  // Gate each feature against the prior on its own (order-independent), then update jointly.
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < n; ++i) {
    if (!pixels[i] || !pixels[i]->allFinite()) continue;
    Eigen::MatrixXd H;
    Eigen::Vector2d nu;
    if (!linearise(x_, i, *pixels[i], H, nu)) continue;
    const Eigen::Matrix2d S = H * P_ * H.transpose() + r2 * Eigen::Matrix2d::Identity();
    const double d2 = nu.dot(S.ldlt().solve(nu));
    out.mahalanobis2[i] = d2;
    if (!(d2 <= options_.gate_chi2)) {
      ++out.gated;
      continue;
    }
    out.accepted[i] = true;
    used.push_back(i);
  }
  out.used = static_cast<int>(used.size());
  if (used.empty()) return out;
  const auto k = static_cast<Eigen::Index>(2 * used.size());
  Eigen::MatrixXd H(k, dim);
  Eigen::VectorXd nu(k);
  // Iterated EKF (Gauss-Newton on the posterior): relinearise at the updated state. A single
  // linearisation from the least-squares start (tens of centimetres, a tenth of a radian off)
  // leaves the filter overconfident from its first frame on.
  const Eigen::VectorXd prior = x_;
  Eigen::VectorXd x = prior;
  Eigen::MatrixXd K;
  for (int iter = 0; iter < options_.update_iterations; ++iter) {
    bool ok = true;
    for (std::size_t j = 0; j < used.size() && ok; ++j) {
      Eigen::MatrixXd Hj;
      Eigen::Vector2d nuj;
      ok = linearise(x, used[j], *pixels[used[j]], Hj, nuj);
      const auto r = static_cast<Eigen::Index>(2 * j);
      if (ok) {
        H.middleRows(r, 2) = Hj;
        nu.segment<2>(r) = nuj;
      }
    }
    if (!ok) break;  // an iterate put a feature behind the camera: keep the last good one
    const Eigen::MatrixXd S = H * P_ * H.transpose() + r2 * Eigen::MatrixXd::Identity(k, k);
    K = P_ * H.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(k, k));
    Eigen::VectorXd dx = prior - x;
    dx[2] = geometry::wrap_angle(dx[2]);
    x = prior + K * (nu - H * dx);
    x[2] = geometry::wrap_angle(x[2]);
  }
  if (K.size() == 0) return out;
  x_ = x;
  // Joseph form: stays symmetric positive definite under rounding.
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(dim, dim) - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + r2 * K * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return out;
}

bool FeatureEkf::linearise(const Eigen::VectorXd& x, std::size_t i, const Eigen::Vector2d& pixel,
                           Eigen::MatrixXd& H, Eigen::Vector2d& innovation) const {
  Eigen::Matrix<double, 2, 3> Jp;
  Eigen::Matrix2d Jf;
  const auto e = static_cast<Eigen::Index>(3 + 2 * i);
  const GroundFeature f{x.segment<2>(e), heights_[i]};
  const geometry::Pose2 pose = at_goal_ ? geometry::Pose2{} : geometry::Pose2{x[0], x[1], x[2]};
  const auto predicted = feature_pixel(options_.camera, options_.robot_T_camera, pose, f, &Jp, &Jf);
  if (!predicted) return false;
  H = Eigen::MatrixXd::Zero(2, x.size());
  if (!at_goal_) H.leftCols<3>() = Jp;
  H.block<2, 2>(0, e) = Jf;
  const Eigen::Index v_offset = x.size() - 1;
  H(1, v_offset) = 1.0;
  innovation = pixel - *predicted - Eigen::Vector2d(0.0, x[v_offset]);
  return true;
}

double pose_nees(const geometry::Pose2& estimate, const Eigen::Matrix3d& covariance,
                 const geometry::Pose2& truth) {
  const Eigen::Vector3d e(estimate.x - truth.x, estimate.y - truth.y,
                          geometry::wrap_angle(estimate.theta - truth.theta));
  return e.dot(covariance.ldlt().solve(e));
}

}  // namespace visnav::estimation
