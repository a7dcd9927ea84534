#include "visnav/mapping/ground_plane.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>
#include <vector>

#include "visnav/core/error.hpp"

namespace visnav::mapping {

void GroundPlaneOptions::validate() const {
  require(iterations >= 1, "ground plane: iterations must be >= 1");
  require(inlier_threshold_m > 0.0, "ground plane: inlier threshold must be > 0");
  require(up_hint.norm() > 0.0, "ground plane: up hint must be nonzero");
  require(max_tilt_rad > 0.0 && max_tilt_rad <= M_PI / 2, "ground plane: max tilt in (0, pi/2]");
  require(max_samples >= 3 && min_inliers >= 3, "ground plane: sample counts must be >= 3");
}

Eigen::Isometry3d ground_frame(const Eigen::Vector3d& normal, double d) {
  const Eigen::Vector3d n = normal.normalized();
  // Camera centre (origin) minus its height along n: the foot on the plane.
  const Eigen::Vector3d foot = -d * n;
  Eigen::Vector3d fwd = Eigen::Vector3d::UnitZ() - n.z() * n;
  if (fwd.norm() < 1e-6) fwd = Eigen::Vector3d::UnitX() - n.x() * n;  // looking straight down
  fwd.normalize();
  Eigen::Matrix3d R;
  R.col(0) = fwd;
  R.col(1) = n.cross(fwd);
  R.col(2) = n;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = foot;
  return T;
}

namespace {

// n.p + d = 0, n pointing up.
struct Plane {
  Eigen::Vector3d n;
  double d;
};

// Deterministic subsample of the near points; none if fewer than min_inliers are near.
std::optional<std::vector<Eigen::Vector3d>> near_points(const vision::PointCloud& cloud,
                                                        const GroundPlaneOptions& o) {
  std::vector<Eigen::Vector3d> pts;
  std::size_t near = 0;
  for (const auto& p : cloud.points)
    if (p.z() <= o.max_depth_m) ++near;
  if (near < static_cast<std::size_t>(o.min_inliers)) return std::nullopt;
  const std::size_t step = std::max<std::size_t>(1, near / static_cast<std::size_t>(o.max_samples));
  std::size_t k = 0;
  for (const auto& p : cloud.points)
    if (p.z() <= o.max_depth_m && (k++ % step) == 0) pts.push_back(p.cast<double>());
  return pts;
}

// RANSAC over planes through three points, tilted at most max_tilt_rad from `up` and below the
// camera; returns the best inlier count (-1: none) and the plane in *best_plane.
int ransac_plane(const std::vector<Eigen::Vector3d>& pts, const GroundPlaneOptions& o,
                 const Eigen::Vector3d& up, Rng& rng, Plane* best_plane) {
  const double cos_tilt = std::cos(o.max_tilt_rad);
  const double thr = o.inlier_threshold_m;
  int best = -1;
  Eigen::Vector3d best_n = up;
  double best_d = 0.0;
  const std::size_t n_pts = pts.size();
  for (int it = 0; it < o.iterations; ++it) {
    const auto& a = pts[rng.index(n_pts)];
    const auto& b = pts[rng.index(n_pts)];
    const auto& c = pts[rng.index(n_pts)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (len < 1e-9) continue;
    n /= len;
    if (n.dot(up) < 0) n = -n;
    if (n.dot(up) < cos_tilt) continue;
    const double d = -n.dot(a);
    // The ground is below the camera: the camera (origin) must be on the positive side.
    if (d <= 0.0) continue;
    int count = 0;
    for (const auto& p : pts)
      if (std::abs(n.dot(p) + d) < thr) ++count;
    // Prefer more inliers; among similar counts, the lower plane (larger d) is the ground, not a
    // table-top of an obstacle.
    if (count > best || (count == best && d > best_d)) {
      best = count;
      best_n = n;
      best_d = d;
    }
  }
  *best_plane = {best_n, best_d};
  return best;
}

// Least-squares refit (twice, re-selecting inliers).
Plane refit_plane(const std::vector<Eigen::Vector3d>& pts, Plane plane, const Eigen::Vector3d& up,
                  double thr) {
  Eigen::Vector3d n = plane.n;
  double d = plane.d;
  for (int refit = 0; refit < 2; ++refit) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& p : pts)
      if (std::abs(n.dot(p) + d) < thr) {
        mean += p;
        ++count;
      }
    if (count < 3) break;
    mean /= count;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& p : pts)
      if (std::abs(n.dot(p) + d) < thr) C += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    Eigen::Vector3d nn = es.eigenvectors().col(0);
    if (nn.dot(up) < 0) nn = -nn;
    n = nn;
    d = -n.dot(mean);
  }
  return {n, d};
}

}  // namespace

GroundPlaneResult fit_ground_plane(const vision::PointCloud& cloud, const GroundPlaneOptions& o,
                                   Rng& rng) {
  o.validate();
  GroundPlaneResult r;
  const std::optional<std::vector<Eigen::Vector3d>> near = near_points(cloud, o);
  if (!near) return r;
  const std::vector<Eigen::Vector3d>& pts = *near;
  const Eigen::Vector3d up = o.up_hint.normalized();
  const double thr = o.inlier_threshold_m;
  Plane plane;
  if (ransac_plane(pts, o, up, rng, &plane) < o.min_inliers) return r;
  plane = refit_plane(pts, plane, up, thr);
  const Eigen::Vector3d& n = plane.n;
  const double d = plane.d;
  int count = 0;
  double ss = 0.0;
  for (const auto& p : pts) {
    const double e = n.dot(p) + d;
    if (std::abs(e) < thr) {
      ++count;
      ss += e * e;
    }
  }
  r.found = count >= o.min_inliers && d > 0.0;
  r.normal = n;
  r.d = d;
  r.inliers = count;
  r.inlier_fraction = static_cast<double>(count) / static_cast<double>(pts.size());
  r.rms_m = count > 0 ? std::sqrt(ss / count) : 0.0;
  r.camera_height_m = d;
  r.camera_T_ground = ground_frame(n, d);
  return r;
}

}  // namespace visnav::mapping
