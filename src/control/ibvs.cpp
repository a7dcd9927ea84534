#include "visnav/control/ibvs.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::control {

Eigen::Matrix<double, 2, 6> point_interaction_matrix(double x, double y, double Z) {
  require(std::isfinite(Z) && Z > 0.0, "point_interaction_matrix: depth {} must be > 0", Z);
  const double iz = 1.0 / Z;
  Eigen::Matrix<double, 2, 6> L;
  L << -iz, 0.0, x * iz, x * y, -(1.0 + x * x), y,  //
      0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x;
  return L;
}

Eigen::Matrix<double, 6, 2> camera_twist_from_unicycle(const Eigen::Isometry3d& robot_T_camera) {
  // xi_c = adjoint(camera_T_robot) * xi_r with xi_r = (v, 0, 0, 0, 0, omega): the columns 0 and 5.
  // With R = robot_R_camera, d = robot_t_camera: v -> (R^T e_x, 0),
  // omega -> (R^T (e_z x d), R^T e_z).
  const geometry::Matrix6d ad = geometry::adjoint(robot_T_camera.inverse());
  Eigen::Matrix<double, 6, 2> M;
  M.col(0) = ad.col(0);
  M.col(1) = ad.col(5);
  return M;
}

Eigen::MatrixXd reduced_interaction_matrix(const std::vector<Eigen::Vector2d>& normalized_points,
                                           const std::vector<double>& depths,
                                           const Eigen::Isometry3d& robot_T_camera) {
  require(normalized_points.size() == depths.size(),
          "reduced_interaction_matrix: {} points but {} depths", normalized_points.size(),
          depths.size());
  require(!normalized_points.empty(), "reduced_interaction_matrix: no points");
  const Eigen::Matrix<double, 6, 2> M = camera_twist_from_unicycle(robot_T_camera);
  Eigen::MatrixXd N(2 * normalized_points.size(), 2);
  for (std::size_t i = 0; i < normalized_points.size(); ++i) {
    const Eigen::Vector2d& p = normalized_points[i];
    N.middleRows<2>(2 * static_cast<Eigen::Index>(i)) =
        point_interaction_matrix(p.x(), p.y(), depths[i]) * M;
  }
  return N;
}

std::vector<double> depths_from_apparent_size(const std::vector<Eigen::Vector2d>& c,
                                              double side_m) {
  require(c.size() == 4, "depths_from_apparent_size: needs 4 corners (TL, TR, BR, BL), got {}",
          c.size());
  require(side_m > 0.0, "depths_from_apparent_size: target side {} m must be > 0", side_m);
  const double left = (c[0] - c[3]).norm();
  const double right = (c[1] - c[2]).norm();
  require(left > 1e-9 && right > 1e-9, "depths_from_apparent_size: degenerate target");
  const double zl = side_m / left, zr = side_m / right;
  return {zl, zr, zr, zl};
}

double rms_pixel_error(const std::vector<Eigen::Vector2d>& p,
                       const std::vector<Eigen::Vector2d>& q) {
  require(p.size() == q.size() && !p.empty(), "rms_pixel_error: {} vs {} points", p.size(),
          q.size());
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += (p[i] - q[i]).squaredNorm();
  return std::sqrt(s / static_cast<double>(p.size()));
}

