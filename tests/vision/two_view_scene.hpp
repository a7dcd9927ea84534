#pragma once
// Synthetic two-view scenes with ground truth for the two-view tests and benchmarks: random 3D
// points seen by two pinhole cameras, pixel noise and a fraction of random outliers.
#include <Eigen/Geometry>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::vision::testing {

struct SceneSpec {
  int num_points = 500;
  double noise_px = 1.0;
  double outlier_ratio = 0.3;
  bool planar = false;  ///< all points on one plane
  /// Camera 2 pose: x_cam2 = R x_cam1 + t (optical frames).
  Eigen::Matrix3d R = geometry::rot_y(0.15);
  Eigen::Vector3d t = Eigen::Vector3d(0.6, 0.0, -1.0);
  std::uint64_t seed = 7;
};

struct Scene {
  camera::PinholeCamera camera;
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<bool> inlier;
  std::vector<float> scores;  ///< lower = better; outliers tend to score worse
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();  ///< ground truth, unit norm
  Eigen::Vector3d e1 = Eigen::Vector3d::Zero(), e2 = Eigen::Vector3d::Zero();  ///< homogeneous
};

inline Eigen::Matrix3d skew3(const Eigen::Vector3d& a) { return geometry::skew(a); }

inline Scene make_scene(const SceneSpec& s) {
  Scene sc;
  camera::Intrinsics K;  // 640x480, f = 400
  sc.camera = camera::PinholeCamera(K);
  const Eigen::Matrix3d Km = K.matrix();
  Rng rng(s.seed);
  const int n_out = static_cast<int>(s.outlier_ratio * s.num_points + 0.5);
  const int n_in = s.num_points - n_out;
  int guard = 0;
  while (static_cast<int>(sc.x1.size()) < n_in && guard++ < 100000) {
    Eigen::Vector3d X;
    if (s.planar) {
      const double u = rng.uniform(-4, 4), v = rng.uniform(-3, 3);
      X = Eigen::Vector3d(u, v, 7.0 + 0.3 * u - 0.2 * v);
    } else {
      X = Eigen::Vector3d(rng.uniform(-5, 5), rng.uniform(-3, 3), rng.uniform(4, 14));
    }
    const auto p1 = sc.camera.project_if_visible(X, 2.0);
    const auto p2 = sc.camera.project_if_visible(s.R * X + s.t, 2.0);
    if (!p1 || !p2) continue;
    sc.x1.push_back(*p1 + Eigen::Vector2d(rng.normal(0, s.noise_px), rng.normal(0, s.noise_px)));
    sc.x2.push_back(*p2 + Eigen::Vector2d(rng.normal(0, s.noise_px), rng.normal(0, s.noise_px)));
    sc.inlier.push_back(true);
    sc.scores.push_back(static_cast<float>(rng.uniform(0.0, 1.0)));
  }
  for (int i = 0; i < n_out; ++i) {
    sc.x1.emplace_back(rng.uniform(0, K.width - 1), rng.uniform(0, K.height - 1));
    sc.x2.emplace_back(rng.uniform(0, K.width - 1), rng.uniform(0, K.height - 1));
    sc.inlier.push_back(false);
    sc.scores.push_back(static_cast<float>(rng.uniform(0.3, 1.3)));
  }
  // Shuffle so that outliers are not at the end.
  for (std::size_t i = sc.x1.size(); i > 1; --i) {
    const std::size_t j = rng.index(i);
    std::swap(sc.x1[i - 1], sc.x1[j]);
    std::swap(sc.x2[i - 1], sc.x2[j]);
    std::swap(sc.scores[i - 1], sc.scores[j]);
    const bool tmp = sc.inlier[i - 1];
    sc.inlier[i - 1] = sc.inlier[j];
    sc.inlier[j] = tmp;
  }
  const Eigen::Matrix3d Ki = Km.inverse();
  sc.F = Ki.transpose() * skew3(s.t) * s.R * Ki;
  sc.F /= sc.F.norm();
  sc.e1 = Km * (-s.R.transpose() * s.t);
  sc.e2 = Km * s.t;
  return sc;
}

/// Pixel distance between an estimated homogeneous epipole and the truth (inf if either is at
/// infinity).
inline double epipole_error_px(const Eigen::Vector3d& est, const Eigen::Vector3d& truth) {
  if (std::abs(est.z()) < 1e-12 || std::abs(truth.z()) < 1e-12)
    return std::numeric_limits<double>::infinity();
  return (est.hnormalized() - truth.hnormalized()).norm();
}

}  // namespace visnav::vision::testing
