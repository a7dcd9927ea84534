#pragma once
// The stall test of the image-error servos (IBVS, the feature-change network): a run fails
// "stalled" once the error has not fallen by a fraction of its best for a while, so that a
// two-input robot stuck where no command reduces the error (Brockett) stops instead of waiting
// for the time-out. Ours: neither paper has a stop rule.
#include <cmath>
#include <string_view>

#include "visnav/core/error.hpp"

namespace visnav::control {

class StallClock {
 public:
  /// Throws visnav::Error naming `who` unless time_s >= 0 (0: never stalls) and improvement in
  /// [0, 1).
  static void validate(double time_s, double improvement, std::string_view who) {
    require(std::isfinite(time_s) && time_s >= 0.0 && improvement >= 0.0 && improvement < 1.0,
            "{}: stall_time_s {} must be >= 0 and stall_improvement {} in [0, 1)", who, time_s,
            improvement);
  }
  /// The next update() starts the clock afresh (its error becomes the best).
  void reset() { started_ = false; }
  /// This step's error at time t: restarts the clock when the error falls by `improvement` of its
  /// best; true once it has not for more than `time_s`.
  bool update(double error, double t, double time_s, double improvement) {
    if (!started_ || error < best_ * (1.0 - improvement)) {
      best_ = error;
      since_ = t;
      started_ = true;
    }
    return time_s > 0.0 && t - since_ > time_s;
  }

 private:
  bool started_ = false;
  double best_ = 0.0, since_ = 0.0;
};

}  // namespace visnav::control
