#pragma once
// Rendered two-view scenes with known geometry for the feature and epipolar CLI tests. Uses the
// simulator (sim module), so it is included only by test binaries that link visnav_sim or later
// (sim_tests, cli_tests), never by vision_tests.
#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

#include "visnav/camera/pinhole.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/texture.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::test {

/// Camera optical frame (z forward, x right, y down) at world position p, looking along world
/// +x rotated by yaw about world z (REP-103 world: x forward, y left, z up).
inline Eigen::Isometry3d camera_pose(const Eigen::Vector3d& p, double yaw) {
  Eigen::Matrix3d base;
  base.col(0) = Eigen::Vector3d(0, -1, 0);  // optical x = world -y
  base.col(1) = Eigen::Vector3d(0, 0, -1);  // optical y = world -z
  base.col(2) = Eigen::Vector3d(1, 0, 0);   // optical z = world +x
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base;
  T.translation() = p;
  return T;
}

/// Several fronto-parallel-ish textured planes at 3-7 m (planar = false), or one plane at 4 m
/// filling the view (planar = true). Camera height 1 m.
inline sim::World textured_scene(bool planar, std::uint64_t seed = 7) {
  sim::World w;
  const int t0 = w.add_texture(sim::make_feature_texture(seed, 512));
  const int t1 = w.add_texture(sim::make_feature_texture(seed + 1, 512));
  const int t2 = w.add_texture(sim::make_feature_texture(seed + 2, 512));
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (planar) {
    w.add_plane({4.0, 0.0, 1.0}, -Eigen::Vector3d::UnitX(), up, 8.0, 6.0, t0, {2.0, 1.5});
    return w;
  }
  // A back wall and nearer panels at different depths and slants (true 3D structure).
  w.add_plane({7.0, 0.0, 1.0}, -Eigen::Vector3d::UnitX(), up, 12.0, 8.0, t0, {3.0, 2.0});
  w.add_plane({4.0, 1.2, 1.2}, Eigen::Vector3d(-1, -0.4, 0).normalized(), up, 1.8, 1.8, t1);
  w.add_plane({3.2, -1.0, 0.8}, Eigen::Vector3d(-1, 0.5, 0).normalized(), up, 1.6, 1.6, t2);
  w.add_plane({5.0, -0.2, 2.0}, Eigen::Vector3d(-1, 0, -0.3).normalized(), up, 2.0, 1.2, t1);
  w.add_plane({3.0, 0.3, 0.2}, Eigen::Vector3d(-1, 0, 0.6).normalized(), up, 1.4, 1.0, t2);
  return w;
}

inline camera::PinholeCamera test_camera(int width = 640, int height = 480) {
  camera::Intrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = 500.0 * width / 640.0;
  K.cx = (width - 1) / 2.0;
  K.cy = (height - 1) / 2.0;
  return camera::PinholeCamera(K);
}

/// Pixel of the epipole in image a: the projection of camera b's centre into camera a
/// (x_a^T F x_b = 0 convention does not matter: the epipole is where the other centre projects).
inline Eigen::Vector2d true_epipole(const camera::Intrinsics& K, const Eigen::Isometry3d& world_T_a,
                                    const Eigen::Isometry3d& world_T_b) {
  const Eigen::Vector3d c = world_T_a.inverse() * world_T_b.translation();
  return {K.fx * c.x() / c.z() + K.cx, K.fy * c.y() / c.z() + K.cy};
}

}  // namespace visnav::test
