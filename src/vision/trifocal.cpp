#include "visnav/vision/trifocal.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::vision {
namespace {

using geometry::Matrix6d;
using geometry::Vector6d;
using Matrix4d = Eigen::Matrix4d;

// Null vector of A (A x = 0) by SVD: the right singular vector of the smallest singular value.
Eigen::Vector3d null_vector(const Eigen::Matrix3d& A) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().col(2);
}

// m_k = x1^i l'_j T_i^{jk}: the bilinear core of the transfer (homogeneous x3).
Eigen::Vector3d contract(const TrifocalTensor& T, const Eigen::Vector3d& x1,
                         const Eigen::Vector3d& l) {
  return x1(0) * T[0].transpose() * l + x1(1) * T[1].transpose() * l + x1(2) * T[2].transpose() * l;
}

// The transfer without throwing: false when l' or x3 is undefined.
bool try_transfer(const TrifocalTensor& T, const Eigen::Matrix3d& F21, const Eigen::Vector2d& x1,
                  const Eigen::Vector2d& x2, PointTransfer& out) {
  const Eigen::Vector3d x1h(x1.x(), x1.y(), 1.0);
  const Eigen::Vector3d le = F21 * x1h;  // epipolar line of x1 in view 2, (a, b, c)
  const double a = le(0), b = le(1);
  if (a * a + b * b < 1e-300) return false;  // x1 on the epipole
  // l' through x2 perpendicular to le: (b, -a, -u2 b + v2 a) (H&Z algorithm 16.1 step (ii)).
  const Eigen::Vector3d lp(b, -a, -x2.x() * b + x2.y() * a);
  const Eigen::Vector3d m = contract(T, x1h, lp);
  if (!(std::abs(m(2)) > 1e-12 * m.head<2>().norm()) || !m.allFinite()) return false;
  const double iw = 1.0 / m(2);
  out.x3 = m.head<2>() * iw;
  // d x3 / d m, then d m through x1 (directly and through l'(le(x1))) and through x2.
  Eigen::Matrix<double, 2, 3> dx_dm;
  dx_dm << iw, 0.0, -m(0) * iw * iw, 0.0, iw, -m(1) * iw * iw;
  Eigen::Matrix<double, 3, 4> dm;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e(c) = 1.0;
    const Eigen::Vector3d dle = F21.col(c);
    const Eigen::Vector3d dlp(dle(1), -dle(0), -x2.x() * dle(1) + x2.y() * dle(0));
    dm.col(c) = contract(T, e, lp) + contract(T, x1h, dlp);
  }
  dm.col(2) = contract(T, x1h, Eigen::Vector3d(0.0, 0.0, -b));
  dm.col(3) = contract(T, x1h, Eigen::Vector3d(0.0, 0.0, a));
  out.jacobian = dx_dm * dm;
  return true;
}

Eigen::Matrix3d intrinsics(const StereoGeometry& g) {
  Eigen::Matrix3d K;
  K << g.focal_px, 0.0, g.cu, 0.0, g.focal_px, g.cv, 0.0, 0.0, 1.0;
  return K;
}

// State (t, r) of prev_T_curr = [exp(r) | t] (the inverse is geometry::isometry_from_vector).
Vector6d to_state(const Eigen::Isometry3d& T) {
  const Eigen::AngleAxisd aa(T.rotation());
  Vector6d x;
  x << T.translation(), aa.angle() * aa.axis();
  return x;
}

// Right Jacobian of SO(3): exp(r + dr) = exp(r) exp(Jr(r) dr) to first order.
Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& r) {
  const double th = r.norm();
  const Eigen::Matrix3d S = geometry::skew(r);
  if (th < 1e-8) return Eigen::Matrix3d::Identity() - 0.5 * S;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(th)) / (th * th) * S +
         (th - std::sin(th)) / (th * th * th) * S * S;
}

// d (t, r) -> the right perturbation (R^T dt, Jr(r) dr) of prev_T_curr.
Matrix6d state_to_right_perturbation(const Vector6d& x) {
  Matrix6d M = Matrix6d::Zero();
  M.topLeftCorner<3, 3>() = geometry::isometry_from_vector(x).rotation().transpose();
  M.bottomRightCorner<3, 3>() = right_jacobian(x.tail<3>());
  return M;
}

