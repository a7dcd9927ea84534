#include "visnav/control/fov_ibvs.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/vision/fov_feature.hpp"

namespace visnav::control {

const char* to_string(FovIbvsPhase p) {
  switch (p) {
    case FovIbvsPhase::kPlanning:
      return "planning";
    case FovIbvsPhase::kRotation:
      return "rotation";
    case FovIbvsPhase::kTranslation:
      return "translation";
    case FovIbvsPhase::kSpiral:
      return "spiral";
    case FovIbvsPhase::kDone:
      return "done";
    case FovIbvsPhase::kNoOmega:
      return "failed: no Omega from F";
    case FovIbvsPhase::kNoPlan:
      return "failed: no image plan";
  }
  return "unknown";
}

geometry::Twist2 fov_rotation_law(double x, double x_target, const FovIbvsGains& g,
                                  const FovImageModel& m) {
  // dX/dt = (X^2 + fx^2) / fx omega when v = 0.
  return {0.0, g.rotation * m.fx * (x_target - x) / (x * x + m.fx * m.fx)};
}

geometry::Twist2 fov_image_law(const Eigen::Vector2d& p, const Eigen::Vector2d& target,
                               const FovIbvsGains& g, const FovImageModel& m) {
  const Eigen::Vector2d e = p - target;
  const double n = e.norm();
  if (n == 0.0) return {};
  const Eigen::Vector2d pdot = -g.image * e * std::min(1.0, g.max_image_speed_px / (g.image * n));
  // The image Jacobian, columns v and omega (fov_image_velocity); det = -fx Y^2 / (fy w).
  const double X = p.x(), Y = p.y(), w = m.feature_height_m;
  Eigen::Matrix2d J;
  J << -X * Y / (m.fy * w), (X * X + m.fx * m.fx) / m.fx, -Y * Y / (m.fy * w), X * Y / m.fx;
  if (std::abs(J.determinant()) < 1e-12) return {};
  const Eigen::Vector2d u = J.inverse() * pdot;
  return {u.x(), u.y()};
}

geometry::Twist2 scale_into_limits(const geometry::Twist2& u, double max_v, double max_omega) {
  double s = 1.0;
  if (std::abs(u.v) > max_v) s = std::min(s, max_v / std::abs(u.v));
  if (std::abs(u.omega) > max_omega) s = std::min(s, max_omega / std::abs(u.omega));
  return {s * u.v, s * u.omega};
}

namespace {

// The goal's position in the current robot frame from the feature now, the desired image and
// Omega (the reconstruction of make_plan); nullopt with a feature on the wrong side of the horizon.
std::optional<Eigen::Vector2d> goal_from_image(const Eigen::Vector2d& p, double omega,
                                               const FovIbvsOptions& o) {
  const FovImageModel& m = o.model;
  const Eigen::Vector2d d = o.desired_pixel - o.principal_point;
  if (p.y() * m.feature_height_m >= 0.0 || d.y() * m.feature_height_m >= 0.0) return std::nullopt;
  auto in_robot = [&](const Eigen::Vector2d& q) {
    const double a = -m.fy * m.feature_height_m / q.y();
    return Eigen::Vector2d(a, -a * q.x() / m.fx);
  };
  return Eigen::Vector2d(in_robot(p) - Eigen::Rotation2Dd(omega) * in_robot(d));
}

double median(std::vector<double> v) {
  const std::size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), v.end());
  if (v.size() % 2 == 1) return v[n];
  const double hi = v[n];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n)));
}

// The consensus of the goal-heading estimates: the window of +-tol around one of them holding the
// most, and the median inside it; between windows holding as many, the one nearest `prefer` (the
// current plan's: a tie does not re-plan). F's gross errors (tens of degrees, of either sign, in
// up to half of the frames from some starts) scatter; the good measurements agree within about
// a degree.
double consensus(const std::vector<double>& h, double tol, double prefer) {
  std::size_t best = 0, best_count = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    std::size_t c = 0;
    for (double x : h) c += std::abs(x - h[i]) <= tol ? 1 : 0;
    if (c > best_count ||
        (c == best_count && std::abs(h[i] - prefer) < std::abs(h[best] - prefer))) {
      best_count = c;
      best = i;
    }
  }
  std::vector<double> in;
  for (double x : h)
    if (std::abs(x - h[best]) <= tol) in.push_back(x);
  return median(in);
}

}  // namespace

