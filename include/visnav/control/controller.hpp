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

enum class Status { running, converged, lost, failed };

inline const char* to_string(Status s) {
  switch (s) {
    case Status::running: return "running";
    case Status::converged: return "converged";
    case Status::lost: return "lost";
    case Status::failed: return "failed";
  }
  return "unknown";
}

struct ControlOutput {
  geometry::Twist2 twist;
  /// Printable name of the controller's phase (its phase enum's to_string, static storage), for
  /// logs, plots and reasons; controllers keep their state as the enum itself.
  std::string_view phase;
  Status status = Status::running;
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