// Measurement model of one feature: the previous pair corrected onto a common row (H&Z algorithm
// 16.1 step (i): for a rectified pair the mean row is the optimal correction under equal noise),
// transferred by T_L and T_R. *A: d (transfers) / d (previous u_l, v_l, u_r, v_r).
bool predict_feature(const StereoTracks& t, std::size_t i, const StereoTensors& T,
                     const Eigen::Matrix3d& F21, Eigen::Vector4d& h, Eigen::Matrix4d* A = nullptr) {
  const double row = 0.5 * (t.prev_left[i].y + t.prev_right[i].y);
  const Eigen::Vector2d x1(t.prev_left[i].x, row), x2(t.prev_right[i].x, row);
  PointTransfer pl, pr;
  if (!try_transfer(T.left, F21, x1, x2, pl) || !try_transfer(T.right, F21, x1, x2, pr))
    return false;
  h << pl.x3, pr.x3;
  if (A) {
    for (int s = 0; s < 2; ++s) {
      const Eigen::Matrix<double, 2, 4>& J = s == 0 ? pl.jacobian : pr.jacobian;
      const Eigen::Vector2d dv = 0.5 * (J.col(1) + J.col(3));  // both rows enter the mean
      A->block<2, 1>(2 * s, 0) = J.col(0);
      A->block<2, 1>(2 * s, 1) = dv;
      A->block<2, 1>(2 * s, 2) = J.col(2);
      A->block<2, 1>(2 * s, 3) = dv;
    }
  }
  return true;
}

Eigen::Vector4d observed(const StereoTracks& t, std::size_t i) {
  return {t.curr_left[i].x, t.curr_left[i].y, t.curr_right[i].x, t.curr_right[i].y};
}

bool is_inlier(const Eigen::Vector4d& r, double thr) {
  return r.head<2>().norm() <= thr && r.tail<2>().norm() <= thr;
}

}  // namespace

TrifocalTensor trifocal_tensor(const CameraMatrix& P1, const CameraMatrix& P2,
                               const CameraMatrix& P3) {
  TrifocalTensor T;
  for (int i = 0; i < 3; ++i) {
    Matrix4d M;
    int r = 0;
    for (int k = 0; k < 3; ++k)
      if (k != i) M.row(r++) = P1.row(k);     // ~a^i: P1 without row i
    const double sign = i == 1 ? -1.0 : 1.0;  // (-1)^(i+1) with i from 1
    for (int q = 0; q < 3; ++q)
      for (int s = 0; s < 3; ++s) {
        M.row(2) = P2.row(q);
        M.row(3) = P3.row(s);
        T[static_cast<std::size_t>(i)](q, s) = sign * M.determinant();
      }
  }
  return T;
}

Eigen::Matrix3d fundamental_from_trifocal(const TrifocalTensor& T) {
  Eigen::Matrix3d U, V;  // columns: left and right null vectors of T_i
  for (int i = 0; i < 3; ++i) {
    U.col(i) = null_vector(T[static_cast<std::size_t>(i)].transpose());
    V.col(i) = null_vector(T[static_cast<std::size_t>(i)]);
  }
  const Eigen::Vector3d e2 = null_vector(U.transpose());  // e'^T u_i = 0
  const Eigen::Vector3d e3 = null_vector(V.transpose());  // e''^T v_i = 0
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i) M.col(i) = T[static_cast<std::size_t>(i)] * e3;
  const Eigen::Matrix3d F = geometry::skew(e2) * M;
  require(F.allFinite() && F.norm() > 0.0, "trifocal: degenerate tensor (no fundamental matrix)");
  return F / F.norm();
}

PointTransfer transfer_point(const TrifocalTensor& T, const Eigen::Matrix3d& F21,
                             const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  require(x1.allFinite() && x2.allFinite(), "transfer_point: non-finite pixel");
  PointTransfer out;
  require(try_transfer(T, F21, x1, x2, out),
          "transfer_point: ({}, {}) <-> ({}, {}) transfers to infinity or lies on the epipole",
          x1.x(), x1.y(), x2.x(), x2.y());
  return out;
}

