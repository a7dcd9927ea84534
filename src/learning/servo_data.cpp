#include "visnav/learning/servo_data.hpp"

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::learning {

Eigen::VectorXd servo_features(std::span<const Eigen::Vector2d> px) {
  require(px.size() == kServoPoints, "learned servo: {} image points, expected {}", px.size(),
          kServoPoints);
  Eigen::VectorXd f(kServoInputs);
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector2d* q = &px[static_cast<std::size_t>(4 * s)];  // TL, TR, BR, BL
    const double left = (q[0] - q[3]).norm(), right = (q[1] - q[2]).norm();
    const double edge[4] = {left, right, right, left};
    for (int k = 0; k < 4; ++k) {
      require(q[k].allFinite(), "learned servo: image point {} is not finite", 4 * s + k);
      f.segment<3>(3 * (4 * s + k)) << q[k].x(), q[k].y(), edge[k];
    }
  }
  return f;
}

Eigen::Vector3d servo_label(const geometry::Pose2& pose, const geometry::Pose2& goal) {
  const geometry::Pose2 d = pose.inverse() * goal;
  return {d.x, d.y, d.theta};
}

std::optional<std::vector<Eigen::Vector2d>> project_servo_points(const ServoGeometry& g,
                                                                 const geometry::Pose2& pose,
                                                                 double margin_px) {
  const Eigen::Isometry3d camera_T_world =
      (geometry::to_isometry(pose) * g.robot_T_camera).inverse();
  std::vector<Eigen::Vector2d> out;
  out.reserve(g.points.size());
  for (const auto& p : g.points) {
    const Eigen::Vector3d pc = camera_T_world * p;
    if (pc.z() < 0.05) return std::nullopt;
    const Eigen::Vector2d uv = g.camera.project(pc);
    if (!g.camera.in_image(uv, margin_px)) return std::nullopt;
    out.push_back(uv);
  }
  return out;
}

void ServoDataOptions::validate() const {
  require(
      std::isfinite(behind_min_m) && std::isfinite(behind_max_m) && behind_min_m <= behind_max_m,
      "learned servo data: need behind_min_m <= behind_max_m, got {} and {}", behind_min_m,
      behind_max_m);
  require(std::isfinite(lateral_m) && lateral_m >= 0 && lateral_m <= 100,
          "learned servo data: lateral_m must be in [0, 100], got {}", lateral_m);
  require(std::isfinite(heading_deg) && heading_deg >= 0 && heading_deg <= 90,
          "learned servo data: heading_deg must be in [0, 90], got {}", heading_deg);
  require(std::isfinite(pixel_noise) && pixel_noise >= 0 && pixel_noise <= 100,
          "learned servo data: pixel_noise must be in [0, 100], got {}", pixel_noise);
  require(std::isfinite(margin_px) && margin_px >= 0,
          "learned servo data: margin_px must be >= 0, got {}", margin_px);
  require(samples >= 10 && samples <= 10000000,
          "learned servo data: samples must be in [10, 1e7], got {}", samples);
}

namespace {

/// A posture in the ranges of `o` (goal frame): distance behind the goal drawn with density
/// falling linearly, so more samples near the goal, where the loop needs the network's
/// precision, still all of the range.
geometry::Pose2 draw_posture(const ServoGeometry& g, const ServoDataOptions& o, Rng& rng) {
  const double u = 1.0 - std::sqrt(rng.uniform());
  const geometry::Pose2 offset{-(o.behind_min_m + u * (o.behind_max_m - o.behind_min_m)),
                               rng.uniform(-o.lateral_m, o.lateral_m),
                               geometry::deg2rad(rng.uniform(-o.heading_deg, o.heading_deg))};
  return g.goal * offset;
}

/// The 8 points seen from `pose` with detection noise, or nullopt out of view.
std::optional<std::vector<Eigen::Vector2d>> noisy_view(const ServoGeometry& g,
                                                       const ServoDataOptions& o,
                                                       const geometry::Pose2& pose, Rng& rng) {
  auto px = project_servo_points(g, pose, o.margin_px);
  if (px)
    for (auto& p : *px)
      p += Eigen::Vector2d(rng.normal(0, o.pixel_noise), rng.normal(0, o.pixel_noise));
  return px;
}

/// Draws samples until `o.samples` are accepted; draw(i, rng) fills row i and returns false
/// for a rejected draw.
template <typename Draw>
ServoData draw_samples(const ServoGeometry& g, const ServoDataOptions& o,
                       const DataProgress& progress, Draw draw) {
  o.validate();
  require(g.points.size() == kServoPoints, "learned servo data: {} target points, expected {}",
          g.points.size(), kServoPoints);
  Rng rng(o.seed);
  ServoData d;
  d.X.resize(o.samples, kServoInputs);
  d.Y.resize(o.samples, kServoOutputs);
  const int report_every = std::max(1, o.samples / 100);
  const long max_draws = 50L * o.samples;
  long draws = 0;
  for (int i = 0; i < o.samples;) {
    require(++draws <= max_draws,
            "learned servo data: only {} of {} drawn postures see all {} points; widen the "
            "camera's view or narrow the ranges",
            i, draws, kServoPoints);
    if (!draw(d, i, rng)) {
      ++d.rejected;
      continue;
    }
    ++i;
    if (progress && (i % report_every == 0 || i == o.samples)) progress(i, o.samples);
  }
  return d;
}

}  // namespace

ServoData generate_servo_data(const ServoGeometry& g, const ServoDataOptions& o,
                              const DataProgress& progress) {
  return draw_samples(g, o, progress, [&](ServoData& d, int i, Rng& rng) {
    const geometry::Pose2 pose = draw_posture(g, o, rng);
    const auto px = noisy_view(g, o, pose, rng);
    if (!px) return false;
    d.X.row(i) = servo_features(*px).transpose();
    d.Y.row(i) = servo_label(pose, g.goal).transpose();
    d.poses.push_back(pose);
    return true;
  });
}

ServoData generate_feature_change_data(const ServoGeometry& g, const ServoDataOptions& o,
                                       const DataProgress& progress) {
  return draw_samples(g, o, progress, [&](ServoData& d, int i, Rng& rng) {
    const geometry::Pose2 pose = draw_posture(g, o, rng);
    geometry::Pose2 desired;
    if (rng.uniform() < 0.5) {
      desired = draw_posture(g, o, rng);
    } else {
      const double s = rng.uniform();  // a small motion, its size uniform down to zero
      desired = pose * geometry::Pose2{s * rng.uniform(-0.15, 0.15), s * rng.uniform(-0.05, 0.05),
                                       s * geometry::deg2rad(rng.uniform(-8.0, 8.0))};
    }
    const auto now = noisy_view(g, o, pose, rng);
    const auto then = noisy_view(g, o, desired, rng);
    if (!now || !then) return false;
    d.X.row(i) = (servo_features(*then) - servo_features(*now)).transpose();
    d.Y.row(i) = servo_label(pose, desired).transpose();
    d.poses.push_back(pose);
    return true;
  });
}

}  // namespace visnav::learning
