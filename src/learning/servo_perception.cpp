#include "visnav/learning/servo_perception.hpp"

#include <fmt/format.h>

#include "visnav/control/ibvs.hpp"
#include "visnav/control/learned_controller.hpp"
#include "visnav/learning/goal_regressor.hpp"

namespace visnav::learning {

vision::ColourTargetOptions servo_square_options(int square, int min_area_px) {
  vision::ColourTargetOptions o;
  if (square == 1) o.ranges = {{cv::Scalar(100, 120, 60), cv::Scalar(130, 255, 255)}};
  o.min_area_px = min_area_px;
  return o;
}

std::vector<double> square_depths(const camera::Intrinsics& K,
                                  const std::vector<Eigen::Vector2d>& pixels, double side_m) {
  const camera::PinholeCamera cam(K);
  std::vector<double> depths;
  for (int k = 0; k < 2; ++k) {
    std::vector<Eigen::Vector2d> n;
    for (int i = 0; i < 4; ++i) n.push_back(cam.pixel_to_normalized(pixels[4 * k + i]));
    const auto z = control::depths_from_apparent_size(n, side_m);
    depths.insert(depths.end(), z.begin(), z.end());
  }
  return depths;
}

LearnedServoPerception::LearnedServoPerception(int min_area_px, camera::Intrinsics assumed,
                                               double side_m)
    : options_{servo_square_options(0, min_area_px), servo_square_options(1, min_area_px)},
      assumed_(assumed),
      side_m_(side_m) {}

std::optional<std::vector<Eigen::Vector2d>> LearnedServoPerception::detect(const cv::Mat& image,
                                                                           std::string& status) {
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 2; ++k) {
    const vision::ColourTargetResult r = vision::detect_colour_target(image, options_[k], buffers_);
    if (!r.found) {
      status = fmt::format("square {}: {}", k == 0 ? "A (red)" : "B (blue)", r.status);
      return std::nullopt;
    }
    pts.insert(pts.end(), r.corners.begin(), r.corners.end());
  }
  status = "ok";
  return pts;
}

vision::Observation LearnedServoPerception::process(const camera::Frame& frame) {
  vision::Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  const auto pts = detect(frame.image, obs.status);
  obs.diagnostics = {{"target_found", pts ? 1.0 : 0.0}};
  if (!pts) return obs;
  obs.valid = true;
  obs.points = *pts;
  obs.depths = square_depths(assumed_, *pts, side_m_);
  control::LearnedServoObservation m;
  m.pixels = *pts;
  if (!goal_.empty()) {
    const auto r = epipolar_rotation(assumed_, goal_, *pts);
    m.rotation_ok = r.has_value();
    m.rotation = r.value_or(0.0);
  }
  obs.diagnostics.push_back({"epipolar_rotation_deg", geometry::rad2deg(m.rotation)});
  obs.payload = std::move(m);
  return obs;
}

}  // namespace visnav::learning
