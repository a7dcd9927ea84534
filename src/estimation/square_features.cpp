#include "visnav/estimation/square_features.hpp"

#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::estimation {

std::vector<double> square_corner_heights(double centre_height_m, double side_m) {
  require(std::isfinite(centre_height_m) && std::isfinite(side_m) && side_m > 0.0 &&
              centre_height_m - side_m / 2 >= 0.0,
          "colour square: centre height {} m and side {} m put its bottom below the floor",
          centre_height_m, side_m);
  const double top = centre_height_m + side_m / 2, bottom = centre_height_m - side_m / 2;
  return {top, top, bottom, bottom};
}

std::vector<std::optional<Eigen::Vector2d>> square_corner_pixels(
    const vision::Observation& observation) {
  if (!observation.valid || observation.points.size() != 4) return {};
  return {observation.points.begin(), observation.points.end()};
}

}  // namespace visnav::estimation
