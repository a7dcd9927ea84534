#include "visnav/vision/visual_odometry.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::vision {
namespace {

int hamming(const cv::Mat& a, int i, const cv::Mat& b, int j) {
  const auto* p = a.ptr<std::uint64_t>(i);
  const auto* q = b.ptr<std::uint64_t>(j);
  int d = 0;
  for (int k = 0; k < a.cols / 8; ++k) d += std::popcount(p[k] ^ q[k]);
  return d;
}

void to_grey(const cv::Mat& in, cv::Mat& out) {
  require(!in.empty() && in.depth() == CV_8U, "visual odometry: need 8-bit images");
  if (in.channels() == 3)
    cv::cvtColor(in, out, cv::COLOR_BGR2GRAY);
  else
    in.copyTo(out);
}

// T "to the power" s: the rotation's angle and the translation scaled by s (exact for a pure
// rotation or translation, close for the arcs a robot drives between frames: a prediction).
Eigen::Isometry3d scaled_motion(const Eigen::Isometry3d& T, double s) {
  const Eigen::AngleAxisd aa(T.rotation());
  return geometry::make_isometry(Eigen::AngleAxisd(s * aa.angle(), aa.axis()).toRotationMatrix(),
                                 s * T.translation());
}

}  // namespace

void VisualOdometryOptions::validate() const {
  geometry.validate();
  require(bucket_cols >= 1 && bucket_rows >= 1 && features_per_bucket >= 1,
          "visual odometry: bucketing needs >= 1 bucket and feature per bucket");
  require(max_disparity > min_disparity && min_disparity > 0.0,
          "visual odometry: need 0 < min disparity < max disparity");
  require(ransac_iterations >= 1 && ransac_threshold_px > 0.0 && min_inliers >= 6,
          "visual odometry: RANSAC needs >= 1 iteration, threshold > 0, >= 6 inliers");
  require(pixel_sigma_px > 0.0, "visual odometry: pixel sigma must be > 0");
  require(max_condition > 1.0, "visual odometry: max condition must be > 1, got {}", max_condition);
  require(max_reference_gap >= 1, "visual odometry: max reference gap must be >= 1, got {}",
          max_reference_gap);
  require(seed_inlier_fraction >= 0.0 && seed_inlier_fraction <= 1.0,
          "visual odometry: seed inlier fraction must be in 0..1, got {}", seed_inlier_fraction);
  require(ispkf_prior_sigma_m > 0.0 && ispkf_prior_sigma_rad > 0.0 && ispkf_iterations >= 1,
          "visual odometry: ISPKF prior sigmas must be > 0 and iterations >= 1");
}

double planar_pose_nees(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth,
                        const Matrix6d& cov) {
  // Right-perturbation error: truth = est * exp(e), e = (R^T (t_true - t_est), log(R^T R_true)).
  const Eigen::Matrix3d R = est.rotation();
  const Eigen::Vector3d et = R.transpose() * (truth.translation() - est.translation());
  const Eigen::AngleAxisd aa(R.transpose() * truth.rotation());
  const Eigen::Vector3d er = aa.angle() * aa.axis();
  const Eigen::Vector3d e(et.x(), et.z(), er.y());
  constexpr int idx[3] = {0, 2, 4};
  Eigen::Matrix3d P;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P(i, j) = cov(idx[i], idx[j]);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(P);
  require(ldlt.info() == Eigen::Success && ldlt.isPositive() && P.diagonal().minCoeff() > 0.0,
          "planar_pose_nees: covariance is not positive definite");
  return e.dot(ldlt.solve(e));
}