Eigen::Vector2d transfer_point(const TrifocalTensor& T, const Eigen::Vector2d& x1,
                               const Eigen::Vector2d& x2) {
  return transfer_point(T, fundamental_from_trifocal(T), x1, x2).x3;
}

StereoTensors stereo_trifocal_tensors(const StereoGeometry& g,
                                      const Eigen::Isometry3d& prev_T_curr) {
  // Right optical frame = left shifted by the baseline along x: p_r = p_l - (b, 0, 0).
  const Eigen::Matrix3d K = intrinsics(g);
  const Eigen::Vector3d bx(g.baseline_m, 0.0, 0.0);
  const Eigen::Isometry3d c = prev_T_curr.inverse();  // curr_T_prev
  CameraMatrix P1, P2, P3, P4;
  P1 << K, Eigen::Vector3d::Zero();
  P2 << K, -K * bx;
  P3 << K * c.rotation(), K * c.translation();
  P4 << K * c.rotation(), K * (c.translation() - bx);
  return {trifocal_tensor(P1, P2, P3), trifocal_tensor(P1, P2, P4)};
}

Eigen::Matrix3d stereo_fundamental(const StereoGeometry& g) {
  const Eigen::Matrix3d Ki = intrinsics(g).inverse();
  const Eigen::Matrix3d F =
      Ki.transpose() * geometry::skew(Eigen::Vector3d(-g.baseline_m, 0, 0)) * Ki;
  return F / F.norm();
}

void StereoTracks::validate() const {
  require(prev_right.size() == size() && curr_left.size() == size() && curr_right.size() == size(),
          "stereo tracks: {} previous left but {} previous right, {} current left, {} current "
          "right pixels",
          size(), prev_right.size(), curr_left.size(), curr_right.size());
}

void TrifocalIspkfOptions::validate() const {
  geometry.validate();
  require(pixel_sigma_px > 0.0, "trifocal ISPKF: pixel sigma must be > 0, got {}", pixel_sigma_px);
  require(prior_sigma_m > 0.0 && prior_sigma_rad > 0.0,
          "trifocal ISPKF: prior sigmas must be > 0, got {} m and {} rad", prior_sigma_m,
          prior_sigma_rad);
  require(iterations >= 1, "trifocal ISPKF: iterations must be >= 1, got {}", iterations);
  require(ransac_iterations >= 1 && ransac_threshold_px > 0.0 && min_inliers >= 3,
          "trifocal ISPKF: RANSAC needs >= 1 iteration, threshold > 0, >= 3 inliers");
}

Eigen::Vector4d transfer_residual(const StereoTracks& tracks, std::size_t i,
                                  const StereoTensors& tensors, const Eigen::Matrix3d& F21) {
  require(i < tracks.size(), "transfer_residual: track {} of {}", i, tracks.size());
  Eigen::Vector4d h;
  if (!predict_feature(tracks, i, tensors, F21, h))
    return Eigen::Vector4d::Constant(std::numeric_limits<double>::infinity());
  return observed(tracks, i) - h;
}

