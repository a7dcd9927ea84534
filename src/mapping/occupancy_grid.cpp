#include "visnav/mapping/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::mapping {

void GridGeometry::validate() const {
  require(std::isfinite(resolution_m) && resolution_m > 0.0,
          "grid: resolution must be > 0, got {}", resolution_m);
  require(cols > 0 && rows > 0 && cols <= 20000 && rows <= 20000,
          "grid: size {}x{} cells out of range", cols, rows);
  require(origin.allFinite(), "grid: origin not finite");
}

bool GridGeometry::cell_of(const Eigen::Vector2d& p, int& r, int& c) const {
  const double fc = (p.x() - origin.x()) / resolution_m;
  const double fr = (p.y() - origin.y()) / resolution_m;
  if (!(fc >= 0.0 && fr >= 0.0 && fc < cols && fr < rows)) return false;
  c = static_cast<int>(fc);
  r = static_cast<int>(fr);
  return true;
}

int Grid::count(std::uint8_t state) const {
  int n = 0;
  for (int r = 0; r < cells.rows; ++r) {
    const std::uint8_t* p = cells.ptr<std::uint8_t>(r);
    for (int c = 0; c < cells.cols; ++c) n += p[c] == state;
  }
  return n;
}

void LocalGridOptions::validate() const {
  geometry.validate();
  require(obstacle_min_height_m > 0.0 && obstacle_max_height_m > obstacle_min_height_m,
          "local grid: need 0 < obstacle min height < max height");
  require(negative_obstacle_m > 0.0, "local grid: negative obstacle depth must be > 0");
  require(min_obstacle_points >= 1 && min_ground_points >= 1,
          "local grid: evidence thresholds must be >= 1");
  if (column_check) columns.validate();
}

void build_local_grid(const vision::PointCloud& cloud, const Eigen::Isometry3d& camera_T_ground,
                      const LocalGridOptions& o, LocalGrid& out) {
  o.validate();
  const GridGeometry& g = o.geometry;
  out.grid.geometry = g;
  out.camera_T_ground = camera_T_ground;
  out.obstacle_points.create(g.rows, g.cols, CV_32S);
  out.ground_points.create(g.rows, g.cols, CV_32S);
  out.obstacle_points.setTo(0);
  out.ground_points.setTo(0);
  out.grid.cells.create(g.rows, g.cols, CV_8U);
  out.grid.cells.setTo(kUnknown);

  const Eigen::Isometry3f ground_T_camera = camera_T_ground.inverse().cast<float>();
  const float lo = static_cast<float>(o.obstacle_min_height_m);
  const float hi = static_cast<float>(o.obstacle_max_height_m);
  const float neg = -static_cast<float>(o.negative_obstacle_m);
  const float inv_res = static_cast<float>(1.0 / g.resolution_m);
  const float ox = static_cast<float>(g.origin.x()), oy = static_cast<float>(g.origin.y());
  for (const auto& pc : cloud.points) {
    const Eigen::Vector3f p = ground_T_camera * pc;
    const float fc = (p.x() - ox) * inv_res, fr = (p.y() - oy) * inv_res;
    if (!(fc >= 0.0f && fr >= 0.0f && fc < g.cols && fr < g.rows)) continue;
    const int c = static_cast<int>(fc), r = static_cast<int>(fr);
    const float h = p.z();
    if (h > hi) continue;
    if (h >= lo || h <= neg)
      ++out.obstacle_points.at<int>(r, c);
    else
      ++out.ground_points.at<int>(r, c);
  }
  for (int r = 0; r < g.rows; ++r) {
    const int* ob = out.obstacle_points.ptr<int>(r);
    const int* gr = out.ground_points.ptr<int>(r);
    std::uint8_t* cell = out.grid.cells.ptr<std::uint8_t>(r);
    for (int c = 0; c < g.cols; ++c) {
      if (ob[c] >= o.min_obstacle_points)
        cell[c] = kOccupied;
      else if (gr[c] >= o.min_ground_points)
        cell[c] = kFree;
    }
  }
  out.removed_isolated = 0;
  if (o.remove_isolated) {
    cv::Mat& cells = out.grid.cells;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        if (cells.at<std::uint8_t>(r, c) != kOccupied) continue;
        if (out.obstacle_points.at<int>(r, c) >= o.isolated_max_points) continue;
        bool neighbour = false;
        for (int dr = -1; dr <= 1 && !neighbour; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if ((dr || dc) && rr >= 0 && cc >= 0 && rr < g.rows && cc < g.cols &&
                out.obstacle_points.at<int>(rr, cc) >= o.min_obstacle_points) {
              neighbour = true;
              break;
            }
          }
        if (!neighbour) {
          cells.at<std::uint8_t>(r, c) =
              out.ground_points.at<int>(r, c) >= o.min_ground_points ? kFree : kUnknown;
          ++out.removed_isolated;
        }
      }
  }
}