double refine_stereo_pose(const std::vector<Eigen::Vector3d>& points,
                          const std::vector<cv::Point2f>& left,
                          const std::vector<cv::Point2f>& right, const StereoGeometry& g,
                          int iterations, Eigen::Isometry3d& T, Matrix6d* information) {
  require(left.size() == points.size() && right.size() == points.size(),
          "refine stereo pose: {} points but {} left and {} right pixels", points.size(),
          left.size(), right.size());
  require(iterations >= 0, "refine stereo pose: iterations must be >= 0, got {}", iterations);
  const double f = g.focal_px, b = g.baseline_m;
  Matrix6d H = Matrix6d::Zero();
  double rms = 0.0;
  for (int it = 0; it <= iterations; ++it) {
    H.setZero();
    geometry::Vector6d rhs = geometry::Vector6d::Zero();
    double ss = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p = T * points[i];
      if (p.z() < 1e-3) continue;
      const double iz = 1.0 / p.z(), iz2 = iz * iz;
      const double r[3] = {f * p.x() * iz + g.cu - left[i].x, f * p.y() * iz + g.cv - left[i].y,
                           f * (p.x() - b) * iz + g.cu - right[i].x};
      // d residual / d p (rows: u_l, v_l, u_r).
      Eigen::Matrix3d Jp;
      Jp << f * iz, 0, -f * p.x() * iz2, 0, f * iz, -f * p.y() * iz2, f * iz, 0,
          -f * (p.x() - b) * iz2;
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = Jp;
      J.rightCols<3>() = -Jp * geometry::skew(p);  // d p / d w = -[p]x (left perturbation)
      const Eigen::Vector3d rv(r[0], r[1], r[2]);
      H += J.transpose() * J;
      rhs -= J.transpose() * rv;
      ss += rv.squaredNorm();
      ++n;
    }
    rms = n > 0 ? std::sqrt(ss / (3.0 * n)) : 0.0;
    if (it == iterations || n < 3) break;
    const geometry::Vector6d dx = H.ldlt().solve(rhs);
    if (!dx.allFinite()) break;
    T = geometry::isometry_from_vector(dx) * T;
    if (dx.norm() < 1e-10) {
      iterations = it + 1;  // one more pass to get H and rms at the solution
    }
  }
  if (information) *information = H;
  return rms;
}

namespace {

// Information matrix of curr_T_prev (left perturbation, as refine_stereo_pose) with each
// residual's covariance sigma^2 (I + A G G^T A^T): the current pixels' noise plus the previous
// frame's triangulation noise carried by the point (G = d point / d (u_l, v_l, u_r) of eq. (1),
// A = d residual / d point). Without the second term the covariance is several times too small:
// the points are measurements too. *chi2: sum of the whitened squared residuals.
Matrix6d weighted_information(const std::vector<Eigen::Vector3d>& points,
                              const std::vector<cv::Point2f>& left,
                              const std::vector<cv::Point2f>& right, const StereoGeometry& g,
                              const Eigen::Isometry3d& T, double sigma2, double* chi2) {
  const double f = g.focal_px, b = g.baseline_m;
  Matrix6d H = Matrix6d::Zero();
  *chi2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& X = points[i];
    const Eigen::Vector3d p = T * X;
    if (p.z() < 1e-3 || X.z() < 1e-3) continue;
    const double d = f * b / X.z();  // previous-frame disparity
    Eigen::Matrix3d G;               // columns: d X / d u_l, d v_l, d u_r
    G << X.z() / f - X.x() / d, 0.0, X.x() / d, -X.y() / d, X.z() / f, X.y() / d, -X.z() / d, 0.0,
        X.z() / d;
    const double iz = 1.0 / p.z(), iz2 = iz * iz;
    Eigen::Matrix3d Jp;
    Jp << f * iz, 0, -f * p.x() * iz2, 0, f * iz, -f * p.y() * iz2, f * iz, 0,
        -f * (p.x() - b) * iz2;
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = Jp;
    J.rightCols<3>() = -Jp * geometry::skew(p);
    const Eigen::Matrix3d A = Jp * T.rotation() * G;
    const Eigen::Matrix3d S = sigma2 * (Eigen::Matrix3d::Identity() + A * A.transpose());
    const Eigen::Matrix3d W = S.inverse();
    const Eigen::Vector3d r(f * p.x() * iz + g.cu - left[i].x, f * p.y() * iz + g.cv - left[i].y,
                            f * (p.x() - b) * iz + g.cu - right[i].x);
    H += J.transpose() * W * J;
    *chi2 += r.dot(W * r);
  }
  return H;
}

}  // namespace

StereoVisualOdometry::StereoVisualOdometry(const VisualOdometryOptions& options)
    : options_(options) {
  options_.validate();
  fast_ = cv::FastFeatureDetector::create(options_.fast_threshold, true);
  orb_ = cv::ORB::create(1000, 1.2f, 1, 19, 0, 2, cv::ORB::HARRIS_SCORE, 19, 20);
}

