#include "visnav/planning/grid_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::planning {

void CostmapOptions::validate() const {
  require(std::isfinite(clearance_m) && clearance_m >= 0.0,
          "costmap: clearance must be >= 0, got {}", clearance_m);
  require(std::isfinite(cost_decay_per_m) && cost_decay_per_m >= 0.0,
          "costmap: cost decay must be >= 0, got {}", cost_decay_per_m);
  require(max_distance_m >= clearance_m && max_distance_m >= 1e-6,
          "costmap: max_distance_m ({}) must be >= the clearance ({}) and >= 1e-6", max_distance_m,
          clearance_m);
}

void AStarOptions::validate() const {
  require(std::isfinite(clearance_weight) && clearance_weight >= 0.0,
          "planner: clearance weight must be >= 0, got {}", clearance_weight);
  require(std::isfinite(unknown_cost) && unknown_cost >= 0.0,
          "planner: unknown cost must be >= 0, got {}", unknown_cost);
}

std::string_view to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kNoPath:
      return "no-path";
    case PlanStatus::kStartBlocked:
      return "start-blocked";
    case PlanStatus::kGoalBlocked:
      return "goal-blocked";
  }
  return "?";
}

double influence_radius_m(const CostmapOptions& options) {
  options.validate();
  // 252 exp(-k x) < 0.5 past x = ln(504) / k: lround gives 0 from there on. Never 0: a zero
  // distance is how the layers mark occupied cells (update_costmap reads them back).
  return std::max(1e-6, options.cost_decay_per_m > 0.0
                            ? options.clearance_m + std::log(504.0) / options.cost_decay_per_m
                            : options.clearance_m);
}

namespace {

void require_grid(const mapping::Grid& grid) {
  grid.geometry.validate();
  require(grid.cells.type() == CV_8U && grid.cells.rows == grid.geometry.rows &&
              grid.cells.cols == grid.geometry.cols,
          "costmap: the grid's cells ({}x{}) do not match its geometry ({}x{})", grid.cells.cols,
          grid.cells.rows, grid.geometry.cols, grid.geometry.rows);
}

// The inflation cost as a table over the squared distance s in cells (an integer: the distance
// transform is exact between cell centres), so that the per-cell pass needs no exp.
class CostTable {
 public:
  CostTable(const CostmapOptions& o, double res) : o_(o), res_(res) {
    // Past min(influence radius, cap) the cost no longer changes (0, or its value at the cap):
    // the table ends there and its last entry stands for every larger s.
    const double flat = std::min(influence_radius_m(o), o.max_distance_m) / res;
    const double n = std::ceil(flat * flat) + 2.0;
    flat_tail_ = n <= kMaxEntries;
    table_.resize(static_cast<std::size_t>(std::min(n, double(kMaxEntries))));
    for (std::size_t s = 0; s < table_.size(); ++s) table_[s] = at(double(s));
  }
  const std::uint8_t* data() const { return table_.data(); }
  std::uint32_t last() const { return static_cast<std::uint32_t>(table_.size() - 1); }
  /// Squared distances are clamped to this before the look-up (flat tail: the last entry).
  float max_root() const { return flat_tail_ ? std::sqrt(float(last())) : 6.0e4f; }
  /// The cost past the table (only without a flat tail: a very slow decay).
  std::uint8_t at(double s) const {
    if (o_.cost_decay_per_m == 0.0) return 252;
    const double d = std::min(std::sqrt(s) * res_, o_.max_distance_m);
    return static_cast<std::uint8_t>(
        std::lround(std::min(252.0, 252.0 * std::exp(-o_.cost_decay_per_m * (d - o_.clearance_m)))));
  }

