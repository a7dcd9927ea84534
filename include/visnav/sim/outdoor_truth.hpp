#pragma once
// Ground truth of the outdoor scene for the stereo mapping system: the occupancy grid a perfect
// mapper would build, rasterised on a map's cells (mapping::compare_maps compares the two).
#include <Eigen/Geometry>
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

}  // namespace visnav::sim
