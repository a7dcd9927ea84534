#pragma once
// A brute-force reference for fov_paths: the shortest FOV-feasible path on a lattice. Nodes are
// a square grid (the landmark's node removed); edges join every node to the nodes within
// `radius_cells` along primitive directions, kept when the straight segment keeps the landmark
// within +-Delta of the heading (forward or backward). Rotations at nodes are free, so the state
// is the position alone: at a node any two feasible headings are joined by a rotation inside the
// view cone. Every lattice path is feasible, so its length bounds the true optimum from above;
// it converges to it as the cell shrinks and the radius grows. Dijkstra runs once from the goal
// (edges are symmetric), then any node's distance is a look-up.
#include <Eigen/Core>
#include <vector>

namespace visnav::planning {

struct FovLatticeOptions {
  double half_fov_rad = 0.5235987755982988;
  Eigen::Vector2d landmark{0, 0};
  double cell_m = 0.02;        ///< grid spacing
  double half_extent_m = 4.0;  ///< the grid covers landmark +- this in x and y
  int radius_cells = 12;       ///< longest edge, in cells
};

class FovLattice {
 public:
  /// Dijkstra from the node nearest `goal`. visnav::Error for bad options or a goal off the grid.
  FovLattice(const Eigen::Vector2d& goal, const FovLatticeOptions& options);

  /// The node nearest `p` (world frame); visnav::Error when off the grid.
  Eigen::Vector2d node(const Eigen::Vector2d& p) const;
  /// Shortest lattice distance from the node nearest `start` to the goal's node (inf: none).
  double distance(const Eigen::Vector2d& start) const;

 private:
  int index(const Eigen::Vector2d& p) const;
  Eigen::Vector2d position(int i) const;
  FovLatticeOptions options_;
  int n_ = 0;  // nodes per side
  std::vector<double> dist_;
};

}  // namespace visnav::planning
