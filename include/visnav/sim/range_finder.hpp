#pragma once
// A single-beam range finder in the simulated world: the distance from a point along a
// direction to the first triangle it meets (the IBVS robot's on-board sensor of "Set-Point
// Control of a Mobile Robot with Real-Time Visual Servoing": one distance along the optical
// axis, not the depth of every target corner).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>

#include "visnav/core/rng.hpp"
#include "visnav/sim/world.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::sim {

/// Distance along the unit-normalised `direction` from `origin` to the nearest triangle of
/// `world` (moving meshes at their pose at time `t_s`), both faces counted; std::nullopt when
/// the ray meets nothing within `max_range_m`.
std::optional<double> cast_ray(const World& world, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double t_s = 0.0,
                               double max_range_m = 1e3);

/// The distance the range finder reads: one beam along the camera's optical axis (std::nullopt:
/// no hit).
std::optional<double> axis_range(const World& world, const Eigen::Isometry3d& world_T_camera,
                                 double t_s);

/// The paper's on-board range finder in front of a perception: one distance along the optical
/// axis, with noise, given to every image point as its depth (the report's robot had one such
/// sensor; for a poster facing the camera it is the depth of the whole square, obliquely it is
/// the depth at the axis). No echo: no depths, and the controller falls back to the desired ones.
class RangeFinderPerception : public vision::Perception {
 public:
  RangeFinderPerception(std::unique_ptr<vision::Perception> inner, const World& world,
                        std::function<Eigen::Isometry3d()> world_T_camera,
                        std::function<double()> time, double noise_m, Rng rng);

  vision::Observation process(const camera::Frame& frame) override;

 private:
  std::unique_ptr<vision::Perception> inner_;
  const World& world_;
  std::function<Eigen::Isometry3d()> world_T_camera_;
  std::function<double()> time_;
  double noise_m_;
  Rng rng_;
};

}  // namespace visnav::sim