TrifocalIspkfResult ispkf_motion(const StereoTracks& tracks, const Eigen::Isometry3d& prior,
                                 const TrifocalIspkfOptions& o, const std::vector<int>& use) {
  o.validate();
  tracks.validate();
  std::vector<std::size_t> idx;
  if (use.empty())
    for (std::size_t i = 0; i < tracks.size(); ++i) idx.push_back(i);
  else
    for (int i : use) {
      require(i >= 0 && static_cast<std::size_t>(i) < tracks.size(),
              "trifocal ISPKF: track {} of {}", i, tracks.size());
      idx.push_back(static_cast<std::size_t>(i));
    }
  const std::size_t n = idx.size();
  TrifocalIspkfResult res;
  if (n < 3) return res;
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  const Vector6d x0 = to_state(prior);
  Vector6d p0d;
  p0d << Eigen::Vector3d::Constant(o.prior_sigma_m * o.prior_sigma_m),
      Eigen::Vector3d::Constant(o.prior_sigma_rad * o.prior_sigma_rad);
  const Matrix6d P0inv = p0d.cwiseInverse().asDiagonal();
  // Views 1 and 2 (the previous pair) are the same for every motion: one F21 serves all tensors.
  const Eigen::Matrix3d F21 = stereo_fundamental(o.geometry);

  constexpr int kDim = 6, kSigma = 2 * kDim;
  const double spread = std::sqrt(static_cast<double>(kDim));  // kappa = 0: weights 1 / 12
  std::vector<Eigen::Vector4d> Z(n * kSigma);
  std::vector<char> valid(n);
  Vector6d x = x0;
  Matrix6d S = p0d.asDiagonal();  // the sigma points' spread: the prior, then the posterior
  Matrix6d P = S, info = Matrix6d::Zero();
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::LLT<Matrix6d> llt(S);
    if (llt.info() != Eigen::Success) return res;
    const Matrix6d L = llt.matrixL();
    std::fill(valid.begin(), valid.end(), 1);
    std::array<Vector6d, kSigma> chi;
    for (int j = 0; j < kSigma; ++j) {
      chi[static_cast<std::size_t>(j)] = x + (j < kDim ? spread : -spread) * L.col(j % kDim);
      const StereoTensors T =
          stereo_trifocal_tensors(o.geometry, geometry::isometry_from_vector(chi[static_cast<std::size_t>(j)]));
      for (std::size_t f = 0; f < n; ++f)
        if (valid[f] &&
            !predict_feature(tracks, idx[f], T, F21, Z[f * kSigma + static_cast<std::size_t>(j)]))
          valid[f] = 0;
    }
    // Statistical linearisation per feature, H_f = P_zx S^-1, and the previous pixels' noise
    // through the transfer's Jacobian at the estimate: R_f = sigma^2 (I + A A^T).
    const StereoTensors Tc = stereo_trifocal_tensors(o.geometry, geometry::isometry_from_vector(x));
    const Matrix6d Sinv = S.inverse();
    Matrix6d Hsum = Matrix6d::Zero();
    Vector6d b = Vector6d::Zero();
    int used = 0;
    for (std::size_t f = 0; f < n; ++f) {
      Eigen::Vector4d hc;
      Eigen::Matrix4d A;
      if (!valid[f] || !predict_feature(tracks, idx[f], Tc, F21, hc, &A)) continue;
      Eigen::Vector4d zm = Eigen::Vector4d::Zero();
      for (int j = 0; j < kSigma; ++j) zm += Z[f * kSigma + static_cast<std::size_t>(j)];
      zm /= kSigma;
      Eigen::Matrix<double, 4, 6> Pzx = Eigen::Matrix<double, 4, 6>::Zero();
      for (int j = 0; j < kSigma; ++j)
        Pzx += (Z[f * kSigma + static_cast<std::size_t>(j)] - zm) *
               (chi[static_cast<std::size_t>(j)] - x).transpose();
      Pzx /= kSigma;
      const Eigen::Matrix<double, 4, 6> H = Pzx * Sinv;
      const Eigen::Matrix4d W = (s2 * (Eigen::Matrix4d::Identity() + A * A.transpose())).inverse();
      // The Gauss-Newton form of the update (Sibley 2006, eq. of the iterated measurement
      // update): innovation z - z_hat(x_i) - H (x0 - x_i).
      const Eigen::Vector4d nu = observed(tracks, idx[f]) - zm - H * (x0 - x);
      Hsum += H.transpose() * W * H;
      b += H.transpose() * W * nu;
      ++used;
    }
    if (used < 3) return res;
    P = (P0inv + Hsum).inverse();  // information form: 6x6, not (4n)x(4n)
    info = Hsum;
    const Vector6d xn = x0 + P * b;
    if (!xn.allFinite()) return res;
    const double step = (xn - x).norm();
    x = xn;
    S = P;
    res.iterations = it + 1;
    // Converged (10 nm, 10 nrad) once the spread is the posterior's; the statistical
    // linearisation moves with the spread, so convergence is linear (about x15 per iteration).
    if (it >= 1 && step < 1e-8) break;
  }
  // Residuals at the estimate (the centre, not the sigma-point mean).
  const StereoTensors T = stereo_trifocal_tensors(o.geometry, geometry::isometry_from_vector(x));
  double ss = 0.0;
  int m = 0;
  for (std::size_t f = 0; f < n; ++f) {
    Eigen::Vector4d h;
    Eigen::Matrix4d A;
    if (!predict_feature(tracks, idx[f], T, F21, h, &A)) continue;
    const Eigen::Vector4d r = observed(tracks, idx[f]) - h;
    res.chi2 += r.dot((s2 * (Eigen::Matrix4d::Identity() + A * A.transpose())).inverse() * r);
    ss += r.squaredNorm();
    ++m;
    res.inliers.push_back(static_cast<int>(idx[f]));
  }
  res.rms_px = m > 0 ? std::sqrt(ss / (4.0 * m)) : 0.0;
  res.prev_T_curr = geometry::isometry_from_vector(x);
  const Matrix6d M = state_to_right_perturbation(x);
  res.covariance = M * P * M.transpose();
  const Matrix6d Minv = M.inverse();
  res.information = Minv.transpose() * info * Minv;
  res.ok = m >= 3 && res.covariance.allFinite();
  return res;
}