 private:
  static constexpr std::size_t kMaxEntries = 1 << 16;
  CostmapOptions o_;
  double res_;
  std::vector<std::uint8_t> table_;
  bool flat_tail_ = true;
};

// The smallest float f with (double)x < c  <=>  x < f for every float x.
float float_bound(double c) {
  float f = static_cast<float>(c);
  if (static_cast<double>(f) < c) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// The distance transform of grid.cells over `window`, then every layer of `write` (inside
// `window`) in one pass per cell. For the whole grid the transform goes straight into
// m.distance_m (converted in place); a window's goes to a temporary.
void compute_layers(const mapping::Grid& grid, const cv::Rect& window, const cv::Rect& write,
                    Costmap& m) {
  const CostmapOptions& o = m.options;
  const cv::Mat cells = grid.cells(window);
  // Scratch reused between calls (a fresh megabyte costs its page faults on every update).
  thread_local cv::Mat not_occupied, window_distance;
  cv::compare(cells, mapping::kOccupied, not_occupied, cv::CMP_NE);
  const bool whole = window == cv::Rect(0, 0, grid.cells.cols, grid.cells.rows) && write == window;
  cv::Mat& d = whole ? m.distance_m : window_distance;
  cv::distanceTransform(not_occupied, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const CostTable table(o, grid.geometry.resolution_m);
  const cv::Rect in_d = write - window.tl();
  // Rows in parallel, as OpenCV's transform itself runs (its reference time uses the same
  // threads).
  cv::parallel_for_(cv::Range(0, write.height), [&](const cv::Range& rows) {
    // Locals, not captures: the byte stores below may alias anything, which would make the
    // compiler reload every captured value per cell.
    const float res = static_cast<float>(grid.geometry.resolution_m);
    const float cap = static_cast<float>(o.max_distance_m);
    const float clearance = float_bound(o.clearance_m);
    const float max_root = table.max_root();
    const std::uint8_t* lut = table.data();
    const std::uint32_t last = table.last();
    const bool unknown_forbidden = !o.unknown_traversable;
    // Without an occupied cell OpenCV returns a huge finite value (3.2e7); no real distance on a
    // grid of at most 20000 x 20000 cells comes near it.
    constexpr float kNoObstacle = 1e7f;
    // Two loops per row: the float one vectorises (no table look-up in it), the byte one does
    // the look-up.
    std::vector<std::uint32_t> squared(static_cast<std::size_t>(write.width));
    std::vector<std::uint8_t> near(static_cast<std::size_t>(write.width));
    for (int r = rows.start; r < rows.end; ++r) {
      const float* dc = d.ptr<float>(in_d.y + r) + in_d.x;
      const std::uint8_t* cell = grid.cells.ptr<std::uint8_t>(write.y + r) + write.x;
      float* dist = m.distance_m.ptr<float>(write.y + r) + write.x;
      std::uint8_t* cost = m.cost.ptr<std::uint8_t>(write.y + r) + write.x;
      std::uint8_t* unknown = m.unknown.ptr<std::uint8_t>(write.y + r) + write.x;
      std::uint32_t* sq = squared.data();
      std::uint8_t* nr = near.data();
      const int n = write.width;
      for (int c = 0; c < n; ++c) {
        float cells_away = dc[c];  // may alias dist[c]: read before written
        cells_away =
            cells_away >= kNoObstacle ? std::numeric_limits<float>::infinity() : cells_away;
        const float metres = std::min(cells_away * res, cap);
        const float root = std::min(cells_away, max_root);
        sq[c] = static_cast<std::uint32_t>(root * root + 0.5f);
        nr[c] = metres < clearance;
        dist[c] = metres;
      }
      for (int c = 0; c < n; ++c) {
        const std::uint8_t state = cell[c];
        const bool is_unknown = state == mapping::kUnknown;
        const bool forbidden =
            state == mapping::kOccupied || nr[c] || (is_unknown && unknown_forbidden);
        const std::uint32_t s = sq[c];
        const std::uint8_t inflation = s <= last ? lut[s] : table.at(double(s));
        cost[c] = forbidden ? Costmap::kForbidden : inflation;
        unknown[c] = is_unknown;
      }
    }
  });
}

// The bounding box (grid coordinates) of the cells of `window` whose state differs from what the
// layers hold (occupied: distance 0; unknown: its layer); empty if none. One pass, no masks.
cv::Rect differing_box(const mapping::Grid& grid, const Costmap& map, const cv::Rect& window) {
  int r0 = std::numeric_limits<int>::max(), r1 = -1, c0 = r0, c1 = -1;
  for (int r = window.y; r < window.br().y; ++r) {
    const std::uint8_t* cell = grid.cells.ptr<std::uint8_t>(r);
    const float* dist = map.distance_m.ptr<float>(r);
    const std::uint8_t* unknown = map.unknown.ptr<std::uint8_t>(r);
    int first = -1, last = -1;
    for (int c = window.x; c < window.br().x; ++c) {
      const bool occupied_differs = (cell[c] == mapping::kOccupied) != (dist[c] == 0.0f);
      const bool unknown_differs = (cell[c] == mapping::kUnknown) != (unknown[c] != 0);
      if (occupied_differs || unknown_differs) {
        if (first < 0) first = c;
        last = c;
      }
    }
    if (first < 0) continue;
    r0 = std::min(r0, r);
    r1 = r;
    c0 = std::min(c0, first);
    c1 = std::max(c1, last);
  }
  if (r1 < 0) return {};
  return {c0, r0, c1 - c0 + 1, r1 - r0 + 1};
}

}  // namespace

void build_costmap(const mapping::Grid& grid, const CostmapOptions& options, Costmap& m) {
  options.validate();
  require_grid(grid);
  m.geometry = grid.geometry;
  m.options = options;
  m.distance_m.create(grid.cells.size(), CV_32F);
  m.cost.create(grid.cells.size(), CV_8U);
  m.unknown.create(grid.cells.size(), CV_8U);
  const cv::Rect all(0, 0, grid.cells.cols, grid.cells.rows);
  compute_layers(grid, all, all, m);
}

Costmap build_costmap(const mapping::Grid& grid, const CostmapOptions& options) {
  Costmap m;
  build_costmap(grid, options, m);
  return m;
}

CostmapUpdate update_costmap(Costmap& map, const mapping::Grid& grid, const cv::Rect& changed) {
  require_grid(grid);
  const CostmapOptions& o = map.options;
  require(std::isfinite(o.max_distance_m),
          "costmap update: needs a finite max_distance_m (the reach of a change), got {}",
          o.max_distance_m);
  require(grid.geometry.rows == map.geometry.rows && grid.geometry.cols == map.geometry.cols &&
              grid.geometry.resolution_m == map.geometry.resolution_m &&
              grid.geometry.origin == map.geometry.origin &&
              map.distance_m.size() == grid.cells.size() && map.cost.size() == grid.cells.size() &&
              map.unknown.size() == grid.cells.size(),
          "costmap update: the grid ({}x{}) is not the one the costmap ({}x{}) was built for",
          grid.geometry.cols, grid.geometry.rows, map.geometry.cols, map.geometry.rows);
  const cv::Rect all(0, 0, grid.cells.cols, grid.cells.rows);
  CostmapUpdate u;
  if ((changed & all).empty()) return u;
  // Narrowed to the cells whose state differs from what the layers hold (occupied: distance 0;
  // unknown: its layer): a fused local grid mostly confirms cells the map already knew.
  const cv::Rect inside = differing_box(grid, map, changed & all);
  if (inside.empty()) return u;
  // Chebyshev margin: a cell `margin` cells from the box is at least max_distance_m from it, so
  // margin - 1 would do in exact arithmetic; the spare cell covers distances equal to the cap up
  // to float rounding.
  const int margin = static_cast<int>(std::ceil(o.max_distance_m / grid.geometry.resolution_m));
  auto grown = [&](int k) {
    return cv::Rect(inside.x - k, inside.y - k, inside.width + 2 * k, inside.height + 2 * k) & all;
  };
  u.written = grown(margin);
  u.recomputed = grown(2 * margin);
  compute_layers(grid, u.recomputed, u.written, map);
  return u;
}

GridPlanner::GridPlanner(AStarOptions options) : options_(options) { options_.validate(); }

GridPath GridPlanner::plan(const Costmap& map, const Eigen::Vector2d& start,
                           const Eigen::Vector2d& goal) {
  GridPath out;
  const mapping::GridGeometry& geo = map.geometry;
  require(start.allFinite() && goal.allFinite(), "planner: start and goal must be finite");
  require(map.cost.type() == CV_8U && map.unknown.type() == CV_8U && map.cost.isContinuous() &&
              map.unknown.isContinuous() && map.cost.rows == geo.rows &&
              map.cost.cols == geo.cols && map.unknown.size() == map.cost.size(),
          "planner: the costmap's layers do not match its {}x{} geometry", geo.cols, geo.rows);
  int sr = 0, sc = 0, gr = 0, gc = 0;
  if (!geo.cell_of(start, sr, sc) || !map.allowed(sr, sc)) {
    out.status = PlanStatus::kStartBlocked;
    return out;
  }
  if (!geo.cell_of(goal, gr, gc) || !map.allowed(gr, gc)) {
    out.status = PlanStatus::kGoalBlocked;
    return out;
  }
  if (!search(map, sr, sc, gr, gc, out.expanded)) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  out.status = PlanStatus::kFound;
  trace_path(map, gr * geo.cols + gc, out);
  return out;
}

bool GridPlanner::search(const Costmap& map, int sr, int sc, int gr, int gc, int& expanded) {
  const mapping::GridGeometry& geo = map.geometry;
  const int cols = geo.cols, rows = geo.rows;
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  if (nodes_.size() != n || search_ >= 0x7ffffffeu) {
    nodes_.assign(n, Node{0.0, -1, 0});
    search_ = 0;
  }
  ++search_;
  const std::uint32_t seen = 2 * search_, closed = seen + 1;
  const double res = geo.resolution_m;
  const std::uint8_t* cost = map.cost.ptr<std::uint8_t>();
  const std::uint8_t* unknown = map.unknown.ptr<std::uint8_t>();
  // Step factor by (unknown, cost): a table instead of arithmetic per neighbour.
  double factor[2][256];
  for (int k = 0; k < 2; ++k) {
    for (int c = 0; c < 256; ++c) {
      factor[k][c] = 1.0 + options_.clearance_weight / 252.0 * c + options_.unknown_cost * k;
    }
  }
  const double max_step = std::numbers::sqrt2 * res * factor[1][252];
  // Octile distance in metres: admissible and consistent, since every step costs at least its
  // length.
  auto heuristic = [&](int r, int c) {
    const int dr = std::abs(r - gr), dc = std::abs(c - gc);
    return res * (std::max(dr, dc) + (std::numbers::sqrt2 - 1.0) * std::min(dr, dc));
  };
  // Bucket queue: bucket b holds f in [b width, (b + 1) width). Consistency bounds a child's f by
  // its parent's + 2 max_step, so a ring of `ring` buckets never wraps onto a live one.
  // Narrow buckets keep the order close to a heap's: weight 1 on the benchmark expands 414k cells
  // at res / 16, 389k at res / 64 (the heap: 382k); the ring's size bounds the width from below
  // for large weights.
  constexpr std::int64_t kMinBuckets = 64, kMaxBuckets = std::int64_t{1} << 15;
  const double width = std::max(res / 64.0, 2.0 * max_step / double(kMaxBuckets - 3));
  std::int64_t ring = kMinBuckets;
  while (ring < 2.0 * max_step / width + 3.0) ring *= 2;
  if (static_cast<std::int64_t>(buckets_.size()) < ring) buckets_.resize(ring);
  for (auto& b : buckets_) b.clear();
  const std::int64_t mask = ring - 1;
  const double inv_width = 1.0 / width;
  std::int64_t current = 0;
  std::size_t queued = 0;
  auto push = [&](std::int32_t i, double f) {
    const std::int64_t b = std::max(current, static_cast<std::int64_t>(f * inv_width));
    buckets_[b & mask].push_back(i);
    ++queued;
  };

  // u / cols as a multiply by ceil(2^64 / cols) and a shift, exact while u cols < 2^64 (always
  // here): a division per expansion was a measurable share of the search.
  __extension__ using U128 = unsigned __int128;
  const U128 magic = ((U128{1} << 64) + cols - 1) / cols;
  auto row_of = [magic](std::int32_t u) {
    return static_cast<int>((static_cast<U128>(static_cast<std::uint32_t>(u)) * magic) >> 64);
  };
  const std::int32_t start_index = sr * cols + sc, goal_index = gr * cols + gc;
  nodes_[start_index] = {0.0, -1, seen};
  current = static_cast<std::int64_t>(heuristic(sr, sc) * inv_width);
  push(start_index, heuristic(sr, sc));
  double goal_g = std::numeric_limits<double>::infinity();
  while (queued > 0) {
    std::vector<std::int32_t>* bucket = &buckets_[current & mask];
    while (bucket->empty()) bucket = &buckets_[++current & mask];
    // Every f still queued is >= current width: nothing left can beat the goal's g.
    if (goal_g <= current * width) break;
    const std::int32_t u = bucket->back();
    bucket->pop_back();
    --queued;
    // The next pop is most often the new back of this bucket: fetch its neighbourhood's records
    // now, while this one is expanded (the records are megabytes: a visit is a cache miss).
    if (!bucket->empty()) {
      const std::int32_t next = bucket->back();
      for (const std::int32_t row : {next - cols, next, next + cols}) {
        if (row - 1 >= 0 && static_cast<std::size_t>(row + 1) < n) {
          __builtin_prefetch(&nodes_[row - 1]);
          __builtin_prefetch(&nodes_[row + 1]);
        }
      }
    }
    Node& node = nodes_[u];
    if (node.state == closed) continue;  // a stale entry: expanded with a better g already
    const int r = row_of(u), c = u - r * cols;
    if (node.g + heuristic(r, c) >= goal_g) continue;
    node.state = closed;
    ++expanded;
    if (u == goal_index) {
      goal_g = node.g;
      continue;
    }
    // The 8 moves written out (not a loop over offset tables): 3x fewer cycles per expansion
    // on the benchmark, the branches being per move. A diagonal needs both its corners open.
    const bool north = r > 0 && cost[u - cols] != Costmap::kForbidden;
    const bool south = r + 1 < rows && cost[u + cols] != Costmap::kForbidden;
    const bool west = c > 0 && cost[u - 1] != Costmap::kForbidden;
    const bool east = c + 1 < cols && cost[u + 1] != Costmap::kForbidden;
    const double gu = node.g;
    auto relax = [&](std::int32_t v, double step_length, int vr, int vc) {
      const std::uint8_t step_cost = cost[v];
      if (step_cost == Costmap::kForbidden) return;
      const double g = gu + step_length * factor[unknown[v] != 0][step_cost];
      Node& next = nodes_[v];
      // Not seen this search (an older stamp): g is infinite. Seen or expanded: only a better g
      // counts, and an expanded node with a better g is expanded again.
      if (next.state >= seen && g >= next.g) return;
      const double f = g + heuristic(vr, vc);
      if (f >= goal_g) return;
      next.g = g;
      next.parent = u;
      next.state = seen;
      push(v, f);
    };
    const double straight = res, diagonal = std::numbers::sqrt2 * res;
    if (north) relax(u - cols, straight, r - 1, c);
    if (south) relax(u + cols, straight, r + 1, c);
    if (west) relax(u - 1, straight, r, c - 1);
    if (east) relax(u + 1, straight, r, c + 1);
    if (north && west) relax(u - cols - 1, diagonal, r - 1, c - 1);
    if (north && east) relax(u - cols + 1, diagonal, r - 1, c + 1);
    if (south && west) relax(u + cols - 1, diagonal, r + 1, c - 1);
    if (south && east) relax(u + cols + 1, diagonal, r + 1, c + 1);
  }
  return std::isfinite(goal_g);
}

void GridPlanner::trace_path(const Costmap& map, std::int32_t goal_index, GridPath& out) const {
  const mapping::GridGeometry& geo = map.geometry;
  const int cols = geo.cols;
  for (std::int32_t i = goal_index; i >= 0; i = nodes_[i].parent) {
    out.cells.push_back({i / cols, i % cols});
  }
  std::reverse(out.cells.begin(), out.cells.end());
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < out.cells.size(); ++k) {
    const Eigen::Vector2i& cell = out.cells[k];
    out.points.push_back(geo.cell_centre(cell.x(), cell.y()));
    out.min_clearance_m =
        std::min(out.min_clearance_m, double(map.distance_m.at<float>(cell.x(), cell.y())));
    if (k > 0) out.length_m += (out.points[k] - out.points[k - 1]).norm();
  }
  out.cost = nodes_[goal_index].g;
}

}  // namespace visnav::planning