void IbvsController::Options::validate() const {
  camera.intrinsics().validate();
  require(!desired_pixels.empty(), "ibvs: desired_pixels is empty");
  for (const auto& p : desired_pixels) {
    require(p.allFinite(), "ibvs: desired pixel ({}, {}) is not finite", p.x(), p.y());
  }
  require(desired_depths.empty() || desired_depths.size() == desired_pixels.size(),
          "ibvs: {} desired_depths for {} desired_pixels", desired_depths.size(),
          desired_pixels.size());
  for (double z : desired_depths) require(z > 0.0, "ibvs: desired depth {} must be > 0", z);
  require(std::isfinite(desired_depth_m) && desired_depth_m > 0.0,
          "ibvs: desired_depth_m {} must be > 0", desired_depth_m);
  if (depth == Depth::kApparentSize) {
    require(desired_pixels.size() == 4,
            "ibvs: depth apparent_size needs the 4 corners of the target, got {} points",
            desired_pixels.size());
    require(std::isfinite(target_side_m) && target_side_m > 0.0,
            "ibvs: target_side_m {} must be > 0", target_side_m);
  }
  gain.validate();
  require(convergence_px > 0.0, "ibvs: convergence_px {} must be > 0", convergence_px);
  require(convergence_frames >= 1, "ibvs: convergence_frames {} must be >= 1", convergence_frames);
  require(align_first_px >= 0.0, "ibvs: align_first_px {} must be >= 0", align_first_px);
  StallClock::validate(stall_time_s, stall_improvement, "ibvs");
  require(max_v >= 0.0 && max_omega >= 0.0, "ibvs: max_v {} / max_omega {} must be >= 0", max_v,
          max_omega);
  const Eigen::Matrix3d R = robot_T_camera.rotation();
  require((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "ibvs: robot_T_camera is not a rigid transform");
}

std::string_view to_string(IbvsPhase phase) {
  switch (phase) {
    case IbvsPhase::kAlign:
      return "align";
    case IbvsPhase::kServo:
      return "servo";
    case IbvsPhase::kConverged:
      return "converged";
    case IbvsPhase::kStalled:
      return "stalled";
    case IbvsPhase::kLost:
      return "lost";
  }
  return "unknown";
}

IbvsController::IbvsController(Options options) : options_(std::move(options)) {
  options_.validate();
  for (const auto& p : options_.desired_pixels) {
    desired_normalized_.push_back(options_.camera.pixel_to_normalized(p));
  }
  desired_depths_ = options_.desired_depths.empty()
                        ? std::vector<double>(desired_normalized_.size(), options_.desired_depth_m)
                        : options_.desired_depths;
  desired_N_ =
      reduced_interaction_matrix(desired_normalized_, desired_depths_, options_.robot_T_camera);
  reset();
}

void IbvsController::reset() {
  frames_below_ = 0;
  aligning_ = options_.align_first_px > 0.0;
  stall_.reset();
}

namespace {

ControlOutput lost_output() {
  ControlOutput out;
  out.phase = to_string(IbvsPhase::kLost);
  out.status = Status::kLost;
  out.diagnostics = {{"feature_error_px", std::nan("")}, {"v_cmd", 0.0}, {"omega_cmd", 0.0}};
  return out;
}

// Error e = s - s* (3.1) in normalised coordinates (3.2), and its size in pixels.
struct FeatureError {
  std::vector<Eigen::Vector2d> s;  // the current points, normalised
  Eigen::VectorXd e;
  double max_px = 0.0, centroid_du = 0.0, rms_px = 0.0;
};

FeatureError feature_error(const IbvsController::Options& o,
                           const std::vector<Eigen::Vector2d>& desired_normalized,
                           const std::vector<Eigen::Vector2d>& points) {
  const std::size_t n = desired_normalized.size();
  FeatureError fe{std::vector<Eigen::Vector2d>(n), Eigen::VectorXd(2 * n)};
  for (std::size_t i = 0; i < n; ++i) {
    fe.s[i] = o.camera.pixel_to_normalized(points[i]);
    fe.e.segment<2>(2 * static_cast<Eigen::Index>(i)) = fe.s[i] - desired_normalized[i];
    fe.max_px = std::max(fe.max_px, (points[i] - o.desired_pixels[i]).norm());
    fe.centroid_du += (points[i].x() - o.desired_pixels[i].x()) / static_cast<double>(n);
  }
  fe.rms_px = rms_pixel_error(points, o.desired_pixels);
  return fe;
}

// Depth of each point for L (3.3); *fallback = 1 when measured depths were wanted but unusable.
std::vector<double> point_depths(const IbvsController::Options& o, const vision::Observation& obs,
                                 const std::vector<Eigen::Vector2d>& s,
                                 const std::vector<double>& desired_depths, double* fallback) {
  std::vector<double> Z;
  switch (o.depth) {
    case IbvsController::Depth::kMeasured:
      Z = obs.depths;
      if (Z.size() != s.size() ||
          !std::all_of(Z.begin(), Z.end(), [](double z) { return std::isfinite(z) && z > 0.0; })) {
        Z = desired_depths;  // no usable range this frame: the constant desired depths
        *fallback = 1.0;
      }
      break;
    case IbvsController::Depth::kApparentSize:
      Z = depths_from_apparent_size(s, o.target_side_m);
      break;
    case IbvsController::Depth::kDesired:
      Z = desired_depths;
      break;
  }
  return Z;
}

// Rotation only: omega = -lambda n_w^+ e with n_w the omega column of N.
geometry::Twist2 align_command(const Eigen::MatrixXd& N, const Eigen::VectorXd& e, double lambda) {
  geometry::Twist2 cmd;
  const Eigen::VectorXd nw = N.col(1);
  const double nn = nw.squaredNorm();
  cmd.omega = nn > 1e-12 ? -lambda * nw.dot(e) / nn : 0.0;
  return cmd;
}

// (v, omega) = -lambda N^+ e, N^+ = (N^T N)^-1 N^T (3.5)-(3.6); SVD for a rank-deficient N.
geometry::Twist2 servo_command(const Eigen::MatrixXd& N, const Eigen::VectorXd& e, double lambda) {
  const Eigen::Vector2d u =
      -lambda * N.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(e);
  geometry::Twist2 cmd;
  cmd.v = u.x();
  cmd.omega = u.y();
  return cmd;
}

// Scales (v, omega) uniformly into the limits, keeping the command's direction.
void limit_speeds(const IbvsController::Options& o, geometry::Twist2& cmd) {
  double scale = 1.0;
  if (o.max_v > 0.0 && std::abs(cmd.v) > o.max_v) {
    scale = std::min(scale, o.max_v / std::abs(cmd.v));
  }
  if (o.max_omega > 0.0 && std::abs(cmd.omega) > o.max_omega) {
    scale = std::min(scale, o.max_omega / std::abs(cmd.omega));
  }
  cmd.v *= scale;
  cmd.omega *= scale;
}

}  // namespace

ControlOutput IbvsController::step(const vision::Observation& obs,
                                   const estimation::Estimate& /*estimate*/, double t) {
  const std::size_t n = desired_normalized_.size();
  if (!obs.valid || obs.points.size() != n) {
    reset();
    return lost_output();
  }
  const FeatureError fe = feature_error(options_, desired_normalized_, obs.points);
  double fallback = 0.0;
  const std::vector<double> Z = point_depths(options_, obs, fe.s, desired_depths_, &fallback);
  double mean_z = 0.0;
  for (double z : Z) mean_z += z / static_cast<double>(n);
  update_interaction(fe.s, Z);

  const double lambda = options_.gain(fe.e.norm());
  frames_below_ = fe.rms_px < options_.convergence_px ? frames_below_ + 1 : 0;
  const bool stalled = update_stall_clock(fe.rms_px, t);

  ControlOutput out;
  geometry::Twist2 cmd;
  if (frames_below_ >= options_.convergence_frames) {
    out.phase = to_string(IbvsPhase::kConverged);
    out.status = Status::kConverged;
  } else if (stalled) {
    out.phase = to_string(IbvsPhase::kStalled);
    out.status = Status::kFailed;
  } else {
    if (aligning_ && std::abs(fe.centroid_du) < options_.align_first_px) aligning_ = false;
    cmd = aligning_ ? align_command(last_N_, fe.e, lambda) : servo_command(last_N_, fe.e, lambda);
    out.phase = to_string(aligning_ ? IbvsPhase::kAlign : IbvsPhase::kServo);
    limit_speeds(options_, cmd);
    out.status = Status::kRunning;
  }
  out.twist = cmd;
  out.diagnostics = {{"feature_error_px", fe.rms_px},
                     {"feature_error_max_px", fe.max_px},
                     {"error_norm", fe.e.norm()},
                     {"gain", lambda},
                     {"depth_m", mean_z},
                     {"depth_fallback", fallback},
                     {"v_cmd", cmd.v},
                     {"omega_cmd", cmd.omega}};
  return out;
}

void IbvsController::update_interaction(const std::vector<Eigen::Vector2d>& s,
                                        const std::vector<double>& Z) {
  switch (options_.interaction) {
    case Interaction::kCurrent:
      last_N_ = reduced_interaction_matrix(s, Z, options_.robot_T_camera);
      break;
    case Interaction::kDesired:
      last_N_ = desired_N_;
      break;
    case Interaction::kMean:
      last_N_ = 0.5 * (reduced_interaction_matrix(s, Z, options_.robot_T_camera) + desired_N_);
      break;
  }
}

bool IbvsController::update_stall_clock(double rms_px, double t) {
  // The stall clock runs only while servoing: turning on the spot barely changes the RMS error.
  if (aligning_) stall_.reset();
  return stall_.update(rms_px, t, options_.stall_time_s, options_.stall_improvement);
}

}  // namespace visnav::control
