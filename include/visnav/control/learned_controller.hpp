#pragma once
// The learned visual servo of the KSU-IMR paper (sections IV-V): the rotation error is first
// removed with the epipolar geometry between the current and the goal view, then a learned map
// from the 8 image points to the posture difference drives the robot. The map reaches this
// controller through GoalRegressor, so control/ does not depend on learning/ (the layering puts
// learning below control); learning::MlpGoalRegressor is the network behind it.
#include <Eigen/Core>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "visnav/control/controller.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::control {

/// Payload of the learned-servo perception (Observation::payload).
struct LearnedServoObservation {
  /// The 8 target points (square A TL, TR, BR, BL, then square B), pixels; also
  /// Observation::points.
  std::vector<Eigen::Vector2d> pixels;
  /// Camera yaw relative to the goal view from the planar-motion essential matrix of the 8
  /// points against the goal image's (radians, positive = turned left); valid when rotation_ok.
  bool rotation_ok = false;
  double rotation = 0.0;
};

/// Image points -> the goal pose in the robot frame (dx, dy, dtheta).
class GoalRegressor {
 public:
  virtual ~GoalRegressor() = default;
  virtual geometry::Pose2 goal_in_robot(std::span<const Eigen::Vector2d> pixels) const = 0;
};

/// Posture law towards a goal behind a target the camera must keep in view: the robot steers at
/// a carrot on the goal's line of approach, `lookahead` of the remaining distance ahead of the
/// robot's projection on that line (never past the goal), with the desired heading clamped to
/// +-max_heading so the target stays in the field of view; v = k_v * remaining distance along the
/// line (backwards when past the goal); inside final_radius only the heading is corrected. Unlike
/// a polar-coordinate (Astolfi) law it does not swing towards the goal point at the end, which
/// turns the camera away from the target.
struct PostureGains {
  double k_v = 0.5;        ///< 1/s
  double k_heading = 1.5;  ///< 1/s
  double lookahead = 0.6;  ///< carrot distance / remaining distance
  double min_lookahead_m = 0.15;
  double max_heading_deg = 15.0;
  double min_v = 0.03;  ///< m/s while outside final_radius (no creeping to a halt)
  double final_radius_m = 0.02;
  /// The controller backs up at this speed (m/s) when the lateral error is too large for the
  /// remaining distance, then approaches again (each approach shrinks the lateral error).
  double reverse_v = 0.1;
  void validate() const;
};

/// Headings of the robot in the goal frame (rad), [lo, hi], that keep the target in the image.
struct HeadingWindow {
  double lo = 0.0, hi = 0.0;
};

/// The posture law on a goal offset (also what labels the command comparison of training). With
/// a window, the desired heading is also clamped into it (after the +-max_heading clamp).
geometry::Twist2 posture_law(const geometry::Pose2& goal_in_robot, const PostureGains& gains,
                             const HeadingWindow* view = nullptr);

/// align: epipolar rotation removal; servo: posture law on the network's estimate; turn: within
/// position_tol_m, heading only; converged; lost.
enum class LearnedPhase { kAlign, kServo, kTurn, kConverged, kLost };
std::string_view to_string(LearnedPhase phase);

class LearnedController : public Controller {
 public:
  struct Options {
    std::shared_ptr<const GoalRegressor> regressor;
    /// The goal image's 8 points, for the feature-error diagnostic and the convergence test.
    std::vector<Eigen::Vector2d> desired_pixels;
    bool align_first = true;     ///< remove the epipolar rotation first (the paper's order)
    double align_tol_deg = 2.0;  ///< ... until it is below this
    double align_gain = 1.0;     ///< omega = -align_gain * rotation while aligning
    PostureGains gains;
    double position_tol_m = 0.03;  ///< converged: predicted offset below these ...
    double heading_tol_deg = 2.0;
    int convergence_frames = 5;  ///< ... for this many frames in a row
    double max_v = 0.0;          ///< > 0: scale (v, omega) to these limits (keeps the ratio)
    double max_omega = 0.0;
    /// Visibility guard (not in the paper; issue 24: the back-up at the heading clamp turned a
    /// square out of the image in 62 of 200 starts): with a point within border_margin_px of
    /// the left (right) image border, the turn is never away from it and at least
    /// border_gain * (its depth into the margin) / focal_px towards it; with points in both
    /// margins the robot backs straight away (which shrinks the target). image_width_px 0: off.
    int image_width_px = 0;
    double focal_px = 0.0;
    double principal_px = 0.0;  ///< cx of the true camera (the guard's image centre)
    double border_margin_px = 25.0;
    double border_gain = 2.0;  ///< 1/s
    /// With the guard on: also clamp the posture law's and the back-up's desired heading (and
    /// the align turn) to the headings that keep every point out of the margins, computed from
    /// the points' bearings, so the law plans within the view instead of the guard correcting it
    /// afterwards (the field-of-view-constrained extremal of Bhattacharya, Murrieta-Cid and
    /// Hutchinson, IEEE T-RO 23(1), 2007: where the constraint is active the robot moves with
    /// the target held at the border of the view).
    bool view_window = true;
    void validate() const;
  };

  explicit LearnedController(Options options);

  /// Reads payload_as<LearnedServoObservation>(); an observation without it, or invalid, is
  /// "lost". Diagnostics: feature_error_px, pred_dx, pred_dy, pred_dtheta, epipolar_rotation,
  /// v_cmd, omega_cmd.
  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;

 private:
  Options options_;
  LearnedPhase phase_ = LearnedPhase::kAlign;
  int frames_below_ = 0;
  bool near_ = false;
  bool reversing_ = false;
};

}  // namespace visnav::control