void StereoVisualOdometry::reset() {
  has_prev_ = false;
  pose_ = Eigen::Isometry3d::Identity();
  last_motion_ = Eigen::Isometry3d::Identity();
  pose_cov_.setZero();
  reference_pose_ = Eigen::Isometry3d::Identity();
  reference_cov_.setZero();
  reference_gap_ = 1;
  reference_stamp_ = last_stamp_ = last_motion_dt_ = std::numeric_limits<double>::quiet_NaN();
  frames_ = 0;
}

void StereoVisualOdometry::detect(const cv::Mat& grey, std::vector<cv::KeyPoint>& out) {
  kps_.clear();
  fast_->detect(grey, kps_);
  // Bucketing (the paper's Fig. 4): strongest features_per_bucket per rectangle, so the features
  // spread over the whole image and the motion is well conditioned.
  const int bc = options_.bucket_cols, br = options_.bucket_rows;
  const int border = 12;  // ORB needs a 19-pixel patch (and its smoothing)
  std::sort(kps_.begin(), kps_.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  std::vector<int> count(static_cast<std::size_t>(bc * br), 0);
  out.clear();
  for (const auto& k : kps_) {
    if (k.pt.x < border || k.pt.y < border || k.pt.x >= grey.cols - border ||
        k.pt.y >= grey.rows - border)
      continue;
    const int cx = std::min(bc - 1, static_cast<int>(k.pt.x * bc / grey.cols));
    const int cy = std::min(br - 1, static_cast<int>(k.pt.y * br / grey.rows));
    int& c = count[static_cast<std::size_t>(cy * bc + cx)];
    if (c >= options_.features_per_bucket) continue;
    ++c;
    cv::KeyPoint kp = k;
    kp.size = 19.0f;
    kp.octave = 0;
    kp.angle = 0.0f;  // upright: the robot does not roll
    out.push_back(kp);
  }
}

void StereoVisualOdometry::extract(const cv::Mat& left, const cv::Mat& right, FrameFeatures& f) {
  to_grey(left, grey_l_);
  to_grey(right, grey_r_);
  require(grey_l_.size() == grey_r_.size(), "visual odometry: left and right differ in size");
  detect(grey_l_, kps_l_);
  // The right image gets a denser set so that every left feature finds its partner.
  const int keep = options_.features_per_bucket;
  options_.features_per_bucket = keep * 2;
  detect(grey_r_, kps_r_);
  options_.features_per_bucket = keep;
  cv::Mat dl, dr;
  orb_->compute(grey_l_, kps_l_, dl);
  orb_->compute(grey_r_, kps_r_, dr);

  // Stereo matching along rows (rectified), mutual best, disparity within range.
  std::vector<int> best_r(kps_l_.size(), -1);
  std::vector<int> best_l(kps_r_.size(), -1), best_l_d(kps_r_.size(), 1 << 30);
  for (std::size_t i = 0; i < kps_l_.size(); ++i) {
    int bd = 1 << 30, bj = -1;
    for (std::size_t j = 0; j < kps_r_.size(); ++j) {
      const double dy = std::abs(kps_l_[i].pt.y - kps_r_[j].pt.y);
      const double disp = kps_l_[i].pt.x - kps_r_[j].pt.x;
      if (dy > options_.max_row_error_px + 1.0 || disp < 0.0 || disp > options_.max_disparity)
        continue;
      const int d = hamming(dl, static_cast<int>(i), dr, static_cast<int>(j));
      if (d < bd) {
        bd = d;
        bj = static_cast<int>(j);
      }
      if (d < best_l_d[j]) {
        best_l_d[j] = d;
        best_l[j] = static_cast<int>(i);
      }
    }
    if (bj >= 0 && bd <= options_.max_descriptor_distance) best_r[i] = bj;
  }
  std::vector<cv::Point2f> pl, pr;
  std::vector<int> il, ir;
  for (std::size_t i = 0; i < kps_l_.size(); ++i) {
    const int j = best_r[i];
    if (j < 0 || best_l[static_cast<std::size_t>(j)] != static_cast<int>(i)) continue;
    pl.push_back(kps_l_[i].pt);
    pr.push_back(kps_r_[static_cast<std::size_t>(j)].pt);
    il.push_back(static_cast<int>(i));
    ir.push_back(j);
  }
  const cv::TermCriteria crit(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 10, 0.01);
  if (!pl.empty()) {
    cv::cornerSubPix(grey_l_, pl, cv::Size(3, 3), cv::Size(-1, -1), crit);
    cv::cornerSubPix(grey_r_, pr, cv::Size(3, 3), cv::Size(-1, -1), crit);
  }
  f.left.clear();
  f.right.clear();
  f.points.clear();
  f.desc_left.create(0, dl.cols, dl.type());
  f.desc_right.create(0, dr.cols, dr.type());
  std::vector<int> keep_l, keep_r;
  const StereoGeometry& g = options_.geometry;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const double disp = pl[k].x - pr[k].x;
    if (std::abs(pl[k].y - pr[k].y) > options_.max_row_error_px || disp < options_.min_disparity ||
        disp > options_.max_disparity)
      continue;
    // Eq. (1) with the mean row of the two observations.
    const double Z = g.depth(disp);
    const double y = 0.5 * (pl[k].y + pr[k].y);
    f.points.emplace_back(Z * (pl[k].x - g.cu) / g.focal_px, Z * (y - g.cv) / g.focal_px, Z);
    f.left.push_back(pl[k]);
    f.right.push_back(pr[k]);
    keep_l.push_back(il[k]);
    keep_r.push_back(ir[k]);
  }
  f.desc_left.create(static_cast<int>(keep_l.size()), dl.cols, dl.type());
  f.desc_right.create(static_cast<int>(keep_r.size()), dr.cols, dr.type());
  for (std::size_t k = 0; k < keep_l.size(); ++k) {
    dl.row(keep_l[k]).copyTo(f.desc_left.row(static_cast<int>(k)));
    dr.row(keep_r[k]).copyTo(f.desc_right.row(static_cast<int>(k)));
  }
}

