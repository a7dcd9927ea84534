#include "visnav/camera/pinhole.hpp"

#include <Eigen/LU>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::camera {

Eigen::Matrix3d Intrinsics::matrix() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

void Intrinsics::validate() const {
  require(width > 0 && height > 0 && width <= 16384 && height <= 16384,
          "camera size {}x{} is impossible (expected 1..16384 pixels each way)", width, height);
  require(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0,
          "camera focal lengths fx={} fy={} must be finite and positive", fx, fy);
  require(std::isfinite(cx) && std::isfinite(cy), "camera principal point must be finite");
}

Intrinsics Intrinsics::scaled(int w, int h) const {
  const double sx = static_cast<double>(w) / width, sy = static_cast<double>(h) / height;
  // Pixel centres: continuous coordinate u + 0.5 scales, so c' = (c + 0.5) s - 0.5.
  return {fx * sx, fy * sy, (cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5, w, h};
}

PinholeCamera::PinholeCamera(const Intrinsics& K, const Distortion& D) : K_(K), D_(D) {
  K_.validate();
  for (double k : D_.k) require(std::isfinite(k), "camera distortion coefficients must be finite");
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xn, Eigen::Matrix2d* J) const {
  const auto& [k1, k2, p1, p2, k3] = D_.k;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  if (J) {
    const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    (*J)(0, 0) = radial + x * dradial_dr2 * 2 * x + 2 * p1 * y + p2 * 6 * x;
    (*J)(0, 1) = x * dradial_dr2 * 2 * y + 2 * p1 * x + p2 * 2 * y;
    (*J)(1, 0) = y * dradial_dr2 * 2 * x + p1 * 2 * x + 2 * p2 * y;
    (*J)(1, 1) = radial + y * dradial_dr2 * 2 * y + p1 * 6 * y + 2 * p2 * x;
  }
  return {xd, yd};
}

Eigen::Vector2d PinholeCamera::undistort(const Eigen::Vector2d& xd) const {
  if (D_.is_zero()) return xd;
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = distort(x, &J) - xd;
    if (r.squaredNorm() < 1e-24) break;
    x -= J.partialPivLu().solve(r);
  }
  return x;
}

Eigen::Vector2d PinholeCamera::normalized_to_pixel(const Eigen::Vector2d& xn,
                                                   Eigen::Matrix2d* J) const {
  Eigen::Matrix2d Jd;
  const Eigen::Vector2d d = distort(xn, J ? &Jd : nullptr);
  if (J) {
    J->row(0) = K_.fx * Jd.row(0);
    J->row(1) = K_.fy * Jd.row(1);
  }
  return {K_.fx * d.x() + K_.cx, K_.fy * d.y() + K_.cy};
}

Eigen::Vector2d PinholeCamera::project(const Eigen::Vector3d& p, Matrix23d* J) const {
  const double iz = 1.0 / p.z();
  const Eigen::Vector2d xn(p.x() * iz, p.y() * iz);
  if (!J) return normalized_to_pixel(xn);
  Eigen::Matrix2d Jn;
  const Eigen::Vector2d px = normalized_to_pixel(xn, &Jn);
  Matrix23d dxn;  // d(x/z, y/z) / d(x, y, z)
  dxn << iz, 0, -p.x() * iz * iz, 0, iz, -p.y() * iz * iz;
  *J = Jn * dxn;
  return px;
}

Eigen::Vector2d PinholeCamera::pixel_to_normalized(const Eigen::Vector2d& px) const {
  return undistort({(px.x() - K_.cx) / K_.fx, (px.y() - K_.cy) / K_.fy});
}

Eigen::Vector3d PinholeCamera::unproject(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xn = pixel_to_normalized(px);
  return {xn.x(), xn.y(), 1.0};
}

bool PinholeCamera::in_image(const Eigen::Vector2d& px, double m) const {
  return px.x() >= -0.5 + m && px.y() >= -0.5 + m && px.x() <= K_.width - 0.5 - m &&
         px.y() <= K_.height - 0.5 - m;
}

std::optional<Eigen::Vector2d> PinholeCamera::project_if_visible(const Eigen::Vector3d& p,
                                                                 double margin_px) const {
  if (p.z() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d px = project(p);
  if (!in_image(px, margin_px)) return std::nullopt;
  return px;
}

double PinholeCamera::half_fov_x() const {
  return std::atan(std::max(K_.cx + 0.5, K_.width - 0.5 - K_.cx) / K_.fx);
}
double PinholeCamera::half_fov_y() const {
  return std::atan(std::max(K_.cy + 0.5, K_.height - 0.5 - K_.cy) / K_.fy);
}

}  // namespace visnav::camera