TrifocalIspkfResult ransac_ispkf_motion(const StereoTracks& tracks, const Eigen::Isometry3d& prior,
                                        const TrifocalIspkfOptions& o) {
  o.validate();
  tracks.validate();
  const int n = static_cast<int>(tracks.size());
  TrifocalIspkfResult best;
  if (n < std::max(3, o.min_inliers)) return best;
  const Eigen::Matrix3d F21 = stereo_fundamental(o.geometry);
  auto inliers_at = [&](const Eigen::Isometry3d& T) {
    const StereoTensors tensors = stereo_trifocal_tensors(o.geometry, T);
    std::vector<int> out;
    for (int i = 0; i < n; ++i)
      if (is_inlier(transfer_residual(tracks, static_cast<std::size_t>(i), tensors, F21),
                    o.ransac_threshold_px))
        out.push_back(i);
    return out;
  };
  // Minimal samples of three features (12 measurements for 6 unknowns), each an ISPKF update
  // from the prior; stop early once the best set makes a better one unlikely (99.9 %).
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best_set;
  TrifocalIspkfOptions sample = o;
  sample.iterations = std::min(o.iterations, 4);
  int needed = o.ransac_iterations;
  for (int it = 0; it < std::min(needed, o.ransac_iterations); ++it) {
    std::vector<int> s;
    while (s.size() < 3) {
      const int k = pick(rng);
      if (std::find(s.begin(), s.end(), k) == s.end()) s.push_back(k);
    }
    const TrifocalIspkfResult h = ispkf_motion(tracks, prior, sample, s);
    if (!h.ok) continue;
    std::vector<int> inl = inliers_at(h.prev_T_curr);
    if (inl.size() <= best_set.size()) continue;
    best_set = std::move(inl);
    const double w = static_cast<double>(best_set.size()) / n;
    const double miss = 1.0 - w * w * w;
    needed = miss <= 1e-12 ? 0 : static_cast<int>(std::ceil(std::log(1e-3) / std::log(miss)));
  }
  if (static_cast<int>(best_set.size()) < o.min_inliers) return best;
  // The final update on all inliers, and once more if the refined motion changes the set.
  best = ispkf_motion(tracks, prior, o, best_set);
  if (!best.ok) return best;
  std::vector<int> again = inliers_at(best.prev_T_curr);
  if (again != best_set && static_cast<int>(again.size()) >= o.min_inliers)
    best = ispkf_motion(tracks, prior, o, again);
  best.ok = best.ok && static_cast<int>(best.inliers.size()) >= o.min_inliers;
  return best;
}

}  // namespace visnav::vision