// The previous frame's points matched in the current pair.
struct StereoVisualOdometry::Matches {
  std::vector<Eigen::Vector3d> pts;  // previous left frame
  std::vector<cv::Point3f> pts_cv;   // the same, for OpenCV
  std::vector<cv::Point2f> ol, orr;  // current left and right pixels
  std::vector<cv::Point2f> pl, pr;   // previous left and right pixels (the trifocal transfer's)
};

const VisualOdometryStep& StereoVisualOdometry::process(const cv::Mat& left, const cv::Mat& right,
                                                         double stamp) {
  require(!left.empty() && !right.empty(), "visual odometry: empty image");
  require(left.size() == right.size(), "visual odometry: left is {}x{} but right is {}x{}",
          left.cols, left.rows, right.cols, right.rows);
  require(!std::isinf(stamp), "visual odometry: the frame's stamp is infinite");
  step_ = VisualOdometryStep{};
  // A frame no newer than the last one is an old frame delivered again: its motion would run
  // the pose back and the constant-velocity model with it.
  if (std::isfinite(stamp) && std::isfinite(last_stamp_) && stamp <= last_stamp_) {
    step_.stale = true;
    return step_;
  }
  extract(left, right, curr_);
  step_.features = static_cast<int>(curr_.points.size());
  ++frames_;
  if (!has_prev_) {
    std::swap(prev_, curr_);
    has_prev_ = true;
    reference_stamp_ = last_stamp_ = stamp;
    return step_;
  }
  const Eigen::Isometry3d ref_T_curr = predict(stamp);
  Eigen::Isometry3d curr_T_ref = ref_T_curr.inverse();
  const Matches m = match_previous(curr_T_ref);
  step_.matches = static_cast<int>(m.pts.size());
  step_.seeded = false;
  step_.condition = 0.0;
  const bool ok = step_.matches >= options_.min_inliers && estimate_motion(m, curr_T_ref);
  accumulate(ok, curr_T_ref);
  if (ok && (reference_gap_ == 1 || std::isfinite(stamp - reference_stamp_))) {
    // The velocity model: this motion, over the time it took (per frame without stamps).
    last_motion_ = curr_T_ref.inverse();
    last_motion_dt_ = stamp - reference_stamp_;
  }
  last_stamp_ = stamp;
  // A failed pair keeps the last good one as the reference (a blurred frame's features would
  // fail the next match too), unless the gap grows too long to match across.
  if (ok || reference_gap_ >= options_.max_reference_gap) {
    std::swap(prev_, curr_);
    reference_pose_ = pose_;
    reference_cov_ = pose_cov_;
    reference_stamp_ = stamp;
    reference_gap_ = 1;
  } else {
    ++reference_gap_;
  }
  return step_;
}

