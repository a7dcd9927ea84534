#pragma once
// Occupancy grids of "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments"
// (section 3): the local map (the stereo point cloud projected onto the ground, cells free /
// occupied / unknown, isolated noise removed) and the global map into which local maps are fused
// by the odometry pose, eq. (4), here in log-odds form.
//
// Frames: a grid lies in a planar frame (x forward, y left, REP-103). The paper projects onto its
// XZ plane (X right, Z forward): paper (X, Z) = our (-y, x). Local grids live in the ground frame
// of mapping/ground_plane.hpp.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>

#include "visnav/geometry/pose2.hpp"
#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/obstacle_columns.hpp"
#include "visnav/vision/point_cloud.hpp"

namespace visnav::mapping {

inline constexpr std::uint8_t kUnknown = 0;
inline constexpr std::uint8_t kFree = 1;
inline constexpr std::uint8_t kOccupied = 2;

/// Cell (row r, col c) covers x in origin.x + [c, c + 1) res and y in origin.y + [r, r + 1) res.
struct GridGeometry {
  double resolution_m = 0.1;
  Eigen::Vector2d origin{0.0, -5.0};  ///< (x, y) of the corner of cell (0, 0)
  int cols = 100;                     ///< along x
  int rows = 100;                     ///< along y
  void validate() const;
  Eigen::Vector2d cell_centre(int r, int c) const {
    return origin + resolution_m * Eigen::Vector2d(c + 0.5, r + 0.5);
  }
  /// false if (x, y) is outside the grid.
  bool cell_of(const Eigen::Vector2d& p, int& r, int& c) const;
};

struct Grid {
  GridGeometry geometry;
  cv::Mat cells;  ///< CV_8U: kUnknown / kFree / kOccupied, rows x cols
  int count(std::uint8_t state) const;
};

struct LocalGridOptions {
  GridGeometry geometry{0.1, {0.0, -5.0}, 100, 100};  ///< 10 m forward, 5 m each side
  /// A point higher than this above the ground plane is obstacle evidence; below it (and above
  /// -negative_obstacle_m), ground evidence. Between obstacle_max_height_m and above: ignored
  /// (overhangs the robot passes under).
  double obstacle_min_height_m = 0.15;
  double obstacle_max_height_m = 2.0;
  double negative_obstacle_m = 0.3;  ///< points this far below the plane are obstacles (holes)
  int min_obstacle_points = 3;       ///< obstacle evidence needed to call a cell occupied
  int min_ground_points = 2;         ///< ground evidence needed to call a cell free
  /// Isolated-noise removal: an occupied cell without an occupied 8-neighbour and with fewer than
  /// isolated_max_points obstacle points is cleared (paper: "solitary points ... removed").
  bool remove_isolated = true;
  int isolated_max_points = 12;
  /// Built from a disparity image: obstacle pixels that disagree with their image column are
  /// removed first (mapping/obstacle_columns.hpp; its heights are taken from the ones above).
  bool column_check = true;
  ObstacleColumnOptions columns;
  void validate() const;
};

struct LocalGrid {
  Grid grid;
  cv::Mat obstacle_points;  ///< CV_32S evidence per cell
  cv::Mat ground_points;    ///< CV_32S
  Eigen::Isometry3d camera_T_ground = Eigen::Isometry3d::Identity();
  int removed_isolated = 0;
  cv::Mat checked_disparity;  ///< the disparity after the column check (built from a disparity)
};

/// Projects the cloud (camera frame) onto the ground plane given by camera_T_ground (see
/// GroundPlaneResult) and classifies cells. `out`'s buffers are reused across frames.
void build_local_grid(const vision::PointCloud& cloud, const Eigen::Isometry3d& camera_T_ground,
                      const LocalGridOptions& options, LocalGrid& out);
LocalGrid build_local_grid(const vision::PointCloud& cloud,
                           const Eigen::Isometry3d& camera_T_ground,
                           const LocalGridOptions& options = {});

/// The local grid of one disparity image (CV_32F): with options.column_check the obstacle pixels
/// that disagree with their column are removed, then the cloud is projected as above. `cloud`
/// receives the projected cloud (its buffer is reused across frames).
void build_local_grid(const cv::Mat& disparity, const vision::StereoGeometry& geometry,
                      const vision::PointCloudOptions& cloud_options,
                      const Eigen::Isometry3d& camera_T_ground, const LocalGridOptions& options,
                      LocalGrid& out, vision::PointCloud& cloud);

/// Intersection over union of the occupied cells of `estimate` and `truth` counted over the
/// cells where `mask` (CV_8U, nonzero = evaluate; empty = all) is set.
double occupied_iou(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& mask = cv::Mat());
/// Same for free cells.
double free_iou(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& mask = cv::Mat());

/// Picture of a grid, forward (+x) up and left (+y) left: free white, occupied black, unknown grey.
/// scale: pixels per cell.
cv::Mat grid_picture(const Grid& grid, int scale = 4);

struct LogOddsOptions {
  GridGeometry geometry{0.1, {-10.0, -30.0}, 800, 600};
  double hit = 0.85;    ///< log-odds added for an occupied local cell
  double miss = -0.4;   ///< log-odds added for a free local cell
  double clamp = 5.0;   ///< |log-odds| limit (keeps the map able to change)
  double occupied_threshold = 0.8;  ///< classify: log-odds above -> occupied
  double free_threshold = -0.8;     ///< below -> free
  void validate() const;
};

/// The global map: local grids fused by the robot's pose into a log-odds grid. State across
/// frames, hence a class.
class LogOddsGrid {
 public:
  explicit LogOddsGrid(const LogOddsOptions& options = {});

  /// Fuses a local grid whose frame sits at world_T_local on the ground (eq. (4):
  /// [X Z] = R(theta) [x z] + t, here in REP-103 axes). Each global cell whose centre falls in
  /// a known local cell gets that cell's evidence once (inverse mapping: no holes under rotation).
  /// Returns the window of global cells it may have changed (empty when the grid falls outside),
  /// what planning::update_costmap needs.
  cv::Rect fuse(const Grid& local, const geometry::Pose2& world_T_local);

  const cv::Mat& log_odds() const { return log_odds_; }  ///< CV_32F
  Grid classify() const;
  const LogOddsOptions& options() const { return options_; }
  int updates() const { return updates_; }

 private:
  LogOddsOptions options_;
  cv::Mat log_odds_;
  int updates_ = 0;
};

/// The planar pose (x, y, yaw) of a 3-D frame: translation x y and the heading of its x axis.
geometry::Pose2 planar_pose(const Eigen::Isometry3d& world_T_frame);

}  // namespace visnav::mapping