FovIbvsController::FovIbvsController(FovIbvsOptions options) : options_(std::move(options)) {
  const FovImageModel& m = options_.model;
  require(m.fx > 0 && m.fy > 0 && std::isfinite(m.fx) && std::isfinite(m.fy),
          "fov-path IBVS: focal lengths must be > 0");
  require(std::isfinite(m.feature_height_m) && m.feature_height_m != 0.0,
          "fov-path IBVS: the feature must be above or below the camera (height != 0)");
  require(options_.max_v > 0 && options_.max_omega > 0, "fov-path IBVS: speed limits must be > 0");
}

FovIbvsPlan FovIbvsController::make_plan(const Eigen::Vector2d& feature, double omega,
                                         const FovIbvsOptions& o) {
  const FovImageModel& m = o.model;
  const Eigen::Vector2d desired = o.desired_pixel - o.principal_point;
  // The feature in the robot frame from its image and known height: y = -w / a, x = -b / a.
  auto in_robot = [&](const Eigen::Vector2d& p) {
    require(p.y() * m.feature_height_m < 0.0,
            "fov-path IBVS: the feature is seen on the wrong side of the horizon (Y = {:.1f} px)",
            p.y());
    const double a = -m.fy * m.feature_height_m / p.y();
    return Eigen::Vector2d(a, -a * p.x() / m.fx);
  };
  FovIbvsPlan plan;
  plan.omega = omega;
  plan.landmark = in_robot(feature);
  const Eigen::Vector2d r_goal = in_robot(desired);
  const Eigen::Rotation2Dd R(omega);
  const Eigen::Vector2d g = plan.landmark - R * r_goal;
  plan.goal = {g.x(), g.y(), omega};
  planning::FovPathOptions po;
  po.half_fov_rad = o.plan_half_fov_rad;
  po.landmark = plan.landmark;
  plan.path = planning::shortest_fov_path({0.0, 0.0}, g, po);
  require(!plan.path.arcs.empty(), "fov-path IBVS: the start is the goal");
  const auto recon =
      fov_switching_images(plan.path, 0.0, omega, plan.landmark, o.plan_half_fov_rad, m);
  FovImagePlanOptions io;
  io.model = m;
  io.half_fov_rad = o.plan_half_fov_rad;
  plan.image = solve_fov_image_plan(plan.path.word, feature, desired, omega, io,
                                    {recon.begin() + 1, recon.end() - 1});
  plan.planned_image = sample_image_arcs(plan.image.arcs, m);
  plan.ok = plan.image.converged;
  return plan;
}

FovIbvsPhase FovIbvsController::arc_phase() const {
  switch (plan_.image.arcs[arc_].kind) {
    case FovImageArcKind::kRotation:
      return FovIbvsPhase::kRotation;
    case FovImageArcKind::kStraight:
      return FovIbvsPhase::kTranslation;
    default:
      return FovIbvsPhase::kSpiral;
  }
}

