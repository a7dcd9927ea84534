#include "visnav/vision/homography.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "visnav/vision/fundamental.hpp"

namespace visnav::vision {

std::optional<Eigen::Matrix3d> homography_dlt(std::span<const Eigen::Vector2d> x1,
                                              std::span<const Eigen::Vector2d> x2,
                                              std::span<const double> weights) {
  const std::size_t n = x1.size();
  if (n < 4 || x2.size() != n || (!weights.empty() && weights.size() != n)) return std::nullopt;
  const Eigen::Matrix3d T1 = normalising_transform(x1), T2 = normalising_transform(x2);
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d a = T1 * x1[i].homogeneous();
    const Eigen::Vector3d b = T2 * x2[i].homogeneous();
    // Two rows of b x (H a) = 0.
    Eigen::Matrix<double, 2, 9> A;
    A << 0, 0, 0, -a.x(), -a.y(), -1, b.y() * a.x(), b.y() * a.y(), b.y(),  //
        a.x(), a.y(), 1, 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x();
    const double w = weights.empty() ? 1.0 : weights[i];
    AtA.noalias() += w * A.transpose() * A;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const auto ev = eig.eigenvalues();
  if (ev(1) <= 1e-12 * std::max(ev(8), 1e-300)) return std::nullopt;
  const auto h = eig.eigenvectors().col(0);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = T2.inverse() * Hn * T1;
  const double norm = H.norm();
  if (!(norm > 0) || !std::isfinite(norm)) return std::nullopt;
  H /= norm;
  if (std::abs(H.determinant()) < 1e-15) return std::nullopt;
  return H;
}

HomographyDecomposition decompose_homography(const Eigen::Matrix3d& H, const Eigen::Matrix3d& K,
                                             std::span<const Eigen::Vector2d> x1,
                                             std::span<const Eigen::Vector2d> x2) {
  HomographyDecomposition out;
  if (!H.allFinite() || std::abs(H.determinant()) < 1e-300) {
    out.status = "degenerate: singular homography";
    return out;
  }
  cv::Mat Hc, Kc;
  cv::eigen2cv(H, Hc);
  cv::eigen2cv(K, Kc);
  std::vector<cv::Mat> Rs, ts, ns;
  const int count = cv::decomposeHomographyMat(Hc, Kc, Rs, ts, ns);
  if (count <= 0) {
    out.status = "decomposition failed";
    return out;
  }
  std::vector<int> keep;
  if (!x1.empty() && x1.size() == x2.size()) {
    // Points must be in front of both cameras: the visible-reference-points test.
    const Eigen::Matrix3d Ki = K.inverse();
    std::vector<cv::Point2f> before, after;
    for (std::size_t i = 0; i < x1.size(); ++i) {
      const Eigen::Vector2d a = (Ki * x1[i].homogeneous()).hnormalized();
      const Eigen::Vector2d b = (Ki * x2[i].homogeneous()).hnormalized();
      before.emplace_back(static_cast<float>(a.x()), static_cast<float>(a.y()));
      after.emplace_back(static_cast<float>(b.x()), static_cast<float>(b.y()));
    }
    cv::filterHomographyDecompByVisibleRefpoints(Rs, ns, before, after, keep);
  }
  if (keep.empty())
    for (int i = 0; i < count; ++i) keep.push_back(i);
  out.num_solutions = static_cast<int>(keep.size());
  // The remaining ambiguity (usually two) is resolved by the plane facing camera 1 most
  // directly: normal closest to the optical axis (the plane is seen, not grazed).
  int best = keep.front();
  double best_score = -2.0;
  for (int i : keep) {
    Eigen::Vector3d nrm;
    cv::cv2eigen(ns[i], nrm);
    const double score = std::abs(nrm.z()) / std::max(nrm.norm(), 1e-300);
    if (score > best_score) best_score = score, best = i;
  }
  cv::cv2eigen(Rs[best], out.rotation);
  cv::cv2eigen(ts[best], out.translation);
  cv::cv2eigen(ns[best], out.normal);
  out.ok = true;
  out.status = "ok";
  return out;
}

namespace {
// Residuals (2 per point) whose squares sum to the Sampson error of x2 x (H x1) = 0 (Hartley and
// Zisserman, 2nd ed., section 4.2.6, eq. (4.13)): eps^T (J J^T)^-1 eps with eps the two algebraic
// rows of the DLT and J their derivatives with respect to (x1, y1, x2, y2), the first-order
// geometric error of both points (the Gold Standard's cost without the corrected points).
// r = L^-1 eps with L L^T = J J^T. False when J J^T is singular (a point mapped to infinity).
bool sampson_residuals(const Eigen::Matrix3d& H, std::span<const Eigen::Vector2d> x1,
                       std::span<const Eigen::Vector2d> x2, Eigen::VectorXd& r) {
  r.resize(2 * static_cast<Eigen::Index>(x1.size()));
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d hx = H * x1[i].homogeneous();
    const double xp = x2[i].x(), yp = x2[i].y();
    // eps1 = -h2.X + y2 h3.X, eps2 = h1.X - x2 h3.X; d eps1 / d(x1, y1, x2, y2) = (a, b, 0, w),
    // d eps2 / d(...) = (c, d, -w, 0), w = h3.X.
    const double e1 = -hx.y() + yp * hx.z(), e2 = hx.x() - xp * hx.z();
    const double a = -H(1, 0) + yp * H(2, 0), b = -H(1, 1) + yp * H(2, 1);
    const double c = H(0, 0) - xp * H(2, 0), d = H(0, 1) - xp * H(2, 1), w = hx.z();
    Eigen::Matrix2d JJt;
    JJt << a * a + b * b + w * w, a * c + b * d, a * c + b * d, c * c + d * d + w * w;
    const Eigen::LLT<Eigen::Matrix2d> llt(JJt);
    if (llt.info() != Eigen::Success) return false;
    r.segment<2>(2 * i) = llt.matrixL().solve(Eigen::Vector2d(e1, e2));
    if (!r.segment<2>(2 * i).allFinite()) return false;
  }
  return true;
}
}  // namespace

