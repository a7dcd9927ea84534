#pragma once
// The renderer benchmark's room (issue 15's "206-triangle benchmark room") and its camera walk,
// shared by bench/render_bench.cpp and `visnav bench`'s renderer section.
#include <cmath>

#include "visnav/camera/pinhole.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::bench_render {

/// Room 10 m x 8 m with textured floor and walls, 8 boxes, 2 cylinders and 2 posters.
inline sim::World make_room() {
  sim::World w;
  const int grass = w.add_texture(sim::make_grass_texture(1, 256));
  const int brick = w.add_texture(sim::make_brick_texture(2, 256));
  const int feat = w.add_texture(sim::make_feature_texture(3, 512));
  w.add_floor({10, 8}, grass, 1.0);
  w.add_walls({-5, -4}, {5, 4}, 2.5, brick, 1.0);
  for (int k = 0; k < 8; ++k)
    w.add_box({-3.5 + k, (k % 2 ? 2.0 : -2.0), 0.3}, {0.5, 0.6, 0.6}, 0.3 * k, feat);
  w.add_cylinder({2.5, 0.5, 0}, 0.3, 1.2, 16, feat);
  w.add_cylinder({-2.5, -0.5, 0}, 0.3, 1.2, 16, feat);
  w.add_poster({4.95, 0.0, 1.0}, M_PI, 0.4, 0.05, {0, 0, 255});
  w.add_poster({-4.95, 1.0, 1.0}, 0.0, 0.4, 0.05, {255, 0, 0});
  return w;
}

/// Camera pose of frame k: a walk around the room, turning, so the view changes every frame.
inline Eigen::Isometry3d walk_pose(int k) {
  const double a = 0.05 * (k % 126);
  return geometry::make_isometry(
      geometry::rot_z(a) * geometry::rot_y(0.05) * geometry::body_R_optical(),
      {1.5 * std::cos(a), 1.0 * std::sin(a), 0.4});
}

/// The benchmark's camera: f = 0.8 width, centred principal point.
inline camera::Intrinsics room_intrinsics(int width, int height) {
  return {0.8 * width, 0.8 * width, (width - 1) / 2.0, (height - 1) / 2.0, width, height};
}

}  // namespace visnav::bench_render
