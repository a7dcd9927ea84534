#pragma once
// The stereo mapping system of "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (section 3) as one stateful object: for each rectified pair, stereo visual
// odometry (3.2), disparity (3.1), the point cloud by eq. (1), the ground plane, the local grid,
// and its fusion into the global map by the odometry pose (eq. (4)). The CLI (`visnav stereo
// --sequence`), the benches and the `stereo-mapping` pipeline all run this code.
//
// World frame: the ground frame (mapping/ground_plane.hpp) under the camera in the first frame
// whose ground plane was found; every later pose is that frame composed with the odometry.
// Also here: the comparison of a map with a ground-truth grid and of a trajectory with the true
// one (the truth itself comes from the simulator, sim/outdoor_truth.hpp).
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "visnav/core/rng.hpp"
#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/vision/image_quality.hpp"
#include "visnav/vision/point_cloud.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/visual_odometry.hpp"

namespace visnav::mapping {

/// Where the local map comes from: the cloud projected onto the ground plane fitted in each
/// frame (ours: the camera may pitch with the terrain) or onto the camera's XZ plane (section
/// 3.1: "by projecting point cloud model to XZ plane"), here levelled by the known mount, i.e.
/// the ground assumed flat under the robot at the mount's height and pitch.
enum class GroundProjection { kFittedPlane, kCameraXZ };

/// The mapper's disparity: OpenCV's SGBM with its fraction re-fitted on the images by SAD and
/// equiangular lines over an 11 px block (vision::Subpixel): SGBM's own fit pulls obstacle
/// faces towards whole disparities, i.e. a cell off at 6 m (docs/stereo-navigation.md "Maps").
vision::DisparityOptions mapping_disparity_options();

struct StereoMappingOptions {
  vision::StereoGeometry geometry;             ///< rectified rig; copied into odometry.geometry
  vision::DisparityOptions disparity = mapping_disparity_options();
  vision::VisualOdometryOptions odometry;      ///< its `geometry` is ignored (see above)
  vision::PointCloudOptions cloud;
  GroundPlaneOptions ground;
  LocalGridOptions local_grid;
  LogOddsOptions fusion;                       ///< the global map
  std::uint64_t seed = 1;                      ///< ground-plane RANSAC
  GroundProjection ground_projection = GroundProjection::kFittedPlane;
  double mount_height_m = 0.6;   ///< kCameraXZ: the camera's height above the ground
  double mount_pitch_rad = 0.0;  ///< kCameraXZ: its downward pitch
  /// A pair either of whose images is much blurrier or noisier than the last ones is refused
  /// (vision::SharpnessGate): neither odometry, map nor object search run on it.
  bool refuse_degraded = true;
  vision::SharpnessGateOptions sharpness;
  void validate() const;
};

/// Wall time of each stage of one step, milliseconds.
struct StereoMappingTimings {
  double odometry_ms = 0.0;
  double disparity_ms = 0.0;
  double cloud_ms = 0.0;
  double ground_ms = 0.0;
  double local_grid_ms = 0.0;
  double fusion_ms = 0.0;
  double total_ms() const {
    return odometry_ms + disparity_ms + cloud_ms + ground_ms + local_grid_ms + fusion_ms;
  }
  /// Accumulates (for means over a sequence).
  StereoMappingTimings& operator+=(const StereoMappingTimings& o);
};

/// What one pair did.
struct StereoMappingStep {
  std::int64_t frame = 0;  ///< 0, 1, ... in the order of step() calls (refused ones counted)
  /// Refused as stale (its stamp not newer than the last pair's), degraded (blurred or noisy,
  /// StereoMappingOptions::refuse_degraded) or settling: nothing else was done.
  bool stale = false;
  bool degraded = false;
  /// Held back because the sharpness gate has nothing to judge it against yet: the first pair,
  /// and any after it until two in a row agree (vision::SharpnessGate::settling).
  bool settling = false;
  bool refused() const { return stale || degraded || settling; }
  /// The blurrier (lower) or noisier (higher) of the pair's two sharpness ratios against the
  /// recent pairs (vision::SharpnessGate; 1 before there is a reference or with the gate off).
  double sharpness_ratio = 1.0;
  /// The world frame exists (a ground plane was found in this or an earlier frame) and
  /// world_T_camera is meaningful.
  bool ok = false;
  vision::VisualOdometryStep odometry;  ///< odometry.ok is false on the first frame and on failure
  bool plane_found = false;
  bool fused = false;  ///< the local grid went into the global map (not when the odometry failed)
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();  ///< left optical frame
  GroundPlaneResult plane;
  double disparity_density = 0.0;
  int points = 0;
  int local_occupied = 0;
  int local_free = 0;
  StereoMappingTimings ms;
};

class StereoMapper {
 public:
  explicit StereoMapper(const StereoMappingOptions& options);

