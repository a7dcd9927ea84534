#include "visnav/estimation/known_height.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::estimation {

std::optional<Eigen::Vector3d> point_at_known_height(const camera::PinholeCamera& camera,
                                                     const Eigen::Isometry3d& robot_T_camera,
                                                     const Eigen::Vector2d& pixel, double height_m,
                                                     double min_cos) {
  const Eigen::Vector3d ray = robot_T_camera.linear() * camera.unproject(pixel);
  const Eigen::Vector3d origin = robot_T_camera.translation();
  const double rise = height_m - origin.z();
  // lambda along the ray to the plane z = height; it must be ahead of the camera and not grazing.
  if (std::abs(ray.z()) < min_cos * ray.norm()) return std::nullopt;
  const double lambda = rise / ray.z();
  if (!(lambda > 0.0) || !std::isfinite(lambda)) return std::nullopt;
  return origin + lambda * ray;
}

LeastSquaresPose localise_least_squares(const std::vector<Eigen::Vector2d>& goal_points,
                                        const std::vector<Eigen::Vector2d>& robot_points) {
  const std::size_t n = goal_points.size();
  require(n == robot_points.size(), "least-squares localisation: {} goal points but {} seen",
          n, robot_points.size());
  require(n >= 2, "least-squares localisation needs at least 2 features, got {}", n);
  Eigen::MatrixXd A(2 * n, 4);
  Eigen::VectorXd r(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& q = goal_points[i];
    require(q.allFinite() && robot_points[i].allFinite(),
            "least-squares localisation: feature {} is not finite", i);
    A.row(2 * i) << q.x(), q.y(), 1.0, 0.0;
    A.row(2 * i + 1) << q.y(), -q.x(), 0.0, 1.0;
    r.segment<2>(2 * i) = robot_points[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  require(qr.rank() == 4, "least-squares localisation: the {} features are degenerate "
          "(coincident points)", n);
  LeastSquaresPose out;
  out.b = qr.solve(r);
  const double norm = std::hypot(out.b[0], out.b[1]);
  require(norm > 1e-9, "least-squares localisation: no rotation fits the features");
  const double c = out.b[0] / norm, s = out.b[1] / norm;
  // For the rotation R found, the best translation is the mean of q_i - R r_i.
  const Eigen::Matrix2d R = (Eigen::Matrix2d() << c, -s, s, c).finished();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) t += goal_points[i] - R * robot_points[i];
  t /= static_cast<double>(n);
  out.pose = {t.x(), t.y(), std::atan2(s, c)};
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    ss += (R * robot_points[i] + t - goal_points[i]).squaredNorm();
  out.rms_m = std::sqrt(ss / static_cast<double>(n));
  return out;
}

}  // namespace visnav::estimation
