#include "visnav/control/epipolar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"

namespace visnav::control {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double clampv(double x, double lim) { return std::clamp(x, -lim, lim); }

double median(const std::deque<double>& d) {
  return visnav::median(std::vector<double>(d.begin(), d.end()), kNaN);
}

void push(std::deque<double>& d, double x, int window) {
  d.push_back(x);
  while (static_cast<int>(d.size()) > window) d.pop_front();
}

}  // namespace

Eigen::Vector2d epipoles_of_pose(const geometry::Pose2& p, double f) {
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  const double n = p.x * s - p.y * c;
  const double d = p.x * c + p.y * s;
  return {f * n / d, -f * p.y / p.x};
}

Eigen::Matrix2d decoupling_matrix(double e_c, double e_t, double f, double d) {
  const double r_c = std::sqrt(f * f + e_c * e_c);
  Eigen::Matrix2d E;
  E << e_c * r_c / (f * d), r_c * r_c / f, e_c * (f * f + e_t * e_t) / (f * d * r_c), 0.0;
  return E;
}

double desired_epipole(double t, double e0, double x0, double T_e, double* rate) {
  if (t >= T_e || T_e <= 0) {
    if (rate) *rate = 0.0;
    return x0;
  }
  const double a = t / T_e;
  if (rate) *rate = (e0 - x0) * (6.0 * a * a - 6.0 * a) / T_e;
  return (e0 - x0) * (2.0 * a * a * a - 3.0 * a * a + 1.0) + x0;
}

EpipolarController::EpipolarController(const Options& o) : options_(o) {
  require(o.f_px > 0 && o.distance_m > 0 && o.T_e >= 0 && o.k_c > 0 && o.k_t >= 0,
          "epipolar controller: f_px, distance_m, k_c must be > 0 and T_e, k_t >= 0");
  require(o.approach_v > 0 && o.max_v > 0 && o.max_omega > 0,
          "epipolar controller: approach_v, max_v and max_omega must be > 0");
  require(o.median_window >= 1 && o.jump_count >= 1 && o.converge_frames >= 1,
          "epipolar controller: median_window, jump_count and converge_frames must be >= 1");
  require(o.scale_passes >= 1, "epipolar controller: scale_passes must be >= 1, got {}",
          o.scale_passes);
  require(o.camera_offset_m >= 0, "epipolar controller: camera_offset_m must be >= 0, got {}",
          o.camera_offset_m);
  require(o.max_seek_deg >= 0 && o.max_seek_deg <= 180,
          "epipolar controller: max_seek_deg must be in [0, 180], got {}", o.max_seek_deg);
}

Eigen::Vector2d EpipolarController::desired_at(double t) const {
  if (!started_) return {kNaN, kNaN};
  return {desired_epipole(t - align_start_, e_c0_, 0.0, options_.T_e), e_t0_};
}

std::string_view to_string(EpipolarPhase phase) {
  switch (phase) {
    case EpipolarPhase::init: return "init";
    case EpipolarPhase::seek: return "seek";
    case EpipolarPhase::align: return "align";
    case EpipolarPhase::approach: return "approach";
    case EpipolarPhase::last_metre: return "last-metre";
    case EpipolarPhase::offset_forward: return "offset-forward";
    case EpipolarPhase::rotate: return "rotate";
    case EpipolarPhase::offset_back: return "offset-back";
    case EpipolarPhase::done: return "done";
    case EpipolarPhase::degenerate: return "degenerate";
  }
  return "unknown";
}

void EpipolarController::enter(EpipolarPhase phase, double t) {
  phase_ = phase;
  phase_start_ = t;
  done_count_ = 0;
  rejected_ = 0;
  h_count_ = 0;
}

void EpipolarController::restart_epipole_history(double ec, double et, bool valid) {
  hist_c_.clear();
  hist_t_.clear();
  if (valid) {
    push(hist_c_, ec, options_.median_window);
    push(hist_t_, et, options_.median_window);
    e_c_f_ = ec;
    e_t_f_ = et;
  }
  rejected_ = 0;
}