ControlOutput FovIbvsController::step(const vision::Observation& obs,
                                      const estimation::Estimate& estimate, double t) {
  ControlOutput out;
  const auto* f = obs.payload_as<vision::FovFeatureObservation>();
  auto finish = [&](FovIbvsPhase phase, Status status) {
    phase_ = phase;
    out.phase = to_string(phase_);
    out.status = status;
    return out;
  };
  if (phase_ == FovIbvsPhase::kDone) return finish(phase_, Status::kConverged);
  if (phase_ == FovIbvsPhase::kNoOmega || phase_ == FovIbvsPhase::kNoPlan)
    return finish(phase_, Status::kFailed);
  // Zero twist while the feature is not seen; the loop ends the run after run.lost_timeout_s.
  if (!obs.valid || !f) return finish(phase_, Status::kLost);
  const Eigen::Vector2d p = f->pixel - options_.principal_point;
  const double odom_theta = estimate.pose.theta;
  const bool reestimate = options_.replan_omega_rad > 0.0 && estimate.valid;
  if (reestimate && f->omega && f->omega_fresh) {
    OmegaSample s;
    s.t = t;
    s.omega = *f->omega;
    s.odom_theta = odom_theta;
    s.inliers = f->omega_inliers;
    const auto g = goal_from_image(p, s.omega, options_);
    s.baseline_m = g ? g->norm() : 0.0;
    s.used = g && s.baseline_m >= options_.replan_min_baseline_m;
    samples_.push_back(s);
  }

  if (phase_ == FovIbvsPhase::kPlanning) {
    if (first_seen_ < 0) first_seen_ = t;
    if (!f->omega) {
      if (t - first_seen_ > options_.omega_timeout_s)
        return finish(FovIbvsPhase::kNoOmega, Status::kFailed);
      return finish(phase_, Status::kRunning);
    }
    // Impossible geometry (the feature seen below the horizon, a start at the goal, no feasible
    // path) ends the run as failed, not as bad input: it comes from the images.
    try {
      plan_ = make_plan(p, *f->omega, options_);
    } catch (const Error&) {
      plan_.ok = false;
    }
    if (!plan_.ok) return finish(FovIbvsPhase::kNoPlan, Status::kFailed);
    first_plan_ = plan_;
    plan_odom_theta_ = odom_theta;
    arc_ = 0;
    phase_ = arc_phase();
  } else if (reestimate && f->omega_fresh && arc_ + 1 < plan_.image.arcs.size()) {
    // Omega along the path: the goal's heading in the odometry frame from every measurement
    // taken far enough from the goal, their median carried to now against the plan's Omega.
    std::vector<double> goal_heading;
    const double ref = samples_.empty() ? 0.0 : samples_.front().odom_theta + samples_.front().omega;
    for (const OmegaSample& s : samples_)
      if (s.used) goal_heading.push_back(ref + geometry::wrap_angle(s.odom_theta + s.omega - ref));
    if (!goal_heading.empty() && samples_.back().used) {
      const double planned = geometry::wrap_angle(plan_.omega - (odom_theta - plan_odom_theta_));
      const double prefer = ref + geometry::wrap_angle(odom_theta + planned - ref);
      const double fused = geometry::wrap_angle(
          (options_.omega_consensus_rad > 0
               ? consensus(goal_heading, options_.omega_consensus_rad, prefer)
               : median(goal_heading)) -
          odom_theta);
      if (std::abs(geometry::wrap_angle(fused - planned)) > options_.replan_omega_rad) {
        Replan r;
        r.t = t;
        r.omega = fused;
        r.omega_plan = planned;
        FovIbvsPlan next;
        try {
          next = make_plan(p, fused, options_);
        } catch (const Error&) {
          next.ok = false;
        }
        r.ok = next.ok;
        if (next.ok) {
          r.word = next.path.word;
          plan_ = std::move(next);
          plan_odom_theta_ = odom_theta;
          arc_ = 0;
        }
        replans_.push_back(r);
      }
    }
  }

  // Advance past arcs whose end is reached (or passed) before computing the command.
  const std::size_t last = plan_.image.arcs.size() - 1;
  while (arc_ < last) {
    const FovImageArc& arc = plan_.image.arcs[arc_];
    bool reached;
    if (arc.kind == FovImageArcKind::kRotation) {
      const double e = p.x() - arc.to.x();
      reached = std::abs(e) < options_.rotation_switch_px || e * (arc.from.x() - arc.to.x()) < 0;
    } else {
      const Eigen::Vector2d e = p - arc.to;
      reached = e.norm() < options_.switch_px || e.dot(arc.from - arc.to) < 0;
    }
    if (!reached) break;
    ++arc_;
  }
  phase_ = arc_phase();
  const FovImageArc& arc = plan_.image.arcs[arc_];
  geometry::Twist2 u;
  double lyapunov;
  if (arc.kind == FovImageArcKind::kRotation) {
    // The last rotation ends on the measured desired X, not the plan's.
    const double xt =
        arc_ == last ? options_.desired_pixel.x() - options_.principal_point.x() : arc.to.x();
    u = fov_rotation_law(p.x(), xt, options_.gains, options_.model);
    lyapunov = 0.5 * (p.x() - xt) * (p.x() - xt);
    if (arc_ == last) {
      settled_ = std::abs(p.x() - xt) < options_.convergence_px ? settled_ + 1 : 0;
      if (settled_ >= options_.convergence_frames)
        return finish(FovIbvsPhase::kDone, Status::kConverged);
    }
  } else {
    u = fov_image_law(p, arc.to, options_.gains, options_.model);
    lyapunov = 0.5 * (p - arc.to).squaredNorm();
  }
  out.twist = scale_into_limits(u, options_.max_v, options_.max_omega);
  out.diagnostics = {
      {"arc", static_cast<double>(arc_)},
      {"feature_error_px", (p - (options_.desired_pixel - options_.principal_point)).norm()},
      {"lyapunov", lyapunov},
      {"target_u", arc.to.x() + options_.principal_point.x()},
      {"target_v", arc.to.y() + options_.principal_point.y()}};
  return finish(phase_, Status::kRunning);
}

}  // namespace visnav::control