Eigen::Isometry3d StereoVisualOdometry::predict(double stamp) const {
  // Constant velocity in time when the stamps are known (the gap may hold dropped frames), else
  // per frame since the reference.
  const double dt = stamp - reference_stamp_;
  if (std::isfinite(dt) && std::isfinite(last_motion_dt_) && last_motion_dt_ > 0.0 && dt > 0.0)
    return scaled_motion(last_motion_, dt / last_motion_dt_);
  Eigen::Isometry3d ref_T_curr = last_motion_;
  for (int k = 1; k < reference_gap_; ++k) ref_T_curr = ref_T_curr * last_motion_;
  return ref_T_curr;
}

StereoVisualOdometry::Matches StereoVisualOdometry::match_previous(
    const Eigen::Isometry3d& curr_T_prev) const {
  // Circular matching: previous left <-> current left mutual best within the flow radius (of the
  // old pixel, or of the predicted one), and the right partners of both must match too
  // (previous right <-> current right).
  const double r2 = options_.max_flow_px * options_.max_flow_px;
  const int np = static_cast<int>(prev_.left.size()), nc = static_cast<int>(curr_.left.size());
  const StereoGeometry& g = options_.geometry;
  std::vector<cv::Point2f> predicted(prev_.left);
  if (options_.guided_matching)
    for (int i = 0; i < np; ++i) {
      const Eigen::Vector3d p = curr_T_prev * prev_.points[static_cast<std::size_t>(i)];
      if (p.z() > 1e-3)
        predicted[static_cast<std::size_t>(i)] =
            cv::Point2f(static_cast<float>(g.focal_px * p.x() / p.z() + g.cu),
                        static_cast<float>(g.focal_px * p.y() / p.z() + g.cv));
    }
  std::vector<int> best_c(static_cast<std::size_t>(np), -1);
  std::vector<int> best_p(static_cast<std::size_t>(nc), -1),
      best_p_d(static_cast<std::size_t>(nc), 1 << 30);
  for (int i = 0; i < np; ++i) {
    int bd = 1 << 30, bj = -1;
    const cv::Point2f& old = prev_.left[static_cast<std::size_t>(i)];
    const cv::Point2f& guess = predicted[static_cast<std::size_t>(i)];
    for (int j = 0; j < nc; ++j) {
      const cv::Point2f& c = curr_.left[static_cast<std::size_t>(j)];
      const cv::Point2f dd = old - c, dp = guess - c;
      if (dd.dot(dd) > r2 && dp.dot(dp) > r2) continue;
      const int d = hamming(prev_.desc_left, i, curr_.desc_left, j);
      if (d < bd) {
        bd = d;
        bj = j;
      }
      if (d < best_p_d[static_cast<std::size_t>(j)]) {
        best_p_d[static_cast<std::size_t>(j)] = d;
        best_p[static_cast<std::size_t>(j)] = i;
      }
    }
    if (bj >= 0 && bd <= options_.max_descriptor_distance) best_c[static_cast<std::size_t>(i)] = bj;
  }
  Matches m;
  for (int i = 0; i < np; ++i) {
    const int j = best_c[static_cast<std::size_t>(i)];
    if (j < 0 || best_p[static_cast<std::size_t>(j)] != i) continue;
    if (hamming(prev_.desc_right, i, curr_.desc_right, j) > options_.max_descriptor_distance)
      continue;
    const Eigen::Vector3d& p = prev_.points[static_cast<std::size_t>(i)];
    m.pts.push_back(p);
    m.pts_cv.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
    m.ol.push_back(curr_.left[static_cast<std::size_t>(j)]);
    m.orr.push_back(curr_.right[static_cast<std::size_t>(j)]);
    m.pl.push_back(prev_.left[static_cast<std::size_t>(i)]);
    m.pr.push_back(prev_.right[static_cast<std::size_t>(i)]);
  }
  options_.outliers.apply(m.ol, m.orr);
  return m;
}

