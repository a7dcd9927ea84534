#pragma once
// Injected faults for robustness runs (a scenario's `faults:` section): a camera that drops
// frames (alone or in bursts), delivers stale frames (latency spikes), blurs (motion blur) or adds
// bursts of noise, and a robot link that loses commands. They wrap any CameraSource / Robot, so
// every system meets them through the same seams as real faults.
#include <deque>
#include <memory>

#include "visnav/camera/frame.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/robot/robot.hpp"

namespace visnav::sim {

struct CameraFaults {
  double drop_probability = 0.0;   ///< per frame: a drop starts (no frame for drop_burst_frames)
  int drop_burst_frames = 1;       ///< frames lost per drop
  double latency_spike_probability = 0.0;  ///< per frame: a spike starts...
  int latency_spike_frames = 3;    ///< ...delivering the frame this many frames old, as long
  double blur_probability = 0.0;   ///< per frame: horizontal motion blur...
  double blur_px = 7.0;            ///< ...over this many pixels
  double noise_burst_probability = 0.0;  ///< per frame: Gaussian noise...
  double noise_burst_sigma = 25.0;       ///< ...of this sigma (grey levels)
  bool any() const;
  /// visnav::Error for probabilities outside [0, 1) or sizes out of range.
  void validate() const;
};

struct RobotFaults {
  double command_loss_probability = 0.0;  ///< per command: lost (the robot keeps the last one)
  bool any() const { return command_loss_probability > 0.0; }
  void validate() const;
};

/// A camera with faults; wraps (does not own) `inner`.
class FaultyCamera : public camera::CameraSource {
 public:
  FaultyCamera(camera::CameraSource& inner, const CameraFaults& faults, Rng rng);
  std::optional<camera::Frame> grab() override;
  int dropped() const { return dropped_; }
  int stale() const { return stale_; }

 private:
  camera::CameraSource& inner_;
  CameraFaults faults_;
  Rng rng_;
  int drop_left_ = 0, spike_left_ = 0;
  int dropped_ = 0, stale_ = 0;
  std::deque<camera::Frame> history_;  ///< the last frames, newest last (latency spikes)
};

/// A robot link that loses commands; wraps (does not own) `inner`.
class FaultyRobot : public robot::Robot {
 public:
  FaultyRobot(robot::Robot& inner, const RobotFaults& faults, Rng rng);
  void command(const geometry::Twist2& twist) override;
  geometry::Pose2 odometry() const override { return inner_.odometry(); }
  void stop() override;
  void annotate(double t, std::string_view phase, std::string_view status) override {
    inner_.annotate(t, phase, status);
  }
  int lost() const { return lost_; }

 private:
  bool lose() { return faults_.command_loss_probability > 0 && rng_.uniform() < faults_.command_loss_probability; }

  robot::Robot& inner_;
  RobotFaults faults_;
  Rng rng_;
  int lost_ = 0;
};

}  // namespace visnav::sim
