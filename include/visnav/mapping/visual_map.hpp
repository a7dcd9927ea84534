#pragma once
// The hybrid visual map of "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS
// Towards IBVS" (section 1.3.4, Fig. 1.2): nodes are key images with their SIFT features, the
// robot's metric pose where each was taken and the 3-D positions of the features seen from
// there (the metric map); edges join nodes whose feature sets overlap (the topological map).
// Built by an exploration run (VisualMapBuilder, the paper's steps 1-6), used for navigation by
// graph search (shortest_node_path), image retrieval of a kidnapped start (retrieve_node) and
// metric localisation against one node (localise_in_node, for the PBVS node to node).
//
// The map frame M is the robot's odometry frame of the exploration with its origin at the first
// node (the paper's W xi_A = [0, 0, 0]); poses and points are in M.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/outliers.hpp"
#include "visnav/vision/robust.hpp"

namespace visnav::mapping {

struct MapNode {
  geometry::Pose2 pose;  ///< map_T_robot where the key image was taken (odometry)
  /// Simulation ground truth of that pose (world frame), for evaluation only; absent on a robot.
  std::optional<geometry::Pose2> true_pose;
  std::vector<Eigen::Vector2d> pixels;  ///< keypoint positions in the key image
  cv::Mat descriptors;                  ///< CV_32F SIFT, one row per pixel
  /// Triangulated 3-D position of each feature in M; NaN where it was not triangulated.
  std::vector<Eigen::Vector3d> points;
  cv::Mat image;  ///< the key image (BGR); saved beside the map file, not needed to navigate
  int triangulated() const;
};

struct MapEdge {
  int a = -1, b = -1;
  int inliers = 0;  ///< matches consistent with one fundamental matrix
};

struct VisualMap {
  camera::Intrinsics intrinsics;  ///< the camera the map was made with
  Eigen::Isometry3d robot_T_camera = Eigen::Isometry3d::Identity();
  std::vector<MapNode> nodes;
  std::vector<MapEdge> edges;
  /// Neighbours of node i (indices), from the edges.
  std::vector<int> neighbours(int i) const;
};

/// Writes `map` to `path` (OpenCV FileStorage YAML, descriptors in base64) and each key image
/// as `<path without extension>-node-NN.png`. Throws visnav::Error if it cannot.
void save_visual_map(const VisualMap& map, const std::string& path);
/// Reads a map written by save_visual_map; a missing, corrupt or inconsistent file is a
/// visnav::Error naming the file and the problem. Key images are read when present.
VisualMap load_visual_map(const std::string& path);
/// Throws visnav::Error unless `map` was made with `intrinsics` (size and K within 1e-6 px).
void check_map_camera(const VisualMap& map, const camera::Intrinsics& intrinsics,
                      const std::string& where);

/// Matching two feature sets with a geometric check (fundamental matrix, MSAC).
struct MapMatchOptions {
  vision::MatchOptions matching{true, 0.9, 0.0};
  vision::RobustOptions robust{vision::RobustMethod::kMsac, 1.0, 2.0};
  int min_matches = 12;  ///< fewer putative matches: no geometric check, 0 inliers
  vision::MatchOutliers outliers;  ///< injected wrong matches (faults.outlier_match_fraction)
};
struct MapMatches {
  std::vector<vision::Match> inliers;  ///< index1 into the first set, index2 into the second
  int putative = 0;
};
MapMatches match_geometric(const std::vector<Eigen::Vector2d>& pixels1, const cv::Mat& desc1,
                           const std::vector<Eigen::Vector2d>& pixels2, const cv::Mat& desc2,
                           const MapMatchOptions& options);

/// Image retrieval: the current features against every node, best by geometric inliers.
struct RetrievalResult {
  int node = -1;             ///< best node, -1 when none reaches min_inliers
  std::vector<int> inliers;  ///< per node
};
RetrievalResult retrieve_node(const VisualMap& map, const vision::Features& current,
                              const MapMatchOptions& options, int min_inliers);

/// Dijkstra over the edges, cost = distance between the nodes' positions plus `hop_cost_m`
/// (fewer, longer hops are not free: each is a servoing). Empty if `to` is unreachable.
std::vector<int> shortest_node_path(const VisualMap& map, int from, int to,
                                    double hop_cost_m = 0.5);

/// Metric localisation against one node: the current features matched to the node's
/// triangulated ones, PnP with RANSAC (OpenCV), the robot pose in M.
struct LocaliseOptions {
  vision::MatchOptions matching{true, 0.9, 0.0};
  int min_inliers = 20;
  double reprojection_px = 3.0;
  /// Match only the node's triangulated features (not all, then drop the others): the ratio
  /// test then competes with fewer look-alikes, and the matching costs less.
  bool triangulated_only = false;
  vision::MatchOutliers outliers;  ///< injected wrong 3-D to 2-D pairs for PnP
};
struct LocaliseResult {
  bool ok = false;
  geometry::Pose2 pose;  ///< map_T_robot
  int matches = 0;       ///< putative matches to triangulated features
  int inliers = 0;
  std::vector<Eigen::Vector2d> inlier_pixels;  ///< current-image pixels of the inliers
};
LocaliseResult localise_in_node(const VisualMap& map, int node, const vision::Features& current,
                                const LocaliseOptions& options);
/// The same with the pairs of several nodes pooled into one RANSAC (all nodes share the map
/// frame): a view that overlaps each node too little for `min_inliers` may overlap them together.
LocaliseResult localise_in_nodes(const VisualMap& map, std::span<const int> nodes,
                                 const vision::Features& current, const LocaliseOptions& options);

/// The exploration (the paper's steps 1-6): each frame with its odometry pose is matched to the
/// last node; when the overlap (geometric inliers / the last node's features) drops below
/// `overlap_threshold` a new node is added at the previous frame (the last one still
/// overlapping), so consecutive nodes always share features. finish() adds the last frame as a
/// node, links every pair with at least `edge_min_inliers` inliers and triangulates the inliers
/// of each edge whose baseline is at least `min_baseline_m` from the two odometry poses,
/// keeping for each feature the estimate with the largest parallax.
struct MapBuildOptions {
  vision::FeatureOptions features;
  MapMatchOptions match;
  double overlap_threshold = 0.35;
  int edge_min_inliers = 30;
  double min_baseline_m = 0.25;
  double min_parallax_deg = 1.5;
  double max_reprojection_px = 2.0;
  double max_depth_m = 30.0;
};
class VisualMapBuilder {
 public:
  VisualMapBuilder(const camera::Intrinsics& intrinsics, const Eigen::Isometry3d& robot_T_camera,
                   const MapBuildOptions& options);
  /// `odometry`: the robot pose (any fixed frame; the first frame's pose becomes M's origin).
  /// Returns true when this call added a node.
  bool add_frame(const cv::Mat& image, const geometry::Pose2& odometry,
                 std::optional<geometry::Pose2> true_pose = std::nullopt);
  VisualMap finish();
  int nodes() const { return static_cast<int>(map_.nodes.size()); }
  /// The pose of M's origin in the odometry frame (the first frame's odometry).
  const geometry::Pose2& odometry_T_map() const { return origin_; }
  /// The chapter's mapping estimator beside ours (section 1.3.4, step 4), logged only (the map
  /// keeps the two-view triangulation): per node and feature, an EKF on its 3-D point in M fed
  /// by every frame matched to the node while it is the last one, the odometry poses taken as
  /// known, started by the DLT of the node's and a frame's rays once their parallax reaches
  /// min_parallax_deg. nullopt: never started.
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> ekf_points() const;

 private:
  struct LandmarkEkf {
    bool started = false;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  };
  void update_landmarks(std::size_t node, const MapNode& frame,
                        const std::vector<vision::Match>& inliers);

  MapNode make_node(const cv::Mat& image, const vision::Features& f, const geometry::Pose2& pose,
                    std::optional<geometry::Pose2> true_pose) const;
  void triangulate_edge(const MapEdge& edge, const std::vector<vision::Match>& inliers);

  MapBuildOptions options_;
  vision::FeatureExtractor extractor_;
  VisualMap map_;
  geometry::Pose2 origin_;
  std::optional<MapNode> previous_;            // the last frame, a node candidate
  std::vector<std::vector<double>> parallax_;  // per node and feature: of its 3-D estimate
  std::vector<std::vector<LandmarkEkf>> landmarks_;  // per node and feature: ekf_points()
};

}  // namespace visnav::mapping
