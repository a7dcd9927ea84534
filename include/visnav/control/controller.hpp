#pragma once
// The controller interface of the loop: observation + estimate -> twist, phase and status.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "visnav/estimation/estimate.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::control {

enum class Status { kRunning, kConverged, kLost, kFailed };

inline const char* to_string(Status s) {
  switch (s) {
    case Status::kRunning:
      return "running";
    case Status::kConverged:
      return "converged";
    case Status::kLost:
      return "lost";
    case Status::kFailed:
      return "failed";
  }
  return "unknown";
}

struct ControlOutput {
  geometry::Twist2 twist;
  /// Printable name of the controller's phase (its phase enum's to_string, static storage), for
  /// logs, plots and reasons; controllers keep their state as the enum itself.
  std::string_view phase;
  Status status = Status::kRunning;
  /// Named values the recorder logs (feature error, gain, ...).
  std::vector<std::pair<std::string, double>> diagnostics;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual ControlOutput step(const vision::Observation& observation,
                             const estimation::Estimate& estimate, double t) = 0;
};

}  // namespace visnav::control
