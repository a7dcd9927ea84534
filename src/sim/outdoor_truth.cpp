#include "visnav/sim/outdoor_truth.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::sim {

mapping::Grid outdoor_truth_grid(const OutdoorScene& scene, const mapping::GridGeometry& g,
                                 const Eigen::Isometry3d& world_T_grid,
                                 const std::vector<Eigen::Isometry3d>& views,
                                 const camera::Intrinsics& camera,
                                 const TruthGridOptions& options) {
  g.validate();
  require(options.max_range_m > options.min_range_m && options.min_range_m >= 0.0 &&
              std::isfinite(options.max_range_m),
          "truth grid: need 0 <= min range < max range < inf");
  require(world_T_grid.matrix().allFinite(), "truth grid: the grid pose is not finite");
  if (!views.empty()) camera.validate();
  const double margin = options.margin_m < 0.0 ? 0.5 * g.resolution_m : options.margin_m;
  mapping::Grid truth{g, cv::Mat(g.rows, g.cols, CV_8U, cv::Scalar(mapping::kUnknown))};
  std::vector<Eigen::Vector3d> ground(static_cast<std::size_t>(g.rows) * g.cols);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2d cc = g.cell_centre(r, c);
      Eigen::Vector3d w = world_T_grid * Eigen::Vector3d(cc.x(), cc.y(), 0.0);
      w.z() = scene.ground_height(w.x(), w.y());
      ground[static_cast<std::size_t>(r) * g.cols + c] = w;
      if (views.empty())
        truth.cells.at<std::uint8_t>(r, c) =
            scene.occupied(w.x(), w.y(), margin) ? mapping::kOccupied : mapping::kFree;
    }
  if (views.empty()) return truth;
  const Eigen::Isometry3d grid_T_world = world_T_grid.inverse();
  // Clamped before the casts: a range or pose far beyond the grid must not overflow the int.
  const int reach = static_cast<int>(std::min(std::ceil(options.max_range_m / g.resolution_m),
                                              static_cast<double>(g.rows + g.cols))) + 1;
  auto cell = [&](double v, double o, int n) {
    return static_cast<int>(
        std::clamp(std::floor((v - o) / g.resolution_m), -1.0 - reach, 1.0 + n + reach));
  };
  for (const Eigen::Isometry3d& world_T_camera : views) {
    require(world_T_camera.matrix().allFinite(), "truth grid: a camera pose is not finite");
    const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
    // Only the cells within range of the camera (in the grid's plane) can be seen.
    const Eigen::Vector3d p = grid_T_world * world_T_camera.translation();
    const int c0 = cell(p.x(), g.origin.x(), g.cols);
    const int r0 = cell(p.y(), g.origin.y(), g.rows);
    for (int r = std::max(0, r0 - reach); r < std::min(g.rows, r0 + reach + 1); ++r)
      for (int c = std::max(0, c0 - reach); c < std::min(g.cols, c0 + reach + 1); ++c) {
        std::uint8_t& cell = truth.cells.at<std::uint8_t>(r, c);
        if (cell != mapping::kUnknown) continue;
        const Eigen::Vector3d& w = ground[static_cast<std::size_t>(r) * g.cols + c];
        const Eigen::Vector3d q = camera_T_world * w;
        if (q.z() < options.min_range_m || q.norm() > options.max_range_m) continue;
        const double u = camera.fx * q.x() / q.z() + camera.cx;
        const double v = camera.fy * q.y() / q.z() + camera.cy;
        if (u < -0.5 || v < -0.5 || u > camera.width - 0.5 || v > camera.height - 0.5) continue;
        cell = scene.occupied(w.x(), w.y(), margin) ? mapping::kOccupied : mapping::kFree;
      }
  }
  return truth;
}

}  // namespace visnav::sim
