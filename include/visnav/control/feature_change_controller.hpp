#pragma once
// The KSU-IMR paper's network as the servo controller ("Neural Network Vision-Based Visual
// Servoing and Navigation for KSU-IMR Mobile Robot Using Epipolar Geometry", section IV,
// eqs. (16)-(21), and section V-B): a learned map stands in for the inverse feature Jacobian of
// (18), from the differential feature change f_d - f_c to the differential posture change, and
// the robot is driven by (19)-(20): (v, omega) = K_p (dx, dtheta) of the network's output,
// saturated. No posture law, no rotation phase: the network's output is the command. The map
// reaches the controller through FeatureChangeRegressor (control/ cannot depend on learning/).
#include <Eigen/Core>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "visnav/control/controller.hpp"
#include "visnav/control/stall_clock.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::control {

/// (current, desired image points) -> the differential posture change that takes the robot from
/// the current view to the desired one, in the robot frame (dx, dy, dtheta).
class FeatureChangeRegressor {
 public:
  virtual ~FeatureChangeRegressor() = default;
  virtual geometry::Pose2 posture_change(std::span<const Eigen::Vector2d> current,
                                         std::span<const Eigen::Vector2d> desired) const = 0;
};

/// The gain matrix K_p of (19), diagonal, and the saturation of the command.
struct FeatureChangeGains {
  double k_v = 0.5;      ///< 1/s: v = k_v * dx
  double k_omega = 1.0;  ///< 1/s: omega = k_omega * dtheta
  double max_v = 0.3;    ///< m/s; (v, omega) scaled together to both limits (keeps the ratio)
  double max_omega = 0.8;
  void validate() const;
};

/// (19)-(20) on a posture change: (k_v dx, k_omega dtheta), saturated. The lateral dy is not a
/// motion a unicycle can make (the Brockett limit of two-input IBVS): it is not commanded.
geometry::Twist2 feature_change_command(const geometry::Pose2& change,
                                        const FeatureChangeGains& gains);

enum class FeatureChangePhase { kServo, kConverged, kStalled, kLost };
std::string_view to_string(FeatureChangePhase phase);

class FeatureChangeController : public Controller {
 public:
  struct Options {
    std::shared_ptr<const FeatureChangeRegressor> regressor;
    std::vector<Eigen::Vector2d> desired_pixels;  ///< the goal image's 8 points
    FeatureChangeGains gains;
    double convergence_px = 1.0;  ///< converged: RMS feature error below this ...
    int convergence_frames = 5;   ///< ... for this many frames in a row
    /// Failed ("stalled") when the RMS error has not fallen by stall_improvement of its best
    /// for this long (0: never); the paper has no stop rule, this one is ours (as the IBVS
    /// law's), so a run that stalls laterally ends instead of waiting for the time-out.
    double stall_time_s = 3.0;
    double stall_improvement = 0.01;
    void validate() const;
  };

  explicit FeatureChangeController(Options options);

  /// Reads the observation's points (as many as desired_pixels, else "lost": the robot stops).
  /// Diagnostics: feature_error_px, pred_dx, pred_dy, pred_dtheta, v_cmd, omega_cmd.
  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;

 private:
  Options options_;
  FeatureChangePhase phase_ = FeatureChangePhase::kServo;
  int frames_below_ = 0;
  StallClock stall_;
};

}  // namespace visnav::control