void build_local_grid(const cv::Mat& disparity, const vision::StereoGeometry& geometry,
                      const vision::PointCloudOptions& cloud_options,
                      const Eigen::Isometry3d& camera_T_ground, const LocalGridOptions& o,
                      LocalGrid& out, vision::PointCloud& cloud) {
  if (o.column_check) {
    ObstacleColumnOptions co = o.columns;
    co.min_height_m = o.obstacle_min_height_m;
    co.max_height_m = o.obstacle_max_height_m;
    reject_column_outliers(disparity, geometry, camera_T_ground, co, out.checked_disparity);
    vision::disparity_to_cloud(out.checked_disparity, geometry, cloud_options, cloud);
  } else {
    vision::disparity_to_cloud(disparity, geometry, cloud_options, cloud);
  }
  build_local_grid(cloud, camera_T_ground, o, out);
}

LocalGrid build_local_grid(const vision::PointCloud& cloud,
                           const Eigen::Isometry3d& camera_T_ground,
                           const LocalGridOptions& options) {
  LocalGrid g;
  build_local_grid(cloud, camera_T_ground, options, g);
  return g;
}

namespace {

double iou(const cv::Mat& est, const cv::Mat& truth, const cv::Mat& mask, std::uint8_t state) {
  require(est.type() == CV_8U && truth.type() == CV_8U && est.size() == truth.size() &&
              (mask.empty() || mask.size() == est.size()),
          "iou: grids must be CV_8U of the same size");
  int inter = 0, uni = 0;
  for (int r = 0; r < est.rows; ++r)
    for (int c = 0; c < est.cols; ++c) {
      if (!mask.empty() && mask.at<std::uint8_t>(r, c) == 0) continue;
      const bool a = est.at<std::uint8_t>(r, c) == state, b = truth.at<std::uint8_t>(r, c) == state;
      inter += a && b;
      uni += a || b;
    }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

}  // namespace

double occupied_iou(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& mask) {
  return iou(estimate, truth, mask, kOccupied);
}

double free_iou(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& mask) {
  return iou(estimate, truth, mask, kFree);
}

cv::Mat grid_picture(const Grid& grid, int scale) {
  require(scale >= 1 && scale <= 64, "grid picture: scale must be in 1..64");
  const cv::Mat& cells = grid.cells;
  cv::Mat pic(cells.cols, cells.rows, CV_8UC3);  // x up (rows), y left (cols)
  for (int r = 0; r < cells.rows; ++r)
    for (int c = 0; c < cells.cols; ++c) {
      const std::uint8_t s = cells.at<std::uint8_t>(r, c);
      const cv::Vec3b colour = s == kFree       ? cv::Vec3b(255, 255, 255)
                               : s == kOccupied ? cv::Vec3b(0, 0, 0)
                                                : cv::Vec3b(128, 128, 128);
      pic.at<cv::Vec3b>(cells.cols - 1 - c, cells.rows - 1 - r) = colour;
    }
  cv::Mat big;
  cv::resize(pic, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return big;
}

void LogOddsOptions::validate() const {
  geometry.validate();
  require(hit > 0.0 && miss < 0.0, "log-odds map: hit must be > 0 and miss < 0");
  require(clamp > 0.0 && occupied_threshold > 0.0 && free_threshold < 0.0,
          "log-odds map: clamp > 0, occupied threshold > 0 > free threshold");
}

LogOddsGrid::LogOddsGrid(const LogOddsOptions& options) : options_(options) {
  options_.validate();
  log_odds_ = cv::Mat::zeros(options_.geometry.rows, options_.geometry.cols, CV_32F);
}

namespace {

// Index of the world cell containing coordinate v (origin o, resolution res), clamped to
// [-1, n] before the cast: a pose far outside the map must not overflow the int.
int clamped_cell(double v, double o, double res, int n) {
  return static_cast<int>(std::clamp(std::floor((v - o) / res), -1.0, static_cast<double>(n)));
}

}  // namespace

cv::Rect LogOddsGrid::fuse(const Grid& local, const geometry::Pose2& world_T_local) {
  const GridGeometry& lg = local.geometry;
  const GridGeometry& wg = options_.geometry;
  lg.validate();
  require(local.cells.type() == CV_8U && local.cells.rows == lg.rows && local.cells.cols == lg.cols,
          "log-odds map: local grid cells are {}x{} (type {}), its geometry says {}x{} CV_8U",
          local.cells.rows, local.cells.cols, local.cells.type(), lg.rows, lg.cols);
  require(std::isfinite(world_T_local.x) && std::isfinite(world_T_local.y) &&
              std::isfinite(world_T_local.theta),
          "log-odds map: pose ({}, {}, {}) is not finite", world_T_local.x, world_T_local.y,
          world_T_local.theta);
  // Bounding box of the local grid in the world (eq. (4) applied to its corners).
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d corner =
        lg.origin + lg.resolution_m * Eigen::Vector2d((k & 1) ? lg.cols : 0, (k & 2) ? lg.rows : 0);
    const Eigen::Vector2d w = world_T_local * corner;
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  const double res = wg.resolution_m;
  const int c0 = std::max(0, clamped_cell(lo.x(), wg.origin.x(), res, wg.cols));
  const int c1 = std::min(wg.cols - 1, clamped_cell(hi.x(), wg.origin.x(), res, wg.cols));
  const int r0 = std::max(0, clamped_cell(lo.y(), wg.origin.y(), res, wg.rows));
  const int r1 = std::min(wg.rows - 1, clamped_cell(hi.y(), wg.origin.y(), res, wg.rows));
  const geometry::Pose2 local_T_world = world_T_local.inverse();
  const Eigen::Matrix2d R = local_T_world.rotation();
  const Eigen::Vector2d t = local_T_world.translation();
  const float hit = static_cast<float>(options_.hit), miss = static_cast<float>(options_.miss);
  const float clamp = static_cast<float>(options_.clamp);
  for (int r = r0; r <= r1; ++r) {
    float* L = log_odds_.ptr<float>(r);
    for (int c = c0; c <= c1; ++c) {
      const Eigen::Vector2d pl = R * wg.cell_centre(r, c) + t;
      int lr = 0, lc = 0;
      if (!lg.cell_of(pl, lr, lc)) continue;
      const std::uint8_t s = local.cells.at<std::uint8_t>(lr, lc);
      if (s == kUnknown) continue;
      L[c] = std::clamp(L[c] + (s == kOccupied ? hit : miss), -clamp, clamp);
    }
  }
  ++updates_;
  return r1 < r0 || c1 < c0 ? cv::Rect() : cv::Rect(c0, r0, c1 - c0 + 1, r1 - r0 + 1);
}

Grid LogOddsGrid::classify() const {
  Grid g;
  g.geometry = options_.geometry;
  g.cells.create(log_odds_.size(), CV_8U);
  const float occ = static_cast<float>(options_.occupied_threshold);
  const float fr = static_cast<float>(options_.free_threshold);
  for (int r = 0; r < log_odds_.rows; ++r) {
    const float* L = log_odds_.ptr<float>(r);
    std::uint8_t* s = g.cells.ptr<std::uint8_t>(r);
    for (int c = 0; c < log_odds_.cols; ++c)
      s[c] = L[c] > occ ? kOccupied : (L[c] < fr ? kFree : kUnknown);
  }
  return g;
}

geometry::Pose2 planar_pose(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.rotation().col(0);
  return {T.translation().x(), T.translation().y(), std::atan2(x.y(), x.x())};
}

}  // namespace visnav::mapping
