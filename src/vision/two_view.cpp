#include "visnav/vision/two_view.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "detail_errors.hpp"

namespace visnav::vision {

double sampson_error_sq(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2) {
  return detail::sampson_sq(F, x1.x(), x1.y(), x2.x(), x2.y());
}

double symmetric_transfer_error_sq(const Eigen::Matrix3d& H, const Eigen::Matrix3d& H_inv,
                                   const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  return detail::symmetric_sq(H, H_inv, x1.x(), x1.y(), x2.x(), x2.y());
}

namespace {
Epipole make_epipole(Eigen::Vector3d e, const EpipoleOptions& options) {
  Epipole out;
  // Sign convention: positive homogeneous scale when finite, so pixel = xy / z is stable.
  if (e.z() < 0) e = -e;
  out.homogeneous = e;
  const double xy = e.head<2>().norm();
  out.direction = xy > 0 ? Eigen::Vector2d(e.head<2>() / xy) : Eigen::Vector2d::Zero();
  if (std::abs(e.z()) * options.max_pixel_norm <= xy || e.z() == 0) {
    out.at_infinity = true;
  } else {
    out.pixel = e.head<2>() / e.z();
  }
  return out;
}
}  // namespace

Epipoles compute_epipoles(const Eigen::Matrix3d& F, const EpipoleOptions& options) {
  Epipoles out;
  const double norm = F.norm();
  if (!(norm > 0) || !F.allFinite()) return out;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F / norm, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  out.rank2_residual = s(1) > 0 ? s(2) / s(1) : 1.0;
  // Conditioning in image-normalised coordinates (pixel F mixes entries of very different
  // magnitude, so its singular values say nothing about the geometry).
  const double half = 0.5 * std::max(options.image_width, options.image_height);
  Eigen::Matrix3d T;
  T << half, 0, 0.5 * options.image_width, 0, half, 0.5 * options.image_height, 0, 0, 1;
  const Eigen::Vector3d sn = Eigen::JacobiSVD<Eigen::Matrix3d>(T.transpose() * F * T).singularValues();
  out.conditioning = sn(0) > 0 ? sn(1) / sn(0) : 0.0;
  out.image1 = make_epipole(svd.matrixV().col(2), options);  // F e1 = 0
  out.image2 = make_epipole(svd.matrixU().col(2), options);  // F^T e2 = 0
  return out;
}

double gric(std::span<const double> sq_errors, double sigma, int d, int k, double lambda3) {
  constexpr double r = 4.0;
  const double n = static_cast<double>(sq_errors.size());
  const double s2 = sigma * sigma;
  double sum = 0;
  for (double e2 : sq_errors) sum += std::min(e2 / s2, lambda3 * (r - d));
  return sum + std::log(r) * d * n + std::log(r * n) * k;
}

std::string check_correspondences(std::span<const Eigen::Vector2d> x1,
                                  std::span<const Eigen::Vector2d> x2, int min_points) {
  if (x1.size() != x2.size())
    return fmt::format("invalid input: {} points in image 1 but {} in image 2", x1.size(),
                       x2.size());
  for (std::size_t i = 0; i < x1.size(); ++i)
    if (!x1[i].allFinite() || !x2[i].allFinite())
      return fmt::format("invalid input: non-finite coordinates at correspondence {}", i);
  if (static_cast<int>(x1.size()) < min_points)
    return fmt::format("too few matches: {} < {}", x1.size(), min_points);
  for (const auto* pts : {&x1, &x2}) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : *pts) c += p;
    c /= static_cast<double>(pts->size());
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (const auto& p : *pts) C += (p - c) * (p - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(C);
    const double big = eig.eigenvalues()(1), small = eig.eigenvalues()(0);
    if (!(big > 1e-18)) return "degenerate: coincident points";
    if (small <= 1e-12 * big) return "degenerate: collinear points";
  }
  return {};
}

