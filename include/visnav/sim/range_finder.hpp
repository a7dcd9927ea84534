#pragma once
// A single-beam range finder in the simulated world: the distance from a point along a
// direction to the first triangle it meets (the IBVS robot's on-board sensor of "Set-Point
// Control of a Mobile Robot with Real-Time Visual Servoing": one distance along the optical
// axis, not the depth of every target corner).
#include <Eigen/Core>
#include <optional>

#include "visnav/sim/world.hpp"

namespace visnav::sim {

/// Distance along the unit-normalised `direction` from `origin` to the nearest triangle of
/// `world` (moving meshes at their pose at time `t_s`), both faces counted; std::nullopt when
/// the ray meets nothing within `max_range_m`.
std::optional<double> cast_ray(const World& world, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double t_s = 0.0,
                               double max_range_m = 1e3);

}  // namespace visnav::sim
