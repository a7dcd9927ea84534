#include "visnav/planning/path_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"

namespace visnav::planning {

using geometry::Pose2;
using geometry::wrap_angle;

namespace {

bool point_is_free(const Costmap& map, const Eigen::Vector2d& p) {
  int r = 0, c = 0;
  return map.geometry.cell_of(p, r, c) && map.allowed(r, c);
}

// Clamped cubic B-spline (knots 0,0,0,0,1,...,m,m,m,m with m = n - 3 for n control points),
// evaluated by de Boor's algorithm at u in [0, m].
Eigen::Vector2d bspline_point(const std::vector<Eigen::Vector2d>& p, double u) {
  const int n = static_cast<int>(p.size());
  const int m = n - 3;
  auto knot = [m](int i) { return static_cast<double>(std::clamp(i - 3, 0, m)); };
  const int span = std::clamp(static_cast<int>(std::floor(u)), 0, m - 1) + 3;  // t_span <= u
  Eigen::Vector2d d[4];
  for (int j = 0; j < 4; ++j) d[j] = p[span - 3 + j];
  for (int r = 1; r <= 3; ++r) {
    for (int j = 3; j >= r; --j) {
      const int i = span - 3 + j;
      const double denom = knot(i + 4 - r) - knot(i);
      const double a = denom > 0.0 ? (u - knot(i)) / denom : 0.0;
      d[j] = (1.0 - a) * d[j - 1] + a * d[j];
    }
  }
  return d[3];
}

// Arc-length resampling of a dense polyline into poses with tangent headings and curvature.
void resample(const std::vector<Eigen::Vector2d>& dense, double step, SmoothPath& out) {
  std::vector<double> s(dense.size(), 0.0);
  for (std::size_t i = 1; i < dense.size(); ++i) s[i] = s[i - 1] + (dense[i] - dense[i - 1]).norm();
  out.length_m = s.back();
  const int count = std::max(2, static_cast<int>(std::ceil(out.length_m / step)) + 1);
  std::vector<Eigen::Vector2d> pts(count);
  std::size_t j = 0;
  for (int k = 0; k < count; ++k) {
    const double sk = out.length_m * k / (count - 1);
    while (j + 2 < dense.size() && s[j + 1] < sk) ++j;
    const double len = s[j + 1] - s[j];
    const double a = len > 0.0 ? std::clamp((sk - s[j]) / len, 0.0, 1.0) : 0.0;
    pts[k] = (1.0 - a) * dense[j] + a * dense[j + 1];
  }
  out.samples.assign(count, Pose2{});
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d d = pts[std::min(k + 1, count - 1)] - pts[std::max(k - 1, 0)];
    out.samples[k] = {pts[k].x(), pts[k].y(), std::atan2(d.y(), d.x())};
  }
  out.curvature.assign(count, 0.0);
  const double ds = out.length_m / (count - 1);
  for (int k = 1; k + 1 < count; ++k) {
    out.curvature[k] =
        ds > 0.0 ? wrap_angle(out.samples[k + 1].theta - out.samples[k - 1].theta) / (2.0 * ds)
                 : 0.0;
  }
}

double min_clearance(const Costmap& map, const std::vector<Pose2>& samples) {
  double d = std::numeric_limits<double>::infinity();
  for (const Pose2& p : samples) {
    int r = 0, c = 0;
    if (map.geometry.cell_of({p.x, p.y}, r, c))
      d = std::min(d, double(map.distance_m.at<float>(r, c)));
  }
  return d;
}

}  // namespace

bool segment_is_free(const Costmap& map, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double step = 0.25 * map.geometry.resolution_m;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 0; k <= n; ++k) {
    if (!point_is_free(map, a + (b - a) * (static_cast<double>(k) / n))) return false;
  }
  return true;
}

std::vector<Eigen::Vector2d> prune_path(const Costmap& map, const GridPath& path) {
  const std::vector<Eigen::Vector2d>& p = path.points;
  if (p.size() <= 2) return p;
  std::vector<Eigen::Vector2d> out{p.front()};
  std::size_t i = 0;
  while (i + 1 < p.size()) {
    std::size_t j = i + 1;
    while (j + 1 < p.size() && segment_is_free(map, p[i], p[j + 1])) ++j;
    out.push_back(p[j]);
    i = j;
  }
  return out;
}

void SmoothingOptions::validate() const {
  require(std::isfinite(sample_step_m) && sample_step_m > 0.0,
          "smoothing: sample step must be > 0, got {}", sample_step_m);
  require(max_refinements >= 0 && max_refinements <= 100000,
          "smoothing: max refinements out of range: {}", max_refinements);
  require(std::isfinite(control_spacing_m) && control_spacing_m >= 0.0,
          "smoothing: control point spacing must be >= 0, got {}", control_spacing_m);
}

