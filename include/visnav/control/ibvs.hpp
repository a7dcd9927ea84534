#pragma once
// Image-based visual servoing of a unicycle robot towards a set point given by desired image
// points, as in "Set-Point Control of a Mobile Robot with Real-Time Visual Servoing" (ch. 2.5 and
// 3): error e = s - s* (3.1) on normalised point coordinates (3.2), point interaction matrix L
// (3.3)-(3.4), robot-camera twist transform G (2.12)/(3.7), the reduced 2n x 2 matrix N (3.8)
// and the pseudo-inverse law (v, omega) = -lambda N^+ e ((3.5)-(3.6) with N in place of L).
// Wheel speeds (2.13), (3.9)-(3.10) are only the wheel mapping of (v, omega) and live in robot/.
// Derivation and frames: docs/ibvs-colour.md.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/control/adaptive_gain.hpp"
#include "visnav/control/controller.hpp"
#include "visnav/control/stall_clock.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::control {

/// Interaction matrix (3.3) of a normalised image point (x, y) = (X/Z, Y/Z) at depth Z > 0:
/// d(x, y)/dt = L * (v, w), the camera twist in the camera optical frame (z forward, x right,
/// y down), linear velocity first. The observed point is static.
Eigen::Matrix<double, 2, 6> point_interaction_matrix(double x, double y, double Z);

/// The camera twist (v, w) in the camera frame produced by the unicycle input (v, omega), v along
/// the base x axis and omega about the base z axis: column 0 for v, column 1 for omega. It is the
/// v and omega columns of adjoint(camera_T_robot) = G^-1 of (2.12); a camera off the rotation
/// axis gets a linear velocity omega * (e_z x d) from the rotation.
Eigen::Matrix<double, 6, 2> camera_twist_from_unicycle(const Eigen::Isometry3d& robot_T_camera);

/// N of (3.8): stacked point interaction matrices times camera_twist_from_unicycle, 2n x 2, so
/// that d s / dt = N * (v, omega) for the normalised points s. Throws visnav::Error on mismatched
/// sizes or a non-positive depth.
Eigen::MatrixXd reduced_interaction_matrix(const std::vector<Eigen::Vector2d>& normalized_points,
                                           const std::vector<double>& depths,
                                           const Eigen::Isometry3d& robot_T_camera);

/// Depths of the four corners (order top-left, top-right, bottom-right, bottom-left) of a square
/// target of side `side_m` from its apparent size: a segment parallel to the image plane at depth
/// Z has normalised length side / Z, so each corner takes the depth of its (near vertical) side
/// (TL-BL for the left corners, TR-BR for the right ones). Exact for a vertical poster seen by a
/// level camera, whatever the heading; an approximation under camera tilt.
std::vector<double> depths_from_apparent_size(
    const std::vector<Eigen::Vector2d>& normalized_corners, double side_m);

/// RMS over points of the pixel distance |p_i - q_i| (sizes must match).
double rms_pixel_error(const std::vector<Eigen::Vector2d>& p,
                       const std::vector<Eigen::Vector2d>& q);

/// Phases of the set-point IBVS controller.
enum class IbvsPhase { kAlign, kServo, kConverged, kStalled, kLost };
std::string_view to_string(IbvsPhase phase);

/// The set-point IBVS controller. State across calls: convergence counter and the align phase.
class IbvsController : public Controller {
 public:
  /// Where the depth Z of each point in L comes from.
  enum class Depth {
    kMeasured,  ///< Observation::depths (a range finder, as in the paper); falls back to desired
    kApparentSize,  ///< depths_from_apparent_size (needs 4 ordered corners and target_side_m)
    kDesired,       ///< the constant desired depths (no depth sensing at all)
  };
  /// Which interaction matrix the law inverts (Chaumette & Hutchinson, Visual servo control I).
  enum class Interaction {
    kCurrent,  ///< N(s, Z): the paper's choice
    kDesired,  ///< N(s*, Z*): constant, computed once
    kMean,     ///< (N(s, Z) + N(s*, Z*)) / 2
  };

  struct Options {
    camera::PinholeCamera camera;
    /// Camera mount on the base (REP-103 base, optical camera frame). Default: forward-looking
    /// camera at the base origin.
    Eigen::Isometry3d robot_T_camera =
        geometry::make_isometry(geometry::body_R_optical(), Eigen::Vector3d::Zero());
    /// s* in pixels, in the order the perception reports points (colour target: TL, TR, BR, BL).
    std::vector<Eigen::Vector2d> desired_pixels;
    /// Depth Z* of each desired point (m); empty: every point at desired_depth_m.
    std::vector<double> desired_depths;
    double desired_depth_m = 0.8;
    double target_side_m = 0.2;  ///< side of the square target, for Depth::kApparentSize
    Depth depth = Depth::kApparentSize;
    Interaction interaction = Interaction::kCurrent;
    AdaptiveGain gain = AdaptiveGain::constant(0.5);  ///< lambda, on the 2-norm of e (normalised)
    double convergence_px = 0.5;  ///< converged when the RMS pixel error stays below this ...
    int convergence_frames = 5;   ///< ... for this many consecutive frames (then command zero)
    /// > 0: start (and restart after a loss) with a rotation-only phase ("align", v = 0) until
    /// the horizontal error of the points' centroid is below this many pixels, then the full law
    /// ("servo"). 0: the paper's law from the start. See docs/ibvs-colour.md on why this matters.
    double align_first_px = 0.0;
    /// Stall test: the run fails with phase "stalled" when the RMS error has not improved by
    /// `stall_improvement` (fraction) for `stall_time_s` seconds while above convergence: a
    /// two-input robot stuck where N^T e = 0 (Brockett) stops instead of waiting forever.
    /// 0 disables it.
    double stall_time_s = 3.0;
    double stall_improvement = 0.02;
    /// > 0: scale (v, omega) uniformly so |v| <= max_v and |omega| <= max_omega (keeps the
    /// direction of the command, hence the decrease of |e|). 0: no limit here.
    double max_v = 0.0;
    double max_omega = 0.0;

    /// Throws visnav::Error naming the bad field.
    void validate() const;
  };

  explicit IbvsController(Options options);

  /// Phases: "align", "servo", "converged", "lost". Diagnostics: feature_error_px (RMS),
  /// feature_error_max_px, error_norm (normalised), gain, depth_m (mean depth used), v_cmd,
  /// omega_cmd.
  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;

  /// Forgets the convergence counter and restarts with the align phase (if enabled).
  void reset();

  const Options& options() const { return options_; }
  /// N of the last step (empty before the first valid step), for diagnostics and tests.
  const Eigen::MatrixXd& last_interaction() const { return last_N_; }

 private:
  /// last_N_ from the current points s at depths Z, per Options::interaction.
  void update_interaction(const std::vector<Eigen::Vector2d>& s, const std::vector<double>& Z);
  /// Restarts the stall clock on an improvement; true once the RMS error has stalled.
  bool update_stall_clock(double rms_px, double t);

  Options options_;
  std::vector<Eigen::Vector2d> desired_normalized_;
  std::vector<double> desired_depths_;
  Eigen::MatrixXd desired_N_;
  Eigen::MatrixXd last_N_;
  int frames_below_ = 0;
  StallClock stall_;
  bool aligning_ = true;
};

}  // namespace visnav::control
