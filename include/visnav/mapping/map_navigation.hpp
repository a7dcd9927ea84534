#pragma once
// Navigation in a hybrid visual map ("from PBVS Towards IBVS", section 1.3.4 and its second
// experiment): the robot, started anywhere (kidnapped), finds its node by image retrieval, plans
// the node path to the goal node over the map's edges (Dijkstra), and is localised in the map
// frame against the node it approaches (PnP on that node's triangulated features). "Approaching
// an intermediate node ends once it is possible to localise and to track features of the next
// node": the target moves on as soon as the next node of the path localises the current image
// (or, as a fallback, when the robot is within `reach_m` of the target). The controller
// (control::NodeServoController) servos to the target node's metric pose.
#include <optional>
#include <vector>

#include "visnav/mapping/visual_map.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::mapping {

struct MapNavigationOptions {
  vision::FeatureOptions features;
  MapMatchOptions retrieval;
  int retrieval_min_inliers = 25;  ///< a node is recognised with at least this many inliers
  LocaliseOptions localise;
  int goal_node = 0;
  /// The next node must localise the image with this many PnP inliers for the target to move
  /// on (more than a fix needs: a far node seen at a glance is not yet "tracked").
  int advance_min_inliers = 40;
  double reach_m = 0.3;       ///< intermediate node reached within this, next not localised yet
  double hop_cost_m = 0.5;    ///< see shortest_node_path
  int max_coast_frames = 10;  ///< frames without a fix that still count as valid (odometry)
  /// When neither the target nor the node just left localises the image, try the other nodes
  /// (all share the map frame): before the first fix those recognised by the retrieval, best
  /// first, and the route is re-planned from the first that localises (the retrieved node's
  /// triangulated features may be too few from here); after it every node, nearest to the last
  /// fix first (the view may have turned away from the route's nodes between two of them).
  bool fallback_nodes = true;
  /// Before the first fix, when no recognised node localises the image alone: pool the PnP
  /// pairs of all the recognised nodes into one RANSAC, and start the route at the node nearest
  /// the fix (a kidnapped view overlapping two nodes a little each, or with wrong matches).
  bool pool_nodes = true;
  /// At the first fix, a start node more than 90 deg off the robot's heading (behind or beside
  /// it) is skipped: the route starts at its next node, ahead, instead of a turn that takes the
  /// view away from every node.
  bool skip_start_behind = true;
};

/// The payload of the loop's Observation.
struct MapNavigationObservation {
  bool recognised = false;  ///< the start node was found (route planned)
  bool localised = false;   ///< a PnP fix in this frame
  geometry::Pose2 pose;     ///< map_T_robot of the fix
  int inliers = 0;
  int target = -1;              ///< node being approached
  geometry::Pose2 target_pose;  ///< its map pose
  bool target_is_goal = false;
};

class VisualMapPerception : public vision::Perception {
 public:
  /// Throws visnav::Error if the goal node is not in the map.
  VisualMapPerception(VisualMap map, const MapNavigationOptions& options);
  vision::Observation process(const camera::Frame& frame) override;

  const VisualMap& map() const { return map_; }
  int start_node() const { return start_node_; }
  /// Inliers of every node for the retrieval of the first recognised frame.
  const std::vector<int>& retrieval_inliers() const { return retrieval_inliers_; }
  const std::vector<int>& route() const { return route_; }
  /// The route's nodes that became the target so far, in order (the start node first).
  std::vector<int> visited() const;
  int target() const { return route_.empty() ? -1 : route_[route_index_]; }

 private:
  VisualMap map_;
  MapNavigationOptions options_;
  vision::FeatureExtractor extractor_;
  int start_node_ = -1;
  std::vector<int> retrieval_inliers_;
  std::vector<int> route_;
  std::size_t route_index_ = 0;
  int frames_since_fix_ = 1 << 20;
  std::optional<geometry::Pose2> last_fix_;
  /// The fallback (see MapNavigationOptions::fallback_nodes): a fix from another node, or none.
  LocaliseResult localise_elsewhere(const vision::Features& f);
  /// Not yet under way: the route from `node` to the goal node (false if there is none).
  bool start_route_at(int node);
};

}  // namespace visnav::mapping
