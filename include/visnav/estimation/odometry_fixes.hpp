#pragma once
// A pose in a map's frame from wheel odometry corrected by occasional absolute fixes (the visual
// map's PnP localisation against a node): the first fix places the odometry frame in the map
// (map_T_odom); each later fix is blended into the odometry's prediction with `gain`, because
// PnP jitters by centimetres from frame to frame while the odometry drifts slowly.
#include <optional>

#include "visnav/estimation/estimate.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::estimation {

class OdometryWithFixes {
 public:
  explicit OdometryWithFixes(double gain) : gain_(gain) {}

  /// The estimate for this step's odometry, after the fix (if any); invalid before the first.
  Estimate update(const geometry::Pose2& odometry, const std::optional<geometry::Pose2>& fix);

  int fixes() const { return fixes_; }

 private:
  double gain_;
  geometry::Pose2 map_T_odom_;
  bool fixed_ = false;
  int fixes_ = 0;
};

}  // namespace visnav::estimation
