#include "visnav/sim/range_finder.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::sim {

std::optional<double> cast_ray(const World& world, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double t_s, double max_range_m) {
  require(origin.allFinite() && direction.allFinite() && direction.norm() > 0.0,
          "cast_ray: the origin and a non-zero direction must be finite");
  const Eigen::Vector3d d = direction.normalized();
  double best = max_range_m;
  bool hit = false;
  // Moller-Trumbore on every triangle: the worlds are small (hundreds of triangles), and the
  // sensor is read once per frame.
  for (const Triangle& tri : world.triangles()) {
    const Eigen::Vector3d off = world.mesh_offset(tri.mesh, t_s);
    const Eigen::Vector3d p0 = tri.p[0] + off;
    const Eigen::Vector3d e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Eigen::Vector3d h = d.cross(e2);
    const double a = e1.dot(h);
    if (std::abs(a) < 1e-12) continue;  // parallel to the triangle
    const Eigen::Vector3d s = origin - p0;
    const double u = s.dot(h) / a;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / a;
    if (v < 0.0 || u + v > 1.0) continue;
    const double dist = e2.dot(q) / a;
    if (dist > 1e-9 && dist < best) {
      best = dist;
      hit = true;
    }
  }
  if (!hit) return std::nullopt;
  return best;
}

std::optional<double> axis_range(const World& world, const Eigen::Isometry3d& world_T_camera,
                                 double t_s) {
  return cast_ray(world, world_T_camera.translation(), world_T_camera.linear().col(2), t_s);
}

RangeFinderPerception::RangeFinderPerception(std::unique_ptr<vision::Perception> inner,
                                             const World& world,
                                             std::function<Eigen::Isometry3d()> world_T_camera,
                                             std::function<double()> time, double noise_m, Rng rng)
    : inner_(std::move(inner)),
      world_(world),
      world_T_camera_(std::move(world_T_camera)),
      time_(std::move(time)),
      noise_m_(noise_m),
      rng_(rng) {}

vision::Observation RangeFinderPerception::process(const camera::Frame& frame) {
  vision::Observation obs = inner_->process(frame);
  if (!obs.valid) return obs;
  obs.depths.clear();
  if (const auto r = axis_range(world_, world_T_camera_(), time_()))
    obs.depths.assign(obs.points.size(), *r + rng_.normal(0.0, noise_m_));
  return obs;
}

}  // namespace visnav::sim
