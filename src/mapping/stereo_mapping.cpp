#include "visnav/mapping/stereo_mapping.hpp"

#include <chrono>
#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/core/stage_clock.hpp"

namespace visnav::mapping {

namespace {

vision::VisualOdometryOptions odometry_options(const StereoMappingOptions& o) {
  vision::VisualOdometryOptions vo = o.odometry;
  vo.geometry = o.geometry;
  return vo;
}

/// Runs f and adds its wall time to ms.
template <typename F>
void timed(double& ms, F&& f) {
  const auto t0 = SteadyClock::now();
  f();
  ms += ms_since(t0);
}

}  // namespace

StereoMappingTimings& StereoMappingTimings::operator+=(const StereoMappingTimings& o) {
  odometry_ms += o.odometry_ms;
  disparity_ms += o.disparity_ms;
  cloud_ms += o.cloud_ms;
  ground_ms += o.ground_ms;
  local_grid_ms += o.local_grid_ms;
  fusion_ms += o.fusion_ms;
  return *this;
}

vision::DisparityOptions mapping_disparity_options() {
  vision::DisparityOptions o;
  o.subpixel = vision::Subpixel::kEquiangularSad;
  o.subpixel_window = 11;
  return o;
}

void StereoMappingOptions::validate() const {
  geometry.validate();
  disparity.validate();
  odometry_options(*this).validate();
  cloud.validate();
  ground.validate();
  local_grid.validate();
  fusion.validate();
  sharpness.validate();
  require(std::isfinite(mount_height_m) && mount_height_m > 0 && std::isfinite(mount_pitch_rad),
          "stereo mapping: the mount height must be > 0 and its pitch finite");
}

namespace {

// The XZ projection's plane: level ground mount_height_m below a camera pitched down by
// mount_pitch_rad (up in the optical frame is (0, -cos p, -sin p); n . p + d is the height).
GroundPlaneResult mounted_plane(const StereoMappingOptions& o) {
  GroundPlaneResult g;
  g.found = true;
  g.normal = Eigen::Vector3d(0.0, -std::cos(o.mount_pitch_rad), -std::sin(o.mount_pitch_rad));
  g.d = o.mount_height_m;
  g.camera_T_ground = ground_frame(g.normal, g.d);
  g.camera_height_m = g.d;
  return g;
}

}  // namespace

StereoMapper::StereoMapper(const StereoMappingOptions& options)
    : options_((options.validate(), options)),
      odometry_(odometry_options(options)),
      sharp_left_(options.sharpness),
      sharp_right_(options.sharpness),
      matcher_(options.disparity),
      map_(options.fusion),
      rng_(options.seed) {}

const StereoMappingStep& StereoMapper::step(const cv::Mat& left, const cv::Mat& right,
                                            double stamp, std::int64_t frame_index) {
  StereoMappingStep& s = step_;
  s = StereoMappingStep{};
  s.frame = steps_++;
  require(!left.empty() && left.size() == right.size() && left.type() == right.type(),
          "stereo mapping: the left and right images must be non-empty and alike ({}x{} vs {}x{})",
          left.cols, left.rows, right.cols, right.rows);
  if (options_.refuse_degraded) {
    // Both gates see every pair, so each keeps its own recent reference.
    const bool sharp_left = sharp_left_.accept(left), sharp_right = sharp_right_.accept(right);
    // The ratio furthest from 1 (in log), so one number says how degraded the pair looked.
    for (const vision::SharpnessGate* g : {&sharp_left_, &sharp_right_})
      if (g->reference() > 0.0) {
        const double r = g->last_sharpness() / g->reference();
        if (std::abs(std::log(r)) > std::abs(std::log(s.sharpness_ratio))) s.sharpness_ratio = r;
      }
    s.settling = sharp_left_.settling() || sharp_right_.settling();
    if (s.settling) return s;
    if ((s.degraded = !(sharp_left && sharp_right))) {
      ++degraded_frames_;
      return s;
    }
  }
  timed(s.ms.odometry_ms, [&] { s.odometry = odometry_.process(left, right, stamp); });
  // A stale pair shows the world as it was: mapped at the present pose it would smear the map.
  if ((s.stale = s.odometry.stale)) {
    ++stale_frames_;
    return s;
  }
  const bool first = frames_++ == 0;  // the first pair the odometry measured: no motion yet
  if (!first && !s.odometry.ok) ++odometry_failures_;
  timed(s.ms.disparity_ms, [&] {
    const vision::DisparityResult& d = matcher_.compute(left, right);
    disparity_ = d.disparity;
    s.disparity_density = d.density;
  });
  timed(s.ms.cloud_ms,
        [&] { vision::disparity_to_cloud(disparity_, options_.geometry, options_.cloud, cloud_); });
  s.points = static_cast<int>(cloud_.size());
  timed(s.ms.ground_ms, [&] {
    s.plane = options_.ground_projection == GroundProjection::kCameraXZ
                  ? mounted_plane(options_)
                  : fit_ground_plane(cloud_, options_.ground, rng_);
  });
  s.plane_found = s.plane.found;
  if (!world_T_odometry_ && s.plane_found)
    // world = the ground frame under this camera: world_T_camera = camera_T_ground^-1.
    world_T_odometry_ = s.plane.camera_T_ground.inverse() * odometry_.pose().inverse();
  if (!world_T_odometry_) return s;
  s.ok = true;
  s.world_T_camera = *world_T_odometry_ * odometry_.pose();
  trajectory_.push_back(s.world_T_camera);
  trajectory_frames_.push_back(frame_index >= 0 ? frame_index : s.frame);
  trajectory_covariances_.push_back(odometry_.pose_covariance());
  // A pair whose motion could not be measured (blurred, noisy) sits at a predicted pose and its
  // disparity is suspect too: it is not mapped. The first pair has no motion to measure.
  if (!s.plane_found || (!first && !s.odometry.ok)) return s;
  timed(s.ms.local_grid_ms, [&] {
    build_local_grid(disparity_, options_.geometry, options_.cloud, s.plane.camera_T_ground,
                     options_.local_grid, local_, grid_cloud_);
  });
  s.local_occupied = local_.grid.count(kOccupied);
  s.local_free = local_.grid.count(kFree);
  timed(s.ms.fusion_ms, [&] {
    map_.fuse(local_.grid, planar_pose(s.world_T_camera * s.plane.camera_T_ground));
  });
  s.fused = true;
  return s;
}

MapQuality compare_maps(const Grid& estimate, const Grid& truth, const cv::Mat& mask) {
  const GridGeometry& a = estimate.geometry;
  const GridGeometry& b = truth.geometry;
  require(a.rows == b.rows && a.cols == b.cols && a.resolution_m == b.resolution_m &&
              a.origin.isApprox(b.origin),
          "compare maps: the grids differ in geometry ({}x{} vs {}x{} cells)", a.rows, a.cols,
          b.rows, b.cols);
  require(estimate.cells.type() == CV_8U && truth.cells.type() == CV_8U &&
              estimate.cells.size() == truth.cells.size() &&
              (mask.empty() || (mask.size() == truth.cells.size() && mask.type() == CV_8U)),
          "compare maps: cells (and mask) must be CV_8U of the grid's size");
  MapQuality q;
  for (int r = 0; r < truth.cells.rows; ++r)
    for (int c = 0; c < truth.cells.cols; ++c) {
      if (!mask.empty() && mask.at<std::uint8_t>(r, c) == 0) continue;
      const std::uint8_t t = truth.cells.at<std::uint8_t>(r, c);
      const std::uint8_t e = estimate.cells.at<std::uint8_t>(r, c);
      require(t <= kOccupied && e <= kOccupied, "compare maps: cell state {} is not a state",
              std::max(t, e));
      ++q.confusion[t][e];
      ++q.cells;
    }
  auto iou = [&](int s) {
    int in_truth = 0, in_estimate = 0;
    for (int k = 0; k < 3; ++k) {
      in_truth += q.confusion[s][k];
      in_estimate += q.confusion[k][s];
    }
    const int both = q.confusion[s][s], either = in_truth + in_estimate - both;
    return either == 0 ? 1.0 : static_cast<double>(both) / either;
  };
  q.occupied_iou = iou(kOccupied);
  q.free_iou = iou(kFree);
  q.unknown_iou = iou(kUnknown);
  const int tp = q.confusion[kOccupied][kOccupied];
  int said = 0, real = 0;
  for (int k = 0; k < 3; ++k) {
    said += q.confusion[k][kOccupied];
    real += q.confusion[kOccupied][k];
  }
  q.occupied_precision = said == 0 ? 0.0 : static_cast<double>(tp) / said;
  q.occupied_recall = real == 0 ? 0.0 : static_cast<double>(tp) / real;
  return q;
}

DriftResult evaluate_drift(const std::vector<Eigen::Isometry3d>& estimate,
                           const std::vector<Eigen::Isometry3d>& truth) {
  require(estimate.size() == truth.size(), "drift: {} estimated but {} true poses",
          estimate.size(), truth.size());
  DriftResult d;
  d.frames = static_cast<int>(truth.size());
  if (truth.empty()) return d;
  const Eigen::Isometry3d est0_inv = estimate.front().inverse();
  const Eigen::Isometry3d tru0_inv = truth.front().inverse();
  // Heading of a relative pose in the first camera's optical frame: yaw of the optical axis
  // (z forward, x right) about the vertical.
  auto heading = [](const Eigen::Isometry3d& T) {
    const Eigen::Vector3d z = T.rotation().col(2);
    return std::atan2(z.x(), z.z());
  };
  for (std::size_t k = 0; k < truth.size(); ++k) {
    if (k > 0) d.path_length_m += (truth[k].translation() - truth[k - 1].translation()).norm();
    const Eigen::Isometry3d e = est0_inv * estimate[k], t = tru0_inv * truth[k];
    const double err = (e.translation() - t.translation()).norm();
    d.distance_m.push_back(d.path_length_m);
    d.error_m.push_back(err);
    d.max_error_m = std::max(d.max_error_m, err);
    if (k + 1 == truth.size()) {
      d.final_error_m = err;
      d.final_rotation_error_deg =
          Eigen::AngleAxisd(t.rotation().transpose() * e.rotation()).angle() * 180.0 / M_PI;
      d.final_heading_error_deg =
          std::abs(std::remainder(heading(e) - heading(t), 2.0 * M_PI)) * 180.0 / M_PI;
    }
  }
  d.drift_percent = d.path_length_m > 0.0 ? 100.0 * d.final_error_m / d.path_length_m : 0.0;
  return d;
}

double trajectory_nees_mean(const std::vector<Eigen::Isometry3d>& estimate,
                            const std::vector<vision::Matrix6d>& covariances,
                            const std::vector<Eigen::Isometry3d>& truth, int* frames) {
  require(estimate.size() == covariances.size() && estimate.size() == truth.size(),
          "trajectory NEES: {} poses, {} covariances, {} true poses", estimate.size(),
          covariances.size(), truth.size());
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 1; k < estimate.size(); ++k) {
    if (!(covariances[k].diagonal().minCoeff() > 0.0)) continue;
    sum += vision::planar_pose_nees(estimate.front().inverse() * estimate[k],
                                    truth.front().inverse() * truth[k], covariances[k]);
    ++n;
  }
  if (frames) *frames = n;
  return n > 0 ? sum / n : 0.0;
}

}  // namespace visnav::mapping
