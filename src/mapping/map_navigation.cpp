#include "visnav/mapping/map_navigation.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::mapping {

VisualMapPerception::VisualMapPerception(VisualMap map, const MapNavigationOptions& options)
    : map_(std::move(map)), options_(options), extractor_(options.features) {
  require(options.goal_node >= 0 && options.goal_node < static_cast<int>(map_.nodes.size()),
          "visual map: goal node {} is not one of its {} nodes (0..{})", options.goal_node,
          map_.nodes.size(), map_.nodes.size() - 1);
}

std::vector<int> VisualMapPerception::visited() const {
  if (route_.empty()) return {};
  return {route_.begin(), route_.begin() + static_cast<std::ptrdiff_t>(route_index_) + 1};
}

LocaliseResult VisualMapPerception::localise_elsewhere(const vision::Features& f) {
  const int target = route_[route_index_];
  const int left = route_index_ > 0 ? route_[route_index_ - 1] : -1;
  std::vector<std::pair<double, int>> order;  // (rank, node), lowest first
  for (int i = 0; i < static_cast<int>(map_.nodes.size()); ++i) {
    if (i == target || i == left) continue;
    if (!last_fix_) {
      const int k = retrieval_inliers_[i];
      if (k >= options_.retrieval_min_inliers) order.emplace_back(-k, i);
    } else {
      // A view overlaps a node's the more, the nearer its position and heading (1 m ~ 30 deg).
      const geometry::Pose2& n = map_.nodes[i].pose;
      order.emplace_back(geometry::position_distance(n, *last_fix_) +
                             geometry::heading_distance(n, *last_fix_) / (M_PI / 6.0),
                         i);
    }
  }
  std::sort(order.begin(), order.end());
  for (const auto& [rank, node] : order) {
    LocaliseResult fix = localise_in_node(map_, node, f, options_.localise);
    if (fix.ok && (last_fix_ || start_route_at(node))) return fix;
  }
  if (last_fix_ || !options_.pool_nodes) return {};
  std::vector<int> recognised;
  for (int i = 0; i < static_cast<int>(map_.nodes.size()); ++i)
    if (retrieval_inliers_[i] >= options_.retrieval_min_inliers) recognised.push_back(i);
  if (recognised.size() < 2) return {};
  LocaliseResult fix = localise_in_nodes(map_, recognised, f, options_.localise);
  if (!fix.ok) return {};
  // The route starts at the recognised node nearest the fix (1 m ~ 30 deg, as above).
  std::vector<std::pair<double, int>> near;
  for (const int i : recognised) {
    const geometry::Pose2& n = map_.nodes[i].pose;
    near.emplace_back(geometry::position_distance(n, fix.pose) +
                          geometry::heading_distance(n, fix.pose) / (M_PI / 6.0),
                      i);
  }
  std::sort(near.begin(), near.end());
  for (const auto& [rank, node] : near)
    if (start_route_at(node)) return fix;
  return {};
}

bool VisualMapPerception::start_route_at(int node) {
  std::vector<int> route = shortest_node_path(map_, node, options_.goal_node, options_.hop_cost_m);
  if (route.empty()) return false;
  route_ = std::move(route);
  route_index_ = 0;
  start_node_ = node;
  return true;
}

vision::Observation VisualMapPerception::process(const camera::Frame& frame) {
  vision::Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  MapNavigationObservation m;
  const vision::Features& f = extractor_.extract(frame.image);
  if (route_.empty()) {
    // The kidnapped start: which node is this? (SIFT against every node, geometric check.)
    const RetrievalResult r =
        retrieve_node(map_, f, options_.retrieval, options_.retrieval_min_inliers);
    if (r.node < 0) {
      obs.status = "no map node recognised";
      obs.payload = m;
      return obs;
    }
    route_ = shortest_node_path(map_, r.node, options_.goal_node, options_.hop_cost_m);
    if (route_.empty()) {
      obs.status = "goal node unreachable in the map graph";
      obs.payload = m;
      return obs;
    }
    start_node_ = r.node;
    retrieval_inliers_ = r.inliers;
    route_index_ = 0;
  }
  m.recognised = true;
  // The approach to the current node ends once the next node's features localise the robot.
  if (route_index_ + 1 < route_.size()) {
    const LocaliseResult next =
        localise_in_node(map_, route_[route_index_ + 1], f, options_.localise);
    if (next.ok && next.inliers >= options_.advance_min_inliers) ++route_index_;
  }
  LocaliseResult fix = localise_in_node(map_, route_[route_index_], f, options_.localise);
  if (fix.ok && route_index_ + 1 < route_.size() &&
      geometry::position_distance(fix.pose, map_.nodes[route_[route_index_]].pose) <
          options_.reach_m) {
    ++route_index_;  // reached an intermediate node whose successor was not localised yet
    fix = localise_in_node(map_, route_[route_index_], f, options_.localise);
  }
  // All nodes share the map frame: when the target does not localise the image (yet), the node
  // just left may.
  if (!fix.ok && route_index_ > 0)
    fix = localise_in_node(map_, route_[route_index_ - 1], f, options_.localise);
  if (!fix.ok && options_.fallback_nodes) fix = localise_elsewhere(f);
  if (fix.ok && !last_fix_ && options_.skip_start_behind && route_index_ + 1 < route_.size()) {
    // The first fix puts the start node behind or beside the robot: servoing to it would turn
    // the view away from every node (the "turned away from the start node" class).
    const geometry::Pose2& n = map_.nodes[route_[route_index_]].pose;
    const double bearing = std::remainder(
        std::atan2(n.y - fix.pose.y, n.x - fix.pose.x) - fix.pose.theta, 2.0 * M_PI);
    if (std::abs(bearing) > M_PI / 2.0) ++route_index_;
  }
  if (fix.ok) last_fix_ = fix.pose;
  m.target = route_[route_index_];
  m.target_pose = map_.nodes[m.target].pose;
  m.target_is_goal = route_index_ + 1 == route_.size();
  m.localised = fix.ok;
  m.pose = fix.pose;
  m.inliers = fix.inliers;
  frames_since_fix_ = fix.ok ? 0 : frames_since_fix_ + 1;
  obs.valid = frames_since_fix_ <= options_.max_coast_frames;
  obs.status = fix.ok ? "ok" : (obs.valid ? "coasting on odometry" : "not localised in the map");
  obs.points = fix.inlier_pixels;
  obs.diagnostics = {{"map_target_node", m.target},
                     {"map_route_index", static_cast<double>(route_index_)},
                     {"map_inliers", fix.inliers},
                     {"map_matches", fix.matches},
                     {"map_localised", fix.ok ? 1.0 : 0.0}};
  obs.payload = m;
  return obs;
}

}  // namespace visnav::mapping
