#pragma once
// Ground truth of the outdoor scene for the stereo mapping system: the occupancy grid a perfect
// mapper would build, rasterised on a map's cells (mapping::compare_maps compares the two).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/sim/outdoor_scene.hpp"

namespace visnav::sim {

struct TruthGridOptions {
  /// Obstacle footprints are grown by this much (< 0: half a cell), so that a cell an obstacle
  /// only partly covers counts as occupied.
  double margin_m = -1.0;
  /// Cells count as observed when their ground point projects into one of the views' images
  /// within this range (occlusion is not modelled: cells hidden behind obstacles count as seen).
  double max_range_m = 10.0;
  double min_range_m = 0.2;
};

/// The truth on `geometry`'s cells, the grid lying at world_T_grid (its z = 0 plane mapped into
/// the scene's world; the cell centre is dropped onto the scene's ground). A cell is occupied if
/// an obstacle footprint covers its centre, free otherwise; with views (world_T_camera of the
/// left optical frame, seen through `camera`), cells no view sees are unknown.
mapping::Grid outdoor_truth_grid(const OutdoorScene& scene, const mapping::GridGeometry& geometry,
                                 const Eigen::Isometry3d& world_T_grid,
                                 const std::vector<Eigen::Isometry3d>& views = {},
                                 const camera::Intrinsics& camera = {},
                                 const TruthGridOptions& options = {});

/// The ground the views' true depth sees, occlusion included: what a perfect stereo mapper could
/// put on its map. Every pixel with a finite depth is back-projected; it counts if it lies in the
/// view's local grid footprint (`local`: the mapper's grid in the ground frame under the camera,
/// x along the optical axis's horizontal direction, y to its left; the same range limit as the
/// mapper's) and marks, dropped vertically, its cell of a fine raster over the scene's ground
/// extent. The local grid's truth (sim/stereo_benchmark.hpp) is the same rule for one view.
class SeenGround {
 public:
  explicit SeenGround(const OutdoorScene& scene, double resolution_m = 0.025);
  /// depth: CV_32F optical z of the left view (+inf where nothing is hit), as
  /// SimulatedStereoCamera renders it; every `stride`-th pixel in each direction.
  void add(const cv::Mat& depth, const camera::Intrinsics& camera,
           const Eigen::Isometry3d& world_T_camera, const mapping::GridGeometry& local,
           int stride = 1);
  int views() const { return views_; }
  /// The centres (world x y) of the raster cells some view saw, and the scene (for heights).
  std::vector<Eigen::Vector2d> seen_points() const;

 private:
  Eigen::Vector2d min_xy_;
  double resolution_m_;
  cv::Mat seen_;  ///< CV_8U, row = y, col = x
  int views_ = 0;
};

/// The truth of outdoor_truth_grid (footprints grown by `margin_m`, < 0: half a cell) on the
/// cells that contain a point `seen` saw; every other cell unknown. Compared on its known cells
/// only, a map is judged on what its cameras could see: the backs and insides of obstacles and
/// the ground behind them are left out.
mapping::Grid seen_truth_grid(const OutdoorScene& scene, const mapping::GridGeometry& geometry,
                              const Eigen::Isometry3d& world_T_grid, const SeenGround& seen,
                              double margin_m = -1.0);

}  // namespace visnav::sim
