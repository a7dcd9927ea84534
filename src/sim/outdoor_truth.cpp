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

SeenGround::SeenGround(const OutdoorScene& scene, double resolution_m)
    : min_xy_(scene.options.min_xy), resolution_m_(resolution_m) {
  const Eigen::Vector2d extent = scene.options.max_xy - scene.options.min_xy;
  require(std::isfinite(resolution_m) && resolution_m > 0.0 && extent.minCoeff() > 0.0,
          "seen ground: need a positive resolution and a non-empty ground extent");
  const double cols = std::ceil(extent.x() / resolution_m), rows = std::ceil(extent.y() / resolution_m);
  require(rows * cols <= 4e8, "seen ground: {} x {} cells at {} m is too fine a raster", cols, rows,
          resolution_m);
  seen_ = cv::Mat::zeros(static_cast<int>(rows), static_cast<int>(cols), CV_8U);
}

void SeenGround::add(const cv::Mat& depth, const camera::Intrinsics& K,
                     const Eigen::Isometry3d& world_T_camera, const mapping::GridGeometry& local,
                     int stride) {
  require(depth.type() == CV_32F && depth.cols == K.width && depth.rows == K.height,
          "seen ground: the depth ({}x{}) is not a CV_32F image of the camera's {}x{}",
          depth.cols, depth.rows, K.width, K.height);
  require(world_T_camera.matrix().allFinite(), "seen ground: the camera pose is not finite");
  require(stride >= 1, "seen ground: stride must be >= 1, got {}", stride);
  local.validate();
  // The local grid's frame: on the ground under the camera, x along the optical axis's
  // horizontal direction.
  const Eigen::Vector3d axis = world_T_camera.rotation().col(2);
  const Eigen::Vector2d forward = Eigen::Vector2d(axis.x(), axis.y()).normalized();
  const Eigen::Vector2d left(-forward.y(), forward.x());
  const Eigen::Vector2d foot = world_T_camera.translation().head<2>();
  for (int v = 0; v < depth.rows; v += stride) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; u += stride) {
      const double z = row[u];
      if (!std::isfinite(z) || z <= 0.0) continue;
      const Eigen::Vector3d q((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
      const Eigen::Vector2d w = (world_T_camera * q).head<2>();
      const Eigen::Vector2d d = w - foot;
      int r = 0, c = 0;
      if (!local.cell_of({d.dot(forward), d.dot(left)}, r, c)) continue;
      const double x = std::floor((w.x() - min_xy_.x()) / resolution_m_);
      const double y = std::floor((w.y() - min_xy_.y()) / resolution_m_);
      if (x < 0 || y < 0 || x >= seen_.cols || y >= seen_.rows) continue;
      seen_.at<std::uint8_t>(static_cast<int>(y), static_cast<int>(x)) = 1;
    }
  }
  ++views_;
}

std::vector<Eigen::Vector2d> SeenGround::seen_points() const {
  std::vector<Eigen::Vector2d> out;
  for (int r = 0; r < seen_.rows; ++r) {
    const std::uint8_t* row = seen_.ptr<std::uint8_t>(r);
    for (int c = 0; c < seen_.cols; ++c)
      if (row[c]) out.push_back(min_xy_ + resolution_m_ * Eigen::Vector2d(c + 0.5, r + 0.5));
  }
  return out;
}

mapping::Grid seen_truth_grid(const OutdoorScene& scene, const mapping::GridGeometry& g,
                              const Eigen::Isometry3d& world_T_grid, const SeenGround& seen,
                              double margin_m) {
  TruthGridOptions o;
  o.margin_m = margin_m;
  mapping::Grid truth = outdoor_truth_grid(scene, g, world_T_grid, {}, {}, o);
  cv::Mat known = cv::Mat::zeros(g.rows, g.cols, CV_8U);
  const Eigen::Isometry3d grid_T_world = world_T_grid.inverse();
  for (const Eigen::Vector2d& p : seen.seen_points()) {
    const Eigen::Vector3d q = grid_T_world * Eigen::Vector3d(p.x(), p.y(), scene.ground_height(p.x(), p.y()));
    int r = 0, c = 0;
    if (g.cell_of(q.head<2>(), r, c)) known.at<std::uint8_t>(r, c) = 1;
  }
  truth.cells.setTo(mapping::kUnknown, known == 0);
  return truth;
}

}  // namespace visnav::sim