TwoViewResult estimate_two_view(std::span<const Eigen::Vector2d> x1,
                                std::span<const Eigen::Vector2d> x2, const TwoViewOptions& options,
                                std::span<const float> scores) {
  TwoViewResult out;
  out.status = check_correspondences(x1, x2, 7);
  if (!out.status.empty()) {
    out.fundamental.status = out.homography.status = out.status;
    return out;
  }
  out.fundamental = estimate_fundamental(x1, x2, options.fundamental, scores);
  out.homography = estimate_homography(x1, x2, options.homography, scores);
  if (!out.fundamental.ok) {
    out.status = "fundamental matrix: " + out.fundamental.status;
    return out;
  }
  out.epipoles = compute_epipoles(out.fundamental.model, options.epipoles);

  const std::size_t n = x1.size();
  std::vector<double> ef(n), eh(n, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) ef[i] = sampson_error_sq(out.fundamental.model, x1[i], x2[i]);
  if (out.homography.ok) {
    const Eigen::Matrix3d Hi = out.homography.model.inverse();
    for (std::size_t i = 0; i < n; ++i)
      eh[i] = 0.25 * symmetric_transfer_error_sq(out.homography.model, Hi, x1[i], x2[i]);
  }
  double sigma = options.gric_sigma_px;
  if (sigma <= 0) {
    // Robust sigma from the F inliers: the median of chi2(1) is 0.455.
    std::vector<double> in;
    for (std::size_t i = 0; i < n; ++i)
      if (out.fundamental.inlier_mask[i]) in.push_back(ef[i]);
    std::nth_element(in.begin(), in.begin() + in.size() / 2, in.end());
    sigma = std::sqrt(std::max(in[in.size() / 2] / 0.455, 1e-4));
    // Not below a tenth of a pixel: exact synthetic data would make any H residual "huge".
    sigma = std::max(sigma, 0.1);
  }
  out.gric_sigma_px = sigma;
  // GRIC over the points that are inliers to either model: gross outliers (mismatches) carry
  // no information about which relation holds, and the bounded residual would otherwise
  // penalise the lower-dimensional H for every mismatch.
  std::vector<double> gf, gh;
  for (std::size_t i = 0; i < n; ++i)
    if (out.fundamental.inlier_mask[i] || (out.homography.ok && out.homography.inlier_mask[i]))
      gf.push_back(ef[i]), gh.push_back(eh[i]);
  out.gric_f = gric(gf, sigma, 3, 7);
  out.gric_h = gric(gh, sigma, 2, 8);
  out.gric_f_all = gric(ef, sigma, 3, 7);
  out.gric_h_all = gric(eh, sigma, 2, 8);
  // Balanced inlier sets: H's own sigma for both models (the median of chi2(2) is 1.386), unless
  // the caller fixed the noise sigma.
  if (options.gric_sigma_px > 0) {
    out.h_sigma_px = options.gric_sigma_px;
  } else if (out.homography.ok) {
    std::vector<double> in;
    for (std::size_t i = 0; i < n; ++i)
      if (out.homography.inlier_mask[i]) in.push_back(eh[i]);
    if (!in.empty()) {
      std::nth_element(in.begin(), in.begin() + in.size() / 2, in.end());
      out.h_sigma_px = std::max(std::sqrt(in[in.size() / 2] / 1.386), 0.1);
    }
  }
  if (out.h_sigma_px > 0) {
    out.gric_f_shared = gric(gf, out.h_sigma_px, 3, 7);
    out.gric_h_shared = gric(gh, out.h_sigma_px, 2, 8);
  }
  constexpr double kChi2Dof2At99 = 9.21;
  int h_outliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool off_h = eh[i] > kChi2Dof2At99 * sigma * sigma;
    h_outliers += off_h;
    if (off_h && out.fundamental.inlier_mask[i]) ++out.parallax_points;
  }
  // kSecondPlane: a robust H2 on the parallax points, and how much closer they lie to it than to H.
  if (options.selection == ModelSelection::kSecondPlane && out.homography.ok &&
      out.parallax_points >= std::max(options.min_parallax_points, 8)) {
    std::vector<Eigen::Vector2d> p1, p2;
    std::vector<double> on_h;
    for (std::size_t i = 0; i < n; ++i)
      if (eh[i] > kChi2Dof2At99 * sigma * sigma && out.fundamental.inlier_mask[i])
        p1.push_back(x1[i]), p2.push_back(x2[i]), on_h.push_back(eh[i]);
    RobustOptions o2 = options.homography;
    o2.sigma_px = sigma;
    const RobustResult h2 = estimate_homography(p1, p2, o2);
    if (h2.ok) {
      const Eigen::Matrix3d H2i = h2.model.inverse();
      std::vector<double> r_h, r_h2;
      for (std::size_t j = 0; j < p1.size(); ++j)
        if (h2.inlier_mask[j]) {
          r_h.push_back(on_h[j]);
          r_h2.push_back(0.25 * symmetric_transfer_error_sq(h2.model, H2i, p1[j], p2[j]));
        }
      out.second_plane_points = static_cast<int>(r_h.size());
      if (!r_h.empty()) {
        std::nth_element(r_h.begin(), r_h.begin() + r_h.size() / 2, r_h.end());
        std::nth_element(r_h2.begin(), r_h2.begin() + r_h2.size() / 2, r_h2.end());
        out.second_plane_gain = std::sqrt(r_h[r_h.size() / 2] /
                                          std::max(r_h2[r_h2.size() / 2], 1e-4 * sigma * sigma));
      }
    }
  }
  bool h = false;
  switch (options.selection) {
    case ModelSelection::kGricInliers: h = out.gric_h < out.gric_f; break;
    case ModelSelection::kGricAll: h = out.gric_h_all < out.gric_f_all; break;
    case ModelSelection::kParallax:
      h = out.homography.ok &&
          (out.parallax_points < options.min_parallax_points ||
           out.parallax_points < options.min_parallax_fraction * h_outliers);
      break;
    case ModelSelection::kSecondPlane:
      h = out.homography.ok && (out.second_plane_points < options.min_parallax_points ||
                                out.second_plane_gain < options.second_plane_gain);
      break;
    case ModelSelection::kGricSharedSigma:
      h = out.homography.ok && out.gric_h_shared < out.gric_f_shared;
      break;
  }
  out.model = h ? TwoViewModel::kHomography : TwoViewModel::kFundamental;
  out.ok = true;
  out.status = out.model == TwoViewModel::kHomography
                   ? "ok: homography preferred (planar scene, pure rotation or short baseline)"
                   : "ok";
  return out;
}

}  // namespace visnav::vision
