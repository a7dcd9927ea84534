#pragma once
// The colour square of the IBVS target (vision/colour_target.hpp) as features of known height
// for the PBVS localisation (known_height.hpp, feature_ekf.hpp): its four corners, in the
// detector's order top-left, top-right, bottom-right, bottom-left.
//
// Heights: the poster is vertical, so its top corners are at centre + side/2 and its bottom
// ones at centre - side/2 above the floor whatever the camera's pitch; the pitch enters only
// through the ray of each pixel (point_at_known_height rotates it by robot_T_camera). What the
// pitch does change is which corner the detector calls top-left: the order holds while the
// camera's roll is within +-45 deg and the poster's image is upright, which a pitched camera on
// a level robot keeps. Each corner's depth comes from its height step to the camera, so the
// camera must not sit at the height of a row of corners (the least squares then has no depth).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "visnav/vision/observation.hpp"

namespace visnav::estimation {

/// Known heights of the corners TL, TR, BR, BL of a vertical square of side `side_m` whose
/// centre is `centre_height_m` above the floor. visnav::Error if the bottom would be below it.
std::vector<double> square_corner_heights(double centre_height_m, double side_m);

/// The corners of a colour-target observation as one pixel per feature: all four when the
/// square was found (valid, four points), else empty (no feature seen).
std::vector<std::optional<Eigen::Vector2d>> square_corner_pixels(
    const vision::Observation& observation);

}  // namespace visnav::estimation
