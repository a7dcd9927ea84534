#pragma once
// A planned approach in front of a servo (the colour-target report, section 3.1.2): track a
// timed reference path by backstepping on the loop's estimate (odometry) while the target may be
// out of sight, then hand over to the servo once the reference has ended, the robot is within
// `tolerance_m` of the path's end and the target was detected in `detect_frames` consecutive
// frames. Two wrappers share one HandoverState: the perception's (which keeps the watchdog fed
// while the approach drives blind and records whether the target was seen) and the controller's.
#include <memory>
#include <string_view>

#include "visnav/control/backstepping.hpp"
#include "visnav/control/controller.hpp"
#include "visnav/planning/path_smoothing.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::control {

struct HandoverOptions {
  double tolerance_m = 0.15;  ///< the robot within this of the path's end
  int detect_frames = 3;      ///< consecutive frames with the target found
  /// After the reference has ended: give up (failed, approach_timeout) this much later.
  double timeout_s = 10.0;
};

/// What the two wrappers share: whether the servo has taken over, and the last detection.
struct HandoverState {
  bool handed_over = false;
  bool target_seen = false;
  double handover_time = -1.0;
};

/// The phase names the approach reports (static storage).
inline constexpr std::string_view kApproachPhase = "approach";
inline constexpr std::string_view kApproachTurnPhase = "approach_turn";
inline constexpr std::string_view kApproachTimeoutPhase = "approach_timeout";

/// Lets the approach drive on odometry while the target is out of sight: the loop's watchdog
/// stops the robot when no valid observation arrives, which is right for the servo but not for a
/// phase that does not look at the target. Records whether the target was seen.
class ApproachPerception : public vision::Perception {
 public:
  ApproachPerception(std::unique_ptr<vision::Perception> inner,
                     std::shared_ptr<HandoverState> state);
  vision::Observation process(const camera::Frame& frame) override;

 private:
  std::unique_ptr<vision::Perception> inner_;
  std::shared_ptr<HandoverState> state_;
};

/// Tracks the planned reference by backstepping until the handover, then runs the servo.
class ApproachController : public Controller {
 public:
  /// `path` must outlive the controller.
  ApproachController(std::unique_ptr<Controller> servo, std::shared_ptr<HandoverState> state,
                     const planning::TimedPath& path, Eigen::Vector2d end,
                     const BacksteppingGains& gains, const HandoverOptions& options);
  ControlOutput step(const vision::Observation& obs, const estimation::Estimate& est,
                     double t) override;

 private:
  std::unique_ptr<Controller> servo_;
  std::shared_ptr<HandoverState> state_;
  const planning::TimedPath& path_;
  Eigen::Vector2d end_;
  BacksteppingGains gains_;
  HandoverOptions options_;
  double t0_ = -1.0;
  int seen_frames_ = 0;
};

}  // namespace visnav::control
