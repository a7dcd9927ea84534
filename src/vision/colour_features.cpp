#include "visnav/vision/colour_features.hpp"

#include <fmt/format.h>

#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::vision {

std::optional<Eigen::Vector2d> diagonal_intersection(const std::array<Eigen::Vector2d, 4>& c) {
  // c0 + s (c2 - c0) = c1 + r (c3 - c1).
  const Eigen::Vector2d d0 = c[2] - c[0], d1 = c[3] - c[1];
  const double det = d0.x() * (-d1.y()) - d0.y() * (-d1.x());
  if (std::abs(det) < 1e-12) return std::nullopt;
  const Eigen::Vector2d b = c[1] - c[0];
  const double s = (b.x() * (-d1.y()) - b.y() * (-d1.x())) / det;
  return c[0] + s * d0;
}

ColourFeaturesPerception::ColourFeaturesPerception(std::vector<ColourTargetOptions> features,
                                                   int min_features)
    : features_(std::move(features)), min_features_(min_features) {
  require(!features_.empty(), "colour features: no features");
  require(min_features_ >= 1 && min_features_ <= static_cast<int>(features_.size()),
          "colour features: min_features {} must be in 1..{}", min_features_, features_.size());
  for (const auto& f : features_) f.validate();
}

ColourFeatures ColourFeaturesPerception::detect(const cv::Mat& bgr) {
  ColourFeatures out;
  for (const auto& f : features_) {
    const ColourTargetResult r = detect_colour_target(bgr, f, buffers_);
    out.pixels.push_back(r.found ? diagonal_intersection(r.corners) : std::nullopt);
    out.status.push_back(r.status);
    out.found += out.pixels.back().has_value();
  }
  return out;
}

Observation ColourFeaturesPerception::process(const camera::Frame& frame) {
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  ColourFeatures features = detect(frame.image);
  for (const auto& p : features.pixels)
    if (p) obs.points.push_back(*p);
  obs.valid = features.found >= min_features_;
  obs.status = obs.valid ? "ok" : "target lost: too few features";
  obs.diagnostics = {{"features_found", static_cast<double>(features.found)}};
  for (std::size_t i = 0; i < features.pixels.size(); ++i)  // the image trajectories' plots
    if (features.pixels[i]) {
      obs.diagnostics.emplace_back(fmt::format("feature{}_u", i), features.pixels[i]->x());
      obs.diagnostics.emplace_back(fmt::format("feature{}_v", i), features.pixels[i]->y());
    }
  obs.payload = std::move(features);
  return obs;
}

}  // namespace visnav::vision