  /// One rectified pair (grey or BGR 8-bit, same size). Buffers are reused across calls.
  /// `stamp` (capture time, s) and `frame_index` (the source's frame counter) come from the
  /// camera::Frame when there is one: the odometry then predicts over dropped frames and refuses
  /// a stale one (step.stale: nothing is mapped), and trajectory_frames() holds the source's
  /// indices (a dropped frame leaves a gap). Without them: per-frame prediction, step counts.
  const StereoMappingStep& step(const cv::Mat& left, const cv::Mat& right,
                                double stamp = std::numeric_limits<double>::quiet_NaN(),
                                std::int64_t frame_index = -1);

  const StereoMappingStep& last() const { return step_; }
  const LogOddsGrid& map() const { return map_; }
  Grid classified_map() const { return map_.classify(); }
  /// world_T_camera of every step since the world frame exists, and the frame of each (the
  /// source's index when step() was given one, else the step count).
  const std::vector<Eigen::Isometry3d>& trajectory() const { return trajectory_; }
  const std::vector<std::int64_t>& trajectory_frames() const { return trajectory_frames_; }
  /// The odometry's accumulated pose covariance at each trajectory pose (6x6, translation and
  /// rotation perturbations on the right, since the odometry's first frame).
  const std::vector<vision::Matrix6d>& trajectory_covariances() const {
    return trajectory_covariances_;
  }
  /// Steps after the first whose odometry failed (the pose kept a constant-velocity guess).
  int odometry_failures() const { return odometry_failures_; }
  /// Pairs refused as stale / as degraded (blurred or noisy).
  int stale_frames() const { return stale_frames_; }
  int degraded_frames() const { return degraded_frames_; }
  const StereoMappingOptions& options() const { return options_; }
  /// The disparity and cloud of the last step (views into reused buffers).
  const cv::Mat& disparity() const { return disparity_; }
  const vision::PointCloud& cloud() const { return cloud_; }
  /// The last step's local grid (valid when the step's `fused`).
  const LocalGrid& local_grid() const { return local_; }

 private:
  StereoMappingOptions options_;
  vision::StereoVisualOdometry odometry_;
  vision::SharpnessGate sharp_left_, sharp_right_;
  vision::StereoMatcher matcher_;
  cv::Mat disparity_;  // header on the matcher's buffer
  vision::PointCloud cloud_;
  LocalGrid local_;
  vision::PointCloud grid_cloud_;  // the local grid's cloud (column-checked)
  LogOddsGrid map_;
  Rng rng_;
  std::optional<Eigen::Isometry3d> world_T_odometry_;  ///< odometry origin in the world
  std::vector<Eigen::Isometry3d> trajectory_;
  std::vector<std::int64_t> trajectory_frames_;
  std::vector<vision::Matrix6d> trajectory_covariances_;
  int odometry_failures_ = 0;
  int stale_frames_ = 0, degraded_frames_ = 0;
  std::int64_t steps_ = 0;   ///< step() calls
  std::int64_t frames_ = 0;  ///< pairs the odometry processed (not refused)
  StereoMappingStep step_;
};

/// A map against a ground-truth grid of the same geometry, over the cells where mask (CV_8U,
/// nonzero = evaluate; empty = all) is set. IoU of a state: cells in that state in both / in
/// either (1 when neither has any). Occupied precision: of the cells the map calls occupied, the
/// fraction truly occupied; recall: of the truly occupied cells, the fraction the map calls
/// occupied (0 when there is nothing to divide).
struct MapQuality {
  double occupied_iou = 0.0;
  double free_iou = 0.0;
  double unknown_iou = 0.0;
  double occupied_precision = 0.0;
  double occupied_recall = 0.0;
  int cells = 0;  ///< cells evaluated
  /// confusion[truth][estimate], states kUnknown / kFree / kOccupied.
  int confusion[3][3] = {};
};

MapQuality compare_maps(const Grid& estimate, const Grid& truth, const cv::Mat& mask = cv::Mat());

/// An estimated trajectory against the true one, both as world_T_camera of the same frames
/// (their world frames may differ: each is taken relative to its own first pose).
struct DriftResult {
  int frames = 0;
  double path_length_m = 0.0;   ///< true distance travelled
  double final_error_m = 0.0;   ///< translation error of the last pose
  double drift_percent = 0.0;   ///< 100 final_error / path_length
  double final_rotation_error_deg = 0.0;  ///< angle of the last relative rotation error
  /// Heading (yaw about the first camera's vertical, -y optical) error of the last pose.
  double final_heading_error_deg = 0.0;
  double max_error_m = 0.0;
  std::vector<double> distance_m;  ///< true distance travelled up to each frame
  std::vector<double> error_m;     ///< translation error of each frame
};

DriftResult evaluate_drift(const std::vector<Eigen::Isometry3d>& estimate,
                           const std::vector<Eigen::Isometry3d>& truth);

/// Mean NEES (vision::planar_pose_nees, 3 dof; 3 when consistent) of the trajectory relative to
/// its first pose against the true one, with the covariances of
/// StereoMapper::trajectory_covariances (poses whose covariance is still zero are skipped).
/// *frames: how many poses were averaged.
double trajectory_nees_mean(const std::vector<Eigen::Isometry3d>& estimate,
                            const std::vector<vision::Matrix6d>& covariances,
                            const std::vector<Eigen::Isometry3d>& truth, int* frames = nullptr);

}  // namespace visnav::mapping
