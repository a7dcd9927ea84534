#pragma once
// Cast shadows of a World under a Sun (world.hpp): an orthographic depth map seen from the sun,
// over the whole world, built once. A point is in shadow when something lies between it and
// the sun, i.e. the map holds a surface nearer to the sun than the point by more than the bias.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "visnav/sim/world.hpp"

namespace visnav::sim {

class ShadowMap {
 public:
  /// Rasterises every triangle of `world` (static meshes at their built pose) along the sun's
  /// rays. visnav::Error for a bad sun.
  ShadowMap(const World& world, const Sun& sun);

  /// True when the sun sees `world_point` (also outside the map: nothing there casts shadow).
  bool lit(const Eigen::Vector3d& world_point) const;
  const Sun& sun() const { return sun_; }

 private:
  Sun sun_;
  Eigen::Matrix3d light_R_world_;  ///< rows: across 1, across 2, towards the sun
  Eigen::Vector2d origin_;         ///< (across 1, across 2) of cell (0, 0)'s corner
  double cell_ = 0.0;
  double bias_ = 0.0;  ///< the sun's bias plus the map's sampling error on the ground
  cv::Mat nearest_;    ///< CV_32F: the largest "towards the sun" coordinate per cell, -inf if none
};

}  // namespace visnav::sim
