#include "visnav/vision/fov_feature.hpp"

#include <Eigen/Dense>

#include "visnav/core/error.hpp"
#include "visnav/vision/fundamental.hpp"

namespace visnav::vision {

Eigen::Vector2d colour_target_centre(const ColourTargetResult& t) {
  // TL + s (BR - TL) = TR + u (BL - TR).
  const Eigen::Vector2d a = t.corners[0], b = t.corners[2], c = t.corners[1], d = t.corners[3];
  Eigen::Matrix2d A;
  A.col(0) = b - a;
  A.col(1) = c - d;
  const Eigen::Vector2d su = A.colPivHouseholderQr().solve(c - a);
  if (!su.allFinite()) return 0.25 * (a + b + c + d);
  return a + su.x() * (b - a);
}

OmegaMeasurement measure_omega(const Features& current, const Features& goal,
                               const FovFeatureOptions& o) {
  OmegaMeasurement m;
  const std::vector<Match> matches =
      match_descriptors(current.descriptors, goal.descriptors, o.matching);
  m.matches = static_cast<int>(matches.size());
  if (m.matches < std::max(o.min_inliers, 8)) return m;
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<float> scores;
  for (const Match& mt : matches) {
    const auto& p = current.keypoints[static_cast<std::size_t>(mt.index1)].pt;
    const auto& q = goal.keypoints[static_cast<std::size_t>(mt.index2)].pt;
    x1.emplace_back(p.x, p.y);
    x2.emplace_back(q.x, q.y);
    scores.push_back(mt.distance);
  }
  const RobustResult r = estimate_planar_fundamental(o.K, x1, x2, o.robust, scores);
  m.inliers = r.num_inliers;
  if (!r.ok || r.num_inliers < o.min_inliers) return m;
  // E = [t]x R_y(theta): turning the robot left rotates camera coordinates by +Omega about y.
  m.omega = planar_motion_from_fundamental(o.K, r.model).theta;
  return m;
}

FovFeaturePerception::FovFeaturePerception(FovFeatureOptions options, const cv::Mat& goal_image)
    : options_(std::move(options)), extractor_(options_.features) {
  const ColourTargetResult goal = detect_colour_target(goal_image, options_.target, buffers_);
  require(goal.found, "the colour square is not seen in the goal image ({})", goal.status);
  desired_ = colour_target_centre(goal);
  goal_features_ = extractor_.extract(goal_image);
}

Observation FovFeaturePerception::process(const camera::Frame& frame) {
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  const ColourTargetResult t = detect_colour_target(frame.image, options_.target, buffers_);
  obs.diagnostics.emplace_back("target_found", t.found ? 1.0 : 0.0);
  if (!t.found) {
    obs.status = t.status;
    return obs;
  }
  // Omega from the first frames that give it, then every omega_every_frames frames (SIFT is the
  // costly part: ~50 ms). A failed re-measurement keeps the last Omega (not fresh).
  FovFeatureObservation f;
  ++frames_since_omega_;
  const bool again = options_.omega_every_frames > 0 &&
                     frames_since_omega_ >= options_.omega_every_frames;
  if (!omega_.omega || again) {
    OmegaMeasurement m = measure_omega(extractor_.extract(frame.image), goal_features_, options_);
    if (m.omega || !omega_.omega) {
      omega_ = m;
      f.omega_fresh = m.omega.has_value();
    }
    frames_since_omega_ = 0;
  }
  f.pixel = colour_target_centre(t);
  f.omega = omega_.omega;
  f.omega_inliers = omega_.inliers;
  obs.valid = true;
  obs.status = "ok";
  obs.points = {f.pixel};
  if (f.omega) obs.diagnostics.emplace_back("omega_rad", *f.omega);
  obs.diagnostics.emplace_back("omega_inliers", f.omega_inliers);
  obs.diagnostics.emplace_back("omega_fresh", f.omega_fresh ? 1.0 : 0.0);
  obs.payload = f;
  return obs;
}

}  // namespace visnav::vision