double homography_sampson_error_sq(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                   const Eigen::Vector2d& x2) {
  Eigen::VectorXd r;
  if (!sampson_residuals(H, std::span(&x1, 1), std::span(&x2, 1), r))
    return std::numeric_limits<double>::infinity();
  return r.squaredNorm();
}

Eigen::Matrix3d refine_homography_sampson(const Eigen::Matrix3d& H0,
                                          std::span<const Eigen::Vector2d> x1,
                                          std::span<const Eigen::Vector2d> x2,
                                          int max_iterations) {
  Eigen::Matrix3d H = H0 / H0.norm();
  const std::size_t n = std::min(x1.size(), x2.size());
  Eigen::VectorXd r, rt;
  if (n < 5 || !sampson_residuals(H, x1.first(n), x2.first(n), r)) return H;
  double cost = r.squaredNorm(), lambda = 1e-3;
  Eigen::MatrixXd J(r.size(), 9);
  for (int it = 0; it < max_iterations; ++it) {
    // Central differences on the 9 entries (the scale direction is left to the damping and
    // removed by the renormalisation after each step).
    for (int k = 0; k < 9; ++k) {
      const double h = 1e-6;
      Eigen::Matrix3d Hp = H, Hm = H;
      Hp(k / 3, k % 3) += h;
      Hm(k / 3, k % 3) -= h;
      Eigen::VectorXd rp, rm;
      if (!sampson_residuals(Hp, x1.first(n), x2.first(n), rp) ||
          !sampson_residuals(Hm, x1.first(n), x2.first(n), rm))
        return H;
      J.col(k) = (rp - rm) / (2 * h);
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      Ad.diagonal() += lambda * (A.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd d = Ad.ldlt().solve(-g);
      Eigen::Matrix3d Hn = H;
      for (int k = 0; k < 9; ++k) Hn(k / 3, k % 3) += d(k);
      Hn /= Hn.norm();
      if (sampson_residuals(Hn, x1.first(n), x2.first(n), rt) && rt.squaredNorm() < cost) {
        const double gain = cost - rt.squaredNorm();
        H = Hn;
        r = rt;
        cost = rt.squaredNorm();
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain < 1e-10 * cost) return H;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return H;
}

}  // namespace visnav::vision
