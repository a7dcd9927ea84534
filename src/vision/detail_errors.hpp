#pragma once
// Inline error kernels shared by the robust loop and the public error functions (private).
#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace visnav::vision::detail {

inline double sampson_sq(const Eigen::Matrix3d& F, double x1, double y1, double x2, double y2) {
  const double a0 = F(0, 0) * x1 + F(0, 1) * y1 + F(0, 2);
  const double a1 = F(1, 0) * x1 + F(1, 1) * y1 + F(1, 2);
  const double a2 = F(2, 0) * x1 + F(2, 1) * y1 + F(2, 2);
  const double b0 = F(0, 0) * x2 + F(1, 0) * y2 + F(2, 0);
  const double b1 = F(0, 1) * x2 + F(1, 1) * y2 + F(2, 1);
  const double e = x2 * a0 + y2 * a1 + a2;
  const double g = a0 * a0 + a1 * a1 + b0 * b0 + b1 * b1;
  if (!(g > 1e-300)) return e == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return e * e / g;
}

inline double transfer_sq(const Eigen::Matrix3d& H, double x, double y, double u, double v) {
  const double w = H(2, 0) * x + H(2, 1) * y + H(2, 2);
  if (std::abs(w) < 1e-300) return std::numeric_limits<double>::infinity();
  const double px = (H(0, 0) * x + H(0, 1) * y + H(0, 2)) / w;
  const double py = (H(1, 0) * x + H(1, 1) * y + H(1, 2)) / w;
  return (px - u) * (px - u) + (py - v) * (py - v);
}

inline double symmetric_sq(const Eigen::Matrix3d& H, const Eigen::Matrix3d& Hi, double x1,
                           double y1, double x2, double y2) {
  return transfer_sq(H, x1, y1, x2, y2) + transfer_sq(Hi, x2, y2, x1, y1);
}

}  // namespace visnav::vision::detail