namespace {

// Control points as indices of the raw vertices they are (for refinement).
std::vector<std::size_t> control_indices(const Costmap& map, const GridPath& path,
                                         const SmoothingOptions& options) {
  const std::vector<Eigen::Vector2d>& raw = path.points;
  std::vector<std::size_t> index;
  if (options.control_spacing_m > 0.0) {
    // Grid vertices every control_spacing_m of arc: the curve stays on the A* path's line.
    double since = 0.0;
    index.push_back(0);
    for (std::size_t j = 1; j + 1 < raw.size(); ++j) {
      since += (raw[j] - raw[j - 1]).norm();
      if (since >= options.control_spacing_m - 1e-9) {
        index.push_back(j);
        since = 0.0;
      }
    }
    index.push_back(raw.size() - 1);
  } else {
    const std::vector<Eigen::Vector2d> kept = prune_path(map, path);
    std::size_t j = 0;
    for (const Eigen::Vector2d& k : kept) {
      while ((raw[j] - k).squaredNorm() > 0.0) ++j;
      index.push_back(j);
    }
  }
  return index;
}

// The control points; fewer than 4: with the midpoints of the longest legs (same curve family).
std::vector<Eigen::Vector2d> control_points(const std::vector<Eigen::Vector2d>& raw,
                                            const std::vector<std::size_t>& index) {
  std::vector<Eigen::Vector2d> ctrl;
  for (std::size_t i : index) ctrl.push_back(raw[i]);
  while (ctrl.size() < 4) {
    std::size_t longest = 0;
    for (std::size_t i = 1; i + 1 < ctrl.size(); ++i) {
      if ((ctrl[i + 1] - ctrl[i]).norm() > (ctrl[longest + 1] - ctrl[longest]).norm()) longest = i;
    }
    ctrl.insert(ctrl.begin() + longest + 1, 0.5 * (ctrl[longest] + ctrl[longest + 1]));
  }
  return ctrl;
}

// Samples the B-spline densely into `dense` up to its first point in collision; returns that
// point's span (*bad_point the point), -1 if the whole curve is free.
int sample_spline(const Costmap& map, const std::vector<Eigen::Vector2d>& ctrl, double dense_step,
                  std::vector<Eigen::Vector2d>& dense, Eigen::Vector2d* bad_point) {
  const int spans = static_cast<int>(ctrl.size()) - 3;
  for (int sp = 0; sp < spans; ++sp) {
    const double polygon = (ctrl[sp + 1] - ctrl[sp]).norm() + (ctrl[sp + 2] - ctrl[sp + 1]).norm() +
                           (ctrl[sp + 3] - ctrl[sp + 2]).norm();
    const int m = std::max(8, static_cast<int>(std::ceil(polygon / dense_step)));
    for (int k = (sp == 0 ? 0 : 1); k <= m; ++k) {
      const Eigen::Vector2d q = bspline_point(ctrl, sp + static_cast<double>(k) / m);
      if (!point_is_free(map, q)) {
        *bad_point = q;
        return sp;
      }
      dense.push_back(q);
    }
  }
  return -1;
}

// Pulls the curve back: the raw vertex nearest to the collision among those between the failing
// span's control points (all of them if midpoints were added); raw.size() if none is left.
std::size_t vertex_to_add(const std::vector<Eigen::Vector2d>& raw,
                          const std::vector<std::size_t>& index, std::size_t n_ctrl, int bad_span,
                          const Eigen::Vector2d& bad_point) {
  std::size_t first = 0, last = raw.size() - 1;
  if (n_ctrl == index.size()) {
    first = index[bad_span];
    last = index[std::min<std::size_t>(bad_span + 3, index.size() - 1)];
  }
  std::size_t best = raw.size();
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t j = first; j <= last; ++j) {
    if (std::binary_search(index.begin(), index.end(), j)) continue;
    const double d = (raw[j] - bad_point).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = j;
    }
  }
  return best;
}

// The pruned polyline through the control vertices (free by line of sight), resampled.
void polyline_fallback(const std::vector<Eigen::Vector2d>& raw,
                       const std::vector<std::size_t>& index, double dense_step,
                       const SmoothingOptions& options, SmoothPath& out) {
  out.spline = false;
  out.control_points.clear();
  for (std::size_t i : index) out.control_points.push_back(raw[i]);
  std::vector<Eigen::Vector2d> poly;
  for (std::size_t i = 0; i + 1 < out.control_points.size(); ++i) {
    const Eigen::Vector2d &a = out.control_points[i], &b = out.control_points[i + 1];
    const int m = std::max(1, static_cast<int>(std::ceil((b - a).norm() / dense_step)));
    for (int k = (i == 0 ? 0 : 1); k <= m; ++k) poly.push_back(a + (b - a) * (double(k) / m));
  }
  resample(poly, options.sample_step_m, out);
}

}  // namespace

