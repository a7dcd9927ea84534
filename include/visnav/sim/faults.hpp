#pragma once
// Injected faults for robustness runs (a scenario's `faults:` section): a camera that drops
// frames (in bursts), delivers stale frames (latency spikes), blurs (motion blur) or adds bursts
// of noise, and a robot link that loses commands. They wrap any CameraSource / Robot, so every
// system meets them through the same seams as real faults. A stereo frame is one frame: dropped,
// stale, blurred or noisy as a whole (both images). Outlier matches are injected by the matching
// stages themselves (vision::MatchOutliers), from `Faults::outlier_match_fraction`.
#include <algorithm>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "visnav/camera/frame.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/robot/robot.hpp"

namespace visnav::sim {

struct CameraFaults {
  /// per delivered frame: a burst of drops starts on the next one (bursts never merge: the frame
  /// after a burst is delivered, so a gap is one burst long)
  double drop_probability = 0.0;
  int drop_burst_frames = 1;       ///< frames lost per burst (its shortest, with a maximum)...
  int drop_burst_max_frames = 0;   ///< ...its longest, uniform in between (0: fixed length)
  double latency_spike_probability = 0.0;  ///< per frame: a spike starts...
  int latency_spike_frames = 3;    ///< ...delivering the frame this many frames old, as long
  double blur_probability = 0.0;   ///< per frame: horizontal motion blur...
  double blur_px = 7.0;            ///< ...over this many pixels
  double noise_burst_probability = 0.0;  ///< per frame: Gaussian noise...
  double noise_burst_sigma = 25.0;       ///< ...of this sigma (grey levels)
  bool any() const;
  /// visnav::Error for probabilities outside [0, 1) or sizes out of range.
  void validate() const;
  /// The longest burst (drop_burst_frames when the length is fixed).
  int longest_burst() const { return std::max(drop_burst_frames, drop_burst_max_frames); }
  bool operator==(const CameraFaults&) const = default;
};

struct RobotFaults {
  double command_loss_probability = 0.0;  ///< per command: lost (the robot keeps the last one)
  bool any() const { return command_loss_probability > 0.0; }
  void validate() const;
  bool operator==(const RobotFaults&) const = default;
};

/// Every injected fault of a run (a scenario's `faults:` section).
struct Faults {
  CameraFaults camera;
  RobotFaults robot;
  /// Of the matches a system hands its robust estimator (F, PnP), this fraction is made wrong
  /// (systems that match features: epipolar homing, visual-map, the stereo systems' odometry).
  double outlier_match_fraction = 0.0;
  bool operator==(const Faults&) const = default;
};

/// The standard profile every system's sweep can run with (`faults: {profile: standard}`,
/// `visnav sweep --faults standard`; README.md, "Faults"): 10 % of the frames dropped in bursts
/// of 1-5, 2 % latency spikes, blur and noise bursts, 2 % lost commands, 30 % outlier matches.
Faults standard_fault_profile();
/// The named profiles: "none" (no faults) and "standard".
const std::vector<std::pair<std::string, Faults>>& fault_profiles();

/// A camera with faults; wraps (does not own) `inner`.
class FaultyCamera : public camera::CameraSource {
 public:
  FaultyCamera(camera::CameraSource& inner, const CameraFaults& faults, Rng rng);
  std::optional<camera::Frame> grab() override;
  int dropped() const { return dropped_; }
  int stale() const { return stale_; }

 private:
  void add_noise(cv::Mat& image);

  camera::CameraSource& inner_;
  CameraFaults faults_;
  Rng rng_;
  int drop_left_ = 0, spike_left_ = 0;
  bool after_burst_ = false;  ///< the last frame was dropped: this one is delivered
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
