#include "visnav/planning/fov_lattice.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

#include "visnav/core/error.hpp"
#include "visnav/planning/fov_paths.hpp"

namespace visnav::planning {

FovLattice::FovLattice(const Eigen::Vector2d& goal, const FovLatticeOptions& options)
    : options_(options) {
  const FovLatticeOptions& o = options_;
  require(std::isfinite(o.half_fov_rad) && o.half_fov_rad > 0.0 && o.half_fov_rad < M_PI / 2,
          "lattice: half field of view must be in (0, 90) degrees");
  require(std::isfinite(o.cell_m) && o.cell_m > 0.0 && std::isfinite(o.half_extent_m) &&
              o.half_extent_m >= o.cell_m && o.half_extent_m / o.cell_m < 2000.0,
          "lattice: need 0 < cell <= half extent, at most 4001 nodes a side");
  require(o.radius_cells >= 1 && o.radius_cells <= 64, "lattice: radius must be in [1, 64] cells");
  require(o.landmark.allFinite(), "lattice: landmark must be finite");
  const int half = static_cast<int>(std::lround(o.half_extent_m / o.cell_m));
  n_ = 2 * half + 1;
  std::vector<std::pair<int, int>> steps;
  const int r = o.radius_cells;
  for (int dx = -r; dx <= r; ++dx) {
    for (int dy = -r; dy <= r; ++dy) {
      if ((dx != 0 || dy != 0) && dx * dx + dy * dy <= r * r && std::gcd(dx, dy) == 1) {
        steps.emplace_back(dx, dy);
      }
    }
  }
  const int start = index(goal);
  const int centre = half * n_ + half;  // the landmark's node: never a state
  require(start != centre, "lattice: goal is at the landmark");
  dist_.assign(static_cast<std::size_t>(n_) * n_, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist_[start] = 0.0;
  queue.emplace(0.0, start);
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist_[i]) continue;
    const int ix = i % n_, iy = i / n_;
    const Eigen::Vector2d a = position(i);
    for (const auto& [dx, dy] : steps) {
      const int jx = ix + dx, jy = iy + dy;
      if (jx < 0 || jy < 0 || jx >= n_ || jy >= n_) continue;
      const int j = jy * n_ + jx;
      if (j == centre) continue;
      const double nd = d + o.cell_m * std::sqrt(static_cast<double>(dx * dx + dy * dy));
      if (nd >= dist_[j]) continue;
      if (!straight_segment_in_fov(a, position(j), o.landmark, o.half_fov_rad)) continue;
      dist_[j] = nd;
      queue.emplace(nd, j);
    }
  }
}

int FovLattice::index(const Eigen::Vector2d& p) const {
  const int half = n_ / 2;
  const long ix = std::lround((p.x() - options_.landmark.x()) / options_.cell_m) + half;
  const long iy = std::lround((p.y() - options_.landmark.y()) / options_.cell_m) + half;
  require(p.allFinite() && ix >= 0 && iy >= 0 && ix < n_ && iy < n_,
          "lattice: ({}, {}) is off the grid", p.x(), p.y());
  return static_cast<int>(iy * n_ + ix);
}

Eigen::Vector2d FovLattice::position(int i) const {
  const int half = n_ / 2;
  return {options_.landmark.x() + (i % n_ - half) * options_.cell_m,
          options_.landmark.y() + (i / n_ - half) * options_.cell_m};
}

Eigen::Vector2d FovLattice::node(const Eigen::Vector2d& p) const { return position(index(p)); }

double FovLattice::distance(const Eigen::Vector2d& start) const { return dist_[index(start)]; }

}  // namespace visnav::planning
