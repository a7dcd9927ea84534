#include "visnav/vision/homography.hpp"

#include <Eigen/Dense>
#include <cmath>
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

}  // namespace visnav::vision