ControlOutput EpipolarController::hold_or_stop(const std::string& why, double) {
  ControlOutput out;
  out.phase = to_string(phase_);
  ++dropped_;
  if (dropped_ <= options_.max_dropped_frames) {
    out.twist = last_cmd_;  // survive a dropped frame or a failed estimate
  } else {
    out.twist = {};
    last_cmd_ = {};
    out.status = Status::lost;
  }
  out.diagnostics.emplace_back("dropped", dropped_);
  out.diagnostics.emplace_back("hold_" + why, 1.0);
  return out;
}

ControlOutput EpipolarController::step(const vision::Observation& observation,
                                       const estimation::Estimate& estimate, double t) {
  const Options& o = options_;
  ControlOutput out;
  if (phase_ == EpipolarPhase::done) {
    out.phase = to_string(phase_);
    out.status = Status::converged;
    return out;
  }
  if (t - phase_start_ > o.max_time_in_phase && phase_ != EpipolarPhase::init) {
    out.phase = to_string(phase_);
    out.status = Status::failed;
    return out;
  }
  const bool offset_phase =
      phase_ == EpipolarPhase::offset_forward || phase_ == EpipolarPhase::offset_back;
  const auto* payload = observation.payload_as<vision::EpipolarObservation>();
  const vision::EpipolarObservation e =
      observation.valid && payload ? *payload : vision::EpipolarObservation{};
  if (!offset_phase && (!e.valid || e.matches < o.min_matches)) return hold_or_stop("invalid", t);

  const double ec = e.e_c_u - o.cx, et = e.e_t_u - o.cx;
  // Outlier epipoles over time: compare with the running medians.
  bool epi_ok = e.epipoles_ok;
  bool rejected_now = false;
  if (epi_ok && hist_c_.size() >= 3) {
    const double mc = median(hist_c_), mt = median(hist_t_);
    if (std::abs(ec - mc) > o.jump_px || std::abs(et - mt) > o.jump_px) rejected_now = true;
  }
  if (epi_ok && !rejected_now) {
    push(hist_c_, ec, o.median_window);
    push(hist_t_, et, o.median_window);
    rejected_ = 0;
  } else if (phase_ == EpipolarPhase::align || phase_ == EpipolarPhase::approach ||
             phase_ == EpipolarPhase::init || phase_ == EpipolarPhase::seek) {
    ++rejected_;
  }
  h_count_ = e.prefers_h ? h_count_ + 1 : 0;
  e_c_f_ = median(hist_c_);
  e_t_f_ = median(hist_t_);

  geometry::Twist2 cmd;
  double ecd = kNaN, etd = kNaN;
  // The camera offset is compensated in the first pass only: later passes start and end at
  // rho ~ 0, where rotating on the spot moves the camera by 2 a sin(rho / 2) ~ 0.
  const bool compensate_now = o.compensate_offset && o.camera_offset_m > 0 && passes_ == 0;
  // End of a pass: another last metre at the heading just reached (see Options::scale_passes),
  // or done.
  const auto finish = [&](double now) {
    if (++passes_ < o.scale_passes) {
      enter(EpipolarPhase::last_metre, now);
      hold_theta_ = estimate.pose.theta;
    } else {
      enter(EpipolarPhase::done, now);
      out.status = Status::converged;
    }
  };
  if (e.scale_ok && e.scale_mad <= o.max_scale_mad) push(hist_scale_, e.scale, o.median_window);
  const double scale_median = hist_scale_.empty() ? 0.0 : median(hist_scale_);
  const auto degenerate = [&] {
    out.phase = to_string(EpipolarPhase::degenerate);
    out.status = Status::failed;
    out.diagnostics.emplace_back("prefers_h", e.prefers_h ? 1 : 0);
    return out;
  };
  if (phase_ == EpipolarPhase::seek) {
    // F preferred again: start as from init. Turned the whole way, or facing the epipole and
    // still H: nothing more to gain.
    if (epi_ok && !e.prefers_h) {
      // Align from epipoles measured with F preferred, not the turn's.
      enter(EpipolarPhase::init, t);
      restart_epipole_history(ec, et, true);
      seek_turned_ += std::abs(geometry::wrap_angle(estimate.pose.theta - seek_theta0_));
    } else if (seek_turned_ + std::abs(geometry::wrap_angle(estimate.pose.theta - seek_theta0_)) >
                   o.max_seek_deg * M_PI / 180.0 ||
               std::abs(e_c_f_) < o.align_tolerance_px) {
      return degenerate();
    }
  }
  if (phase_ == EpipolarPhase::init) {
    dropped_ = 0;
    // Started at the goal (no baseline: H preferred or no epipoles): straight to the last metre,
    // on the running median of the scale (one detection's scale from a few matches read 1.16
    // at 6 m, and a stationary robot tracks the same points for a few frames).
    const bool near_goal = scale_median > o.last_metre_scale;
    const bool scale_settled = static_cast<int>(hist_scale_.size()) >= o.median_window;
    if (scale_settled && near_goal && (e.prefers_h || !epi_ok)) {
      enter(EpipolarPhase::last_metre, t);
      hold_theta_ = estimate.pose.theta;
    } else if (epi_ok && !e.prefers_h &&
               static_cast<int>(hist_c_.size()) >= std::min(3, o.median_window)) {
      // From the median of three epipoles: eq. (7)'s trajectory starts at e_c(0), and one
      // detection's F put it at 928 px for a true -156 (sweep start 12): the feedforward then
      // turned at the rate limit past the goal until the scene left the view.
      started_ = true;
      e_c0_ = e_c_f_;
      e_t0_ = e_t_f_;
      align_start_ = t;
      enter(EpipolarPhase::align, t);
    } else if ((h_count_ >= o.jump_count || rejected_ >= 2 * o.jump_count) &&
               (scale_settled || !near_goal)) {
      // Far away and H preferred: the view may hold one plane of the goal's scene. F's epipole
      // still points at the goal camera; turning towards it brings more of the scene in.
      if (h_count_ >= o.jump_count && o.max_seek_deg > 0 && epi_ok &&
          std::abs(e_c_f_) >= o.align_tolerance_px) {
        enter(EpipolarPhase::seek, t);
        seek_theta0_ = estimate.pose.theta;
      } else {
        return degenerate();
      }
    }
  }
  if (phase_ == EpipolarPhase::approach &&
      ((scale_median > o.switch_min_scale &&
        (rejected_ >= o.jump_count || h_count_ >= o.jump_count)) ||
       scale_median > o.last_metre_scale)) {
    enter(EpipolarPhase::last_metre, t);
    hold_theta_ = estimate.pose.theta;
  }

  if (rejected_ >= o.jump_count &&
      (phase_ == EpipolarPhase::align || phase_ == EpipolarPhase::approach ||
       phase_ == EpipolarPhase::seek)) {
    // Rejections in a row, far from the goal: the epipole moved for real (turning), or an
    // outlier run captured the median and every true value since is rejected; restart it.
    restart_epipole_history(ec, et, epi_ok);
  }
  if (phase_ == EpipolarPhase::align || phase_ == EpipolarPhase::approach) {
    const double tau = t - align_start_;
    double rate = 0.0;
    ecd = desired_epipole(tau, e_c0_, 0.0, o.T_e, &rate);
    etd = e_t0_;
    const Eigen::Matrix2d E = decoupling_matrix(e_c_f_, e_t_f_, o.f_px, o.distance_m);
    if (phase_ == EpipolarPhase::align) {
      const double nu_c = rate - o.k_c * (e_c_f_ - ecd);
      const double nu_t = -o.k_t * (e_t_f_ - etd);
      // Input-output linearisation [v; w] = E^-1 [nu_c; nu_t]; near e_c = 0 the target epipole
      // does not depend on v (E singular), so v = 0 there.
      const double v = std::abs(e_c_f_) > o.singular_px ? clampv(nu_t / E(1, 0), o.max_align_v)
                                                        : 0.0;
      cmd = {v, (nu_c - E(0, 0) * v) / E(0, 1)};
      if (tau >= o.T_e && std::abs(e_c_f_) < o.align_tolerance_px) enter(EpipolarPhase::approach, t);
    } else {
      const double v = o.approach_v;
      const double nu_c = -o.k_c * e_c_f_;
      cmd = {v, (nu_c - E(0, 0) * v) / E(0, 1)};
    }
  } else if (phase_ == EpipolarPhase::seek) {
    // The first row of E at v = 0: d(e_c)/dt = (f^2 + e_c^2) / f * w.
    cmd = {0.0, -o.k_c * e_c_f_ * o.f_px / (o.f_px * o.f_px + e_c_f_ * e_c_f_)};
  } else if (phase_ == EpipolarPhase::last_metre) {
    if (!e.scale_ok) return hold_or_stop("scale", t);
    const double gap = 1.0 - e.scale;  // > 0: behind the reference position
    double v = o.k_s * o.scene_depth_m * gap;
    if (std::abs(v) < o.min_v) v = std::copysign(o.min_v, gap);
    cmd = {clampv(v, o.approach_v),
           -o.k_r * geometry::wrap_angle(estimate.pose.theta - hold_theta_)};
    if (std::abs(gap) < o.scale_tolerance) {
      if (++done_count_ >= o.converge_frames) {
        cmd = {};
        offset_start_ = estimate.pose;
        enter(compensate_now ? EpipolarPhase::offset_forward : EpipolarPhase::rotate, t);
      }
    } else {
      done_count_ = 0;
    }
  } else if (offset_phase) {
    const double moved = (estimate.pose.translation() - offset_start_.translation()).norm();
    const double left = o.camera_offset_m - moved;
    const double dir = phase_ == EpipolarPhase::offset_forward ? 1.0 : -1.0;
    cmd = {dir * clampv(std::max(2.0 * left, 0.02), o.approach_v), 0.0};
    if (left < 0.002) {
      cmd = {};
      offset_start_ = estimate.pose;
      if (phase_ == EpipolarPhase::offset_forward) {
        enter(EpipolarPhase::rotate, t);
      } else {
        finish(t);
      }
    }
  } else if (phase_ == EpipolarPhase::rotate) {
    if (!e.scale_ok) return hold_or_stop("rotation", t);
    double w = -o.k_r * e.rotation;
    if (std::abs(w) < 0.01 && std::abs(e.rotation) > o.rotation_tolerance)
      w = std::copysign(0.01, w);
    cmd = {0.0, w};
    if (std::abs(e.rotation) < o.rotation_tolerance) {
      if (++done_count_ >= o.converge_frames) {
        cmd = {};
        offset_start_ = estimate.pose;
        if (compensate_now) {
          enter(EpipolarPhase::offset_back, t);
        } else {
          finish(t);
        }
      }
    } else {
      done_count_ = 0;
    }
  }
  dropped_ = 0;
  cmd.v = clampv(std::isfinite(cmd.v) ? cmd.v : 0.0, o.max_v);
  cmd.omega = clampv(std::isfinite(cmd.omega) ? cmd.omega : 0.0, o.max_omega);
  last_cmd_ = cmd;
  out.twist = cmd;
  out.phase = to_string(phase_);
  auto& d = out.diagnostics;
  d.emplace_back("e_c_px", epi_ok ? ec : kNaN);
  d.emplace_back("e_t_px", epi_ok ? et : kNaN);
  d.emplace_back("e_c_filtered_px", e_c_f_);
  d.emplace_back("e_t_filtered_px", e_t_f_);
  d.emplace_back("e_c_desired_px", ecd);
  d.emplace_back("e_t_desired_px", etd);
  d.emplace_back("epipole_rejected", rejected_now ? 1 : 0);
  d.emplace_back("feature_scale", e.scale_ok ? e.scale : kNaN);
  d.emplace_back("image_rotation_deg", e.scale_ok ? e.rotation * 180.0 / M_PI : kNaN);
  return out;
}

}  // namespace visnav::control
