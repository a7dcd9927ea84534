#pragma once
// What perception hands to estimation and control for one frame. One struct for all systems:
// the common parts (validity, status, image points) and the system's own typed measurement as a
// payload; `valid` is false when the target or scene was lost.
#include <Eigen/Core>
#include <any>
#include <optional>
#include <string>
#include <vector>

#include "visnav/camera/frame.hpp"

namespace visnav::vision {

struct Observation {
  double stamp = 0.0;        ///< capture time of the frame it came from, seconds
  std::int64_t frame_index = -1;
  bool valid = false;        ///< false: target lost / too few features
  std::string status;        ///< "ok", "target lost", "too few matches", ...
  /// Image feature points in pixels, in the same order as the desired points (e.g. the colour
  /// square's four corners).
  std::vector<Eigen::Vector2d> points;
  /// Depth of each point along the optical axis when measured (range finder, apparent size).
  std::vector<double> depths;
  /// The system's own measurement (vision::EpipolarObservation, mapping::StereoMappingStep, ...),
  /// set by its perception and read by its controller with payload_as<T>(): typed end to end.
  std::any payload;
  /// Named scalar diagnostics for the logs and plots only (area, matches, inliers, ...); no
  /// controller reads them.
  std::vector<std::pair<std::string, double>> diagnostics;

  /// The payload if it holds a T, else nullptr.
  template <class T>
  const T* payload_as() const {
    return std::any_cast<T>(&payload);
  }
};

/// Turns frames into observations (colour target, features and epipoles, stereo map, ...).
class Perception {
 public:
  virtual ~Perception() = default;
  virtual Observation process(const camera::Frame& frame) = 0;
  /// A perception with a background worker whose results merge at a fixed frame (reproducible
  /// runs) reports how long the last process() was blocked waiting for it, milliseconds; the
  /// loop logs that as its own stage ("perceive_wait") apart from "perceive". Empty: no worker.
  virtual std::optional<double> last_wait_ms() const { return std::nullopt; }
};

}  // namespace visnav::vision
