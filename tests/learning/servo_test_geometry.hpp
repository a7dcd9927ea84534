#pragma once
// The learning tests' servo geometry: two squares of side 0.2 m facing -x, A (red) at x = 3.0,
// y = +0.15, B (blue) nearer at x = 2.8, y = -0.15; a 320x240 camera (f = 300 px) 0.3 m up.
#include "visnav/geometry/se3.hpp"
#include "visnav/learning/servo_data.hpp"

namespace visnav::learning {

inline ServoGeometry test_geometry() {
  ServoGeometry g;
  g.camera = camera::PinholeCamera(camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240});
  g.robot_T_camera =
      geometry::make_isometry(geometry::body_R_optical(), Eigen::Vector3d(0.1, 0.0, 0.3));
  g.goal = {1.8, 0.0, 0.0};
  for (const auto& [x, yc] : {std::pair{3.0, 0.15}, std::pair{2.8, -0.15}}) {
    // Seen from -x: TL is at +y (the robot's left), top at z = 0.4.
    g.points.push_back({x, yc + 0.1, 0.4});
    g.points.push_back({x, yc - 0.1, 0.4});
    g.points.push_back({x, yc - 0.1, 0.2});
    g.points.push_back({x, yc + 0.1, 0.2});
  }
  return g;
}

}  // namespace visnav::learning
