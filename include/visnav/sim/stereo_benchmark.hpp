#pragma once
// The stereo benchmarks' rendered pairs with exact truth, shared by the tests and `visnav bench`
// (one scene, one scoring, so the two report the same figures): the local-grid scene of
// "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments" (section 3.1: the
// local map from one pair), i.e. two boxes, a cylinder and the ball before a camera 0.6 m high
// pitched down 0.15 rad on flat or sloped ground, rendered at 640x480 (f = 400 px, b = 0.12 m,
// pixel noise 1 grey level), and a local grid scored against the true occupancy.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "visnav/camera/pinhole.hpp"
#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/vision/point_cloud.hpp"
#include "visnav/vision/stereo.hpp"

namespace visnav::sim {

/// The local-grid scene: ground rising by `slope` m per m along x, three obstacles 4-8 m ahead
/// and the ball, no random obstacles.
OutdoorSceneOptions local_grid_scene_options(double slope);

struct RenderedStereoPair {
  cv::Mat left, right;  ///< BGR, rectified
  cv::Mat depth;        ///< left optical depth (+inf where nothing is hit)
  Eigen::Isometry3d world_T_left = Eigen::Isometry3d::Identity();
  camera::Intrinsics intrinsics;
  vision::StereoGeometry geometry;
  cv::Mat true_disparity() const { return vision::disparity_from_depth(depth, geometry); }
};

/// The benchmark pair of `scene` seen from world_T_left (640x480, f = 400 px, b = 0.12 m,
/// noise 1 grey level, fixed noise seed).
RenderedStereoPair render_benchmark_pair(const OutdoorScene& scene,
                                         const Eigen::Isometry3d& world_T_left);
/// The local-grid benchmark's view: from (0, 0) facing +x, 0.6 m high, pitched down 0.15 rad.
RenderedStereoPair render_local_grid_pair(const OutdoorScene& scene);

/// The true occupancy on a local grid's cells (footprints grown by half a cell) and the cells
/// that count: those the true depth map sees (a cell hidden behind an obstacle is not scored).
struct LocalGridTruth {
  mapping::GridGeometry geometry;
  cv::Mat occupancy;  ///< CV_8U kFree / kOccupied
  cv::Mat seen;       ///< CV_8U, 255 = scored
};
LocalGridTruth local_grid_truth(const OutdoorScene& scene, const RenderedStereoPair& pair,
                                const Eigen::Isometry3d& camera_T_ground,
                                const mapping::GridGeometry& geometry);

/// The occupied cells of a grid against the truth, over the seen cells. A false occupied cell
/// is "next to" the truth when a true occupied cell is among its 8 neighbours (a face placed a
/// cell off), otherwise a stray.
struct OccupiedScore {
  int true_positive = 0, false_positive = 0, false_positive_next_to = 0, false_negative = 0;
  double iou = 0.0;
  double free_iou = 0.0;
};
OccupiedScore score_local_grid(const cv::Mat& cells, const LocalGridTruth& truth);

/// One run of the local-grid benchmark: the mapper's chain (disparity, cloud, ground plane fitted
/// by RANSAC, local grid) on the scene's pair, scored; and the same grid from the true disparity
/// (same plane and thresholds: the ceiling the disparity error leaves).
struct LocalGridBenchmark {
  bool plane_found = false;
  mapping::GroundPlaneResult plane;
  double plane_height_error_m = 0.0;  ///< camera height above the ground under it
  double plane_tilt_error_rad = 0.0;  ///< angle between the fitted and the true normal
  OccupiedScore estimate;
  OccupiedScore true_disparity;
  int occupied_cells = 0, free_cells = 0, removed_isolated = 0;
};
/// Defaults: the stereo mapper's (mapping::StereoMappingOptions).
LocalGridBenchmark run_local_grid_benchmark(
    double slope, const vision::DisparityOptions& disparity = mapping::mapping_disparity_options(),
    const mapping::LocalGridOptions& grid = mapping::StereoMappingOptions{}.local_grid);

}  // namespace visnav::sim
