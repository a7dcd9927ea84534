#pragma once
// Obstacle pixels checked along image columns, after the Stixel World (Badino, Franke and
// Pfeiffer, "The Stixel World - A Compact Medium Level Representation of the 3D-World", DAGM
// 2009): an obstacle is a vertical surface, so the pixels of one image column that see it share
// one horizontal range from the camera. A pixel whose range is far from its column run's median
// is a mismatch (the radial streaks at obstacle edges, isolated errors) and is removed before the
// local grid counts it. Snapping every pixel to the run's median instead was measured too: it
// thins faces to one cell and lost more true cells than it removed false ones (docs,
// stereo-navigation.md "Maps").
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "visnav/vision/stereo.hpp"

namespace visnav::mapping {

struct ObstacleColumnOptions {
  double min_height_m = 0.15;  ///< above the ground plane: obstacle pixel (as the local grid's)
  double max_height_m = 2.0;   ///< above: ignored (overhangs), as the local grid's
  double max_step_px = 2.0;    ///< disparity step between neighbouring rows that ends a run
  int max_gap_rows = 2;        ///< rows without a disparity a run may bridge
  int min_run_rows = 6;        ///< shorter runs are removed whole (too short to judge)
  double max_range_error_m = 0.3;  ///< farther from the run's median range: removed
  void validate() const;
};

struct ObstacleColumnStats {
  int runs = 0;            ///< runs long enough to judge
  int removed_pixels = 0;  ///< pixels set to 0 (no disparity)
};

/// Returns a copy of `disparity` (CV_32F, 0 / NaN / negative = none) without the obstacle pixels
/// (by their height above the plane given by camera_T_ground, mapping/ground_plane.hpp) that
/// disagree with their column run. Ground pixels are unchanged. `out`'s buffer is reused
/// across frames; the second form returns a new image.
void reject_column_outliers(const cv::Mat& disparity, const vision::StereoGeometry& geometry,
                            const Eigen::Isometry3d& camera_T_ground,
                            const ObstacleColumnOptions& options, cv::Mat& out,
                            ObstacleColumnStats* stats = nullptr);
cv::Mat reject_column_outliers(const cv::Mat& disparity, const vision::StereoGeometry& geometry,
                               const Eigen::Isometry3d& camera_T_ground,
                               const ObstacleColumnOptions& options = {},
                               ObstacleColumnStats* stats = nullptr);

}  // namespace visnav::mapping
