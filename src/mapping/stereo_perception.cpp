#include "visnav/mapping/stereo_perception.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace visnav::mapping {

std::vector<std::pair<std::string, double>> stereo_mapping_diagnostics(const StereoMappingStep& s) {
  return {{"disparity_density", s.disparity_density},
          {"vo_inliers", static_cast<double>(s.odometry.inliers)},
          {"vo_ok", s.odometry.ok ? 1.0 : 0.0},
          {"degraded", s.degraded ? 1.0 : 0.0},
          {"sharpness_ratio", s.sharpness_ratio},
          {"plane_found", s.plane_found ? 1.0 : 0.0},
          {"camera_height_m", s.plane.camera_height_m},
          {"local_occupied", static_cast<double>(s.local_occupied)},
          {"odometry_ms", s.ms.odometry_ms},
          {"disparity_ms", s.ms.disparity_ms},
          {"cloud_ms", s.ms.cloud_ms},
          {"ground_ms", s.ms.ground_ms},
          {"local_grid_ms", s.ms.local_grid_ms},
          {"fusion_ms", s.ms.fusion_ms}};
}

namespace {

/// An invalid observation of `frame` (its stamp and index); its status says so when the frame
/// has no right image, which `system` needs.
vision::Observation frame_observation(const camera::Frame& frame, const char* system) {
  vision::Observation o;
  o.stamp = frame.stamp;
  o.frame_index = frame.index;
  if (frame.right.empty())
    o.status = fmt::format("no right image ({} needs a stereo source)", system);
  return o;
}

/// Why the mapper refused the pair outright, or nullptr if it took it.
const char* refusal(const StereoMappingStep& s) {
  return s.stale       ? "stale frame"
         : s.degraded ? "degraded frame (blurred or noisy)"
         : s.settling ? "first frames (their sharpness not judged yet)"
                      : nullptr;
}

}  // namespace

vision::Observation StereoMappingPerception::process(const camera::Frame& frame) {
  vision::Observation o = frame_observation(frame, "stereo-mapping");
  if (frame.right.empty()) return o;
  const StereoMappingStep& s = mapper_.step(frame.image, frame.right, frame.stamp, frame.index);
  o.valid = s.ok;
  const char* refused = refusal(s);
  o.status = refused         ? refused
             : !s.ok          ? "no ground plane yet"
             : !s.odometry.ok ? "odometry lost"
                              : "ok";
  o.payload = s;
  o.diagnostics = stereo_mapping_diagnostics(s);
  return o;
}

vision::Observation StereoExplorationPerception::process(const camera::Frame& frame) {
  vision::Observation o = frame_observation(frame, "stereo-exploration");
  if (frame.right.empty()) return o;
  ExplorationStep step;
  step.mapping = mapper_.step(frame.image, frame.right, frame.stamp, frame.index);
  if (const char* refused = refusal(step.mapping)) {
    o.status = refused;
    o.diagnostics = stereo_mapping_diagnostics(step.mapping);
    return o;
  }
  step.object = vision::locate_object(frame.image, frame.right, model_, mapper_.options().geometry,
                                      detection_);
  // Kept for the report (the run ends on the frame that finds the ball); drawn only there.
  frame.image.copyTo(left_);
  object_ = step.object;
  mapper_.disparity().copyTo(disparity_);
  o.valid = step.mapping.ok;
  o.status = !step.mapping.ok ? "no ground plane yet" : step.object.found ? "object seen" : "ok";
  o.diagnostics = stereo_mapping_diagnostics(step.mapping);
  o.diagnostics.emplace_back("object_seen", step.object.found ? 1.0 : 0.0);
  // The left image's object blob: its mean back-projection (the paper's Fig. 12-B), 0 if none.
  o.diagnostics.emplace_back("object_probability", step.object.left.probability);
  // Why a blob seen on the left was not confirmed: none on the right, or a pair whose areas
  // differ (smaller / larger; below min_area_ratio: partly hidden in one view).
  const double larger = std::max(step.object.left.area_px, step.object.right.area_px);
  o.diagnostics.emplace_back("object_in_right", step.object.right.found ? 1.0 : 0.0);
  // The confirmed object's disparity and range (0 if none): a far ball is a few pixels.
  o.diagnostics.emplace_back("object_disparity_px", step.object.found ? step.object.disparity_px : 0.0);
  o.diagnostics.emplace_back("object_range_m",
                             step.object.found ? step.object.position_camera.norm() : 0.0);
  o.diagnostics.emplace_back("object_size_ratio", step.object.size_ratio);
  o.diagnostics.emplace_back(
      "object_area_ratio",
      larger > 0 ? std::min(step.object.left.area_px, step.object.right.area_px) / larger : 0.0);
  o.payload = std::move(step);
  return o;
}

}  // namespace visnav::mapping