SmoothPath smooth_path(const Costmap& map, const GridPath& path, const SmoothingOptions& options) {
  options.validate();
  require(path.status == PlanStatus::kFound && !path.points.empty(),
          "smoothing: the grid path is empty (status {})", to_string(path.status));
  SmoothPath out;
  const std::vector<Eigen::Vector2d>& raw = path.points;
  if (raw.size() == 1) {
    out.samples = {{raw[0].x(), raw[0].y(), 0.0}};
    out.curvature = {0.0};
    out.control_points = raw;
    out.min_clearance_m = min_clearance(map, out.samples);
    return out;
  }
  std::vector<std::size_t> index = control_indices(map, path, options);
  const double dense_step = 0.25 * options.sample_step_m;
  for (int round = 0;; ++round) {
    const std::vector<Eigen::Vector2d> ctrl = control_points(raw, index);
    std::vector<Eigen::Vector2d> dense;
    Eigen::Vector2d bad_point;
    const int bad_span = sample_spline(map, ctrl, dense_step, dense, &bad_point);
    if (bad_span < 0) {
      out.control_points = ctrl;
      resample(dense, options.sample_step_m, out);
      break;
    }
    const std::size_t best = vertex_to_add(raw, index, ctrl.size(), bad_span, bad_point);
    if (best == raw.size() || round >= options.max_refinements) {
      // Nothing left to add, or too many rounds.
      polyline_fallback(raw, index, dense_step, options, out);
      break;
    }
    index.insert(std::upper_bound(index.begin(), index.end(), best), best);
    out.refinements = round + 1;
  }
  out.min_clearance_m = min_clearance(map, out.samples);
  return out;
}

void SpeedProfileOptions::validate() const {
  require(std::isfinite(max_speed) && max_speed > 0.0, "speed profile: max speed must be > 0");
  require(std::isfinite(max_accel) && max_accel > 0.0, "speed profile: max accel must be > 0");
  require(std::isfinite(max_lateral_accel) && max_lateral_accel > 0.0,
          "speed profile: max lateral accel must be > 0");
}

TimedPath::TimedPath(const SmoothPath& path, const SpeedProfileOptions& options)
    : poses_(path.samples), curvature_(path.curvature) {
  options.validate();
  require(!poses_.empty() && curvature_.size() == poses_.size(),
          "timed path: samples and curvature must be non-empty and of equal length");
  const std::size_t n = poses_.size();
  s_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    s_[i] = s_[i - 1] + std::hypot(poses_[i].x - poses_[i - 1].x, poses_[i].y - poses_[i - 1].y);
  }
  speeds_.assign(n, options.max_speed);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = std::abs(curvature_[i]);
    if (k > 1e-9) speeds_[i] = std::min(speeds_[i], std::sqrt(options.max_lateral_accel / k));
  }
  speeds_.front() = speeds_.back() = 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    speeds_[i] = std::min(speeds_[i], std::sqrt(speeds_[i - 1] * speeds_[i - 1] +
                                                2.0 * options.max_accel * (s_[i] - s_[i - 1])));
  }
  for (std::size_t i = n - 1; i-- > 0;) {
    speeds_[i] = std::min(speeds_[i], std::sqrt(speeds_[i + 1] * speeds_[i + 1] +
                                                2.0 * options.max_accel * (s_[i + 1] - s_[i])));
  }
  times_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const double v = 0.5 * (speeds_[i] + speeds_[i - 1]);
    times_[i] = times_[i - 1] + (v > 0.0 ? (s_[i] - s_[i - 1]) / v : 0.0);
  }
}

ReferenceState TimedPath::at(double t) const {
  if (!(t > 0.0)) return {poses_.front(), 0.0, 0.0, 0.0};
  if (t >= times_.back()) return {poses_.back(), 0.0, 0.0, s_.back()};
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) -
                                                 times_.begin());  // times_[i-1] <= t
  const double span = times_[i] - times_[i - 1];
  const double a = span > 0.0 ? (t - times_[i - 1]) / span : 0.0;
  const Pose2 &p0 = poses_[i - 1], &p1 = poses_[i];
  ReferenceState r;
  r.pose = {p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y),
            wrap_angle(p0.theta + a * wrap_angle(p1.theta - p0.theta))};
  r.v = speeds_[i - 1] + a * (speeds_[i] - speeds_[i - 1]);
  r.omega = (curvature_[i - 1] + a * (curvature_[i] - curvature_[i - 1])) * r.v;
  r.s = s_[i - 1] + a * (s_[i] - s_[i - 1]);
  return r;
}

}  // namespace visnav::planning