void StereoVisualOdometry::stereo_inliers(const Matches& m, const Eigen::Isometry3d& T,
                                          std::vector<int>& out, double gate) const {
  const StereoGeometry& g = options_.geometry;
  const double thr2 = std::pow(gate * options_.ransac_threshold_px, 2);
  out.clear();
  for (std::size_t k = 0; k < m.pts.size(); ++k) {
    const Eigen::Vector3d p = T * m.pts[k];
    if (p.z() < 1e-3) continue;
    const double ul = g.focal_px * p.x() / p.z() + g.cu - m.ol[k].x;
    const double vl = g.focal_px * p.y() / p.z() + g.cv - m.ol[k].y;
    const double ur = g.focal_px * (p.x() - g.baseline_m) / p.z() + g.cu - m.orr[k].x;
    if (ul * ul + vl * vl <= thr2 && ur * ur <= thr2) out.push_back(static_cast<int>(k));
  }
}

bool StereoVisualOdometry::estimate_motion(const Matches& m, Eigen::Isometry3d& curr_T_prev) {
  if (options_.estimator == MotionEstimator::kTrifocalIspkf) return trifocal_motion(m, curr_T_prev);
  Eigen::Isometry3d T = curr_T_prev;
  std::vector<int> inl;
  return initial_pose(m, T, inl) && refine_motion(m, T, inl, curr_T_prev);
}

bool StereoVisualOdometry::initial_pose(const Matches& m, Eigen::Isometry3d& T,
                                        std::vector<int>& inl) {
  const StereoGeometry& g = options_.geometry;
  // The seed: when the prediction already explains most matches, Gauss-Newton starts from it
  // (RANSAC's minimal AP3P solver cannot take a guess: solvePnPRansac's useExtrinsicGuess only
  // reaches its SOLVEPNP_ITERATIVE refinement). The prediction is a few pixels off on a bend,
  // hence the wider gate; rounds 1-2 of refine_motion re-select at the RANSAC threshold.
  if (options_.seed_inlier_fraction > 0.0) {
    constexpr double kSeedGate = 3.0;
    stereo_inliers(m, T, inl, kSeedGate);
    const double need =
        std::max<double>(options_.min_inliers, options_.seed_inlier_fraction * step_.matches);
    step_.seeded = static_cast<double>(inl.size()) >= need;
    if (step_.seeded) return true;
  }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << g.focal_px, 0, g.cu, 0, g.focal_px, g.cv, 0, 0, 1);
  cv::Mat rvec, tvec, R;
  cv::setRNGSeed(static_cast<int>(frames_));  // deterministic runs
  const bool found = cv::solvePnPRansac(
      m.pts_cv, m.ol, K, cv::noArray(), rvec, tvec, false, options_.ransac_iterations,
      static_cast<float>(options_.ransac_threshold_px), 0.999, inl, cv::SOLVEPNP_AP3P);
  if (!found || static_cast<int>(inl.size()) < options_.min_inliers) return false;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  T = geometry::make_isometry(Re, te);
  return true;
}

bool StereoVisualOdometry::refine_motion(const Matches& m, Eigen::Isometry3d& T,
                                         std::vector<int>& inl, Eigen::Isometry3d& curr_T_prev) {
  const StereoGeometry& g = options_.geometry;
  // Gauss-Newton on both images, re-selecting inliers on the stereo reprojection error.
  std::vector<Eigen::Vector3d> ip;
  std::vector<cv::Point2f> il, ir;
  Matrix6d info = Matrix6d::Zero();
  // Round 0 refines on the seed's or RANSAC's (left-image) inliers; later rounds re-select
  // on the stereo error of the refined pose (left-only PnP is too coarse to judge the right
  // image).
  for (int round = 0; round < 3; ++round) {
    if (round > 0) stereo_inliers(m, T, inl);
    ip.clear();
    il.clear();
    ir.clear();
    for (int k : inl) {
      ip.push_back(m.pts[static_cast<std::size_t>(k)]);
      il.push_back(m.ol[static_cast<std::size_t>(k)]);
      ir.push_back(m.orr[static_cast<std::size_t>(k)]);
    }
    if (static_cast<int>(ip.size()) < options_.min_inliers) break;
    step_.rms_px = refine_stereo_pose(ip, il, ir, g, options_.gauss_newton_iterations, T, &info);
  }
  const int n = static_cast<int>(ip.size());
  if (n < options_.min_inliers) return false;
  // Rank / condition check before inverting: a degenerate point layout (all far, all on
  // a line) leaves directions unobserved, and their "variance" would be noise.
  const double s2 = options_.pixel_sigma_px * options_.pixel_sigma_px;
  double chi2 = 0.0;
  info = weighted_information(ip, il, ir, g, T, s2, &chi2);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(info);
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(5);
  step_.condition = lmin > 0.0 ? lmax / lmin : std::numeric_limits<double>::infinity();
  if (!(lmin > 0.0 && step_.condition <= options_.max_condition)) return false;
  curr_T_prev = T;
  step_.inliers = n;
  // Variance factor: residuals larger than the assumed noise widen the covariance.
  const double factor = options_.residual_sigma ? std::max(1.0, chi2 / (3.0 * n - 6.0)) : 1.0;
  step_.covariance = factor * es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() *
                     es.eigenvectors().transpose();
  return true;
}

bool StereoVisualOdometry::trifocal_motion(const Matches& m, Eigen::Isometry3d& curr_T_prev) {
  TrifocalIspkfOptions o;
  o.geometry = options_.geometry;
  o.pixel_sigma_px = options_.pixel_sigma_px;
  o.prior_sigma_m = options_.ispkf_prior_sigma_m;
  o.prior_sigma_rad = options_.ispkf_prior_sigma_rad;
  o.iterations = options_.ispkf_iterations;
  o.ransac_iterations = options_.ransac_iterations;
  o.ransac_threshold_px = options_.ransac_threshold_px;
  o.min_inliers = options_.min_inliers;
  o.seed = static_cast<std::uint64_t>(frames_);  // deterministic runs
  const StereoTracks tracks{m.pl, m.pr, m.ol, m.orr};
  const TrifocalIspkfResult r = ransac_ispkf_motion(tracks, curr_T_prev.inverse(), o);
  if (!r.ok) return false;
  // The same rank / condition check as the reprojection path, on the measurements' information
  // (the prior would hide an unobserved direction).
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(r.information);
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(5);
  step_.condition = lmin > 0.0 ? lmax / lmin : std::numeric_limits<double>::infinity();
  if (!(lmin > 0.0 && step_.condition <= options_.max_condition)) return false;
  const int n = static_cast<int>(r.inliers.size());
  curr_T_prev = r.prev_T_curr.inverse();
  step_.inliers = n;
  step_.rms_px = r.rms_px;
  // The variance factor, as in refine_motion, over 4 measurements per feature.
  const double factor = options_.residual_sigma ? std::max(1.0, r.chi2 / (4.0 * n - 6.0)) : 1.0;
  step_.covariance = factor * r.covariance;
  return true;
}

void StereoVisualOdometry::accumulate(bool ok, const Eigen::Isometry3d& curr_T_ref) {
  step_.ok = ok;
  if (!ok) {
    // Prediction only, from the last output pose to the predicted one: uncertain.
    step_.covariance = Matrix6d::Identity() * 1e-2;
    step_.prev_T_curr = pose_.inverse() * reference_pose_ * curr_T_ref.inverse();
    const geometry::Matrix6d Ad = geometry::adjoint(step_.prev_T_curr.inverse());
    pose_cov_ = Ad * pose_cov_ * Ad.transpose() + step_.covariance;
    pose_ = pose_ * step_.prev_T_curr;
    return;
  }
  // Accumulate from the reference: pose_k = pose_ref * ref_T_curr; covariance of right
  // perturbations (with a gap of 1 the reference is the previous frame).
  const Eigen::Isometry3d ref_T_curr = curr_T_ref.inverse();
  const geometry::Matrix6d Ad = geometry::adjoint(curr_T_ref);
  const Eigen::Isometry3d previous = pose_;
  pose_cov_ = Ad * reference_cov_ * Ad.transpose() + step_.covariance;
  pose_ = reference_pose_ * ref_T_curr;
  step_.prev_T_curr = previous.inverse() * pose_;
}

}  // namespace visnav::vision
