#include "visnav/planning/frontiers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::planning {

void FrontierOptions::validate() const {
  require(min_cells >= 1, "frontiers: min_cells must be >= 1, got {}", min_cells);
  for (const auto& [name, v] : {std::pair{"min_goal_distance_m", min_goal_distance_m},
                                {"gain_weight", gain_weight},
                                {"blacklist_radius_m", blacklist_radius_m},
                                {"goal_tolerance_m", goal_tolerance_m},
                                {"progress_m", progress_m}}) {
    require(std::isfinite(v) && v >= 0.0, "frontiers: {} must be >= 0, got {}", name, v);
  }
  require(std::isfinite(progress_timeout_s) && progress_timeout_s > 0.0,
          "frontiers: progress_timeout_s must be > 0, got {}", progress_timeout_s);
}

std::string_view to_string(FrontierStatus s) {
  switch (s) {
    case FrontierStatus::kChosen:
      return "chosen";
    case FrontierStatus::kExplored:
      return "explored";
    case FrontierStatus::kUnreachable:
      return "unreachable";
  }
  return "?";
}

std::vector<Frontier> find_frontiers(const mapping::Grid& grid, const Costmap& costmap,
                                     const FrontierOptions& options) {
  options.validate();
  const int rows = grid.cells.rows, cols = grid.cells.cols;
  require(grid.cells.type() == CV_8U && costmap.cost.size() == grid.cells.size(),
          "frontiers: the grid and the costmap differ in size");
  cv::Mat mask(rows, cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* row = grid.cells.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) {
      if (row[c] != mapping::kFree) continue;
      const bool unknown_next = (c > 0 && row[c - 1] == mapping::kUnknown) ||
                                (c + 1 < cols && row[c + 1] == mapping::kUnknown) ||
                                (r > 0 && grid.cells.at<std::uint8_t>(r - 1, c) == mapping::kUnknown) ||
                                (r + 1 < rows && grid.cells.at<std::uint8_t>(r + 1, c) == mapping::kUnknown);
      if (unknown_next) mask.at<std::uint8_t>(r, c) = 1;
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Frontier> out;
  std::vector<int> slot(n, -1);
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) < options.min_cells) continue;
    slot[k] = static_cast<int>(out.size());
    out.emplace_back();
  }
  for (int r = 0; r < rows; ++r) {
    const int* l = labels.ptr<int>(r);
    for (int c = 0; c < cols; ++c) {
      if (l[c] > 0 && slot[l[c]] >= 0) out[slot[l[c]]].cells.push_back({r, c});
    }
  }
  const double res = grid.geometry.resolution_m;
  for (Frontier& f : out) {
    for (const Eigen::Vector2i& cell : f.cells) f.centroid += grid.geometry.cell_centre(cell.x(), cell.y());
    f.centroid /= static_cast<double>(f.cells.size());
    f.length_m = res * static_cast<double>(f.cells.size());
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2i& cell : f.cells) {
      if (!costmap.allowed(cell.x(), cell.y())) continue;
      const Eigen::Vector2d p = grid.geometry.cell_centre(cell.x(), cell.y());
      if ((p - f.centroid).squaredNorm() < best) {
        best = (p - f.centroid).squaredNorm();
        f.goal = p;
        f.has_goal = true;
      }
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Frontier& a, const Frontier& b) { return a.cells.size() > b.cells.size(); });
  return out;
}

FrontierChoice choose_frontier(const mapping::Grid& grid, const Costmap& costmap,
                               const Eigen::Vector2d& robot,
                               const std::vector<Eigen::Vector2d>& blacklist, GridPlanner& planner,
                               const FrontierOptions& options) {
  FrontierChoice out;
  const std::vector<Frontier> frontiers = find_frontiers(grid, costmap, options);
  out.frontiers = static_cast<int>(frontiers.size());
  if (frontiers.empty()) return out;  // kExplored
  out.status = FrontierStatus::kUnreachable;
  double best = std::numeric_limits<double>::infinity();
  for (const Frontier& f : frontiers) {
    if (!f.has_goal) {
      ++out.unreachable;
      continue;
    }
    if ((f.goal - robot).norm() < options.min_goal_distance_m) {
      ++out.too_close;
      continue;
    }
    const bool banned = std::any_of(blacklist.begin(), blacklist.end(), [&](const Eigen::Vector2d& b) {
      return (b - f.goal).norm() <= options.blacklist_radius_m;
    });
    if (banned) {
      ++out.blacklisted;
      continue;
    }
    // A cheap bound first: no path is shorter than the straight line.
    if ((f.goal - robot).norm() - options.gain_weight * f.length_m >= best) continue;
    GridPath path = planner.plan(costmap, robot, f.goal);
    if (path.status != PlanStatus::kFound) {
      ++out.unreachable;
      continue;
    }
    const double score = path.length_m - options.gain_weight * f.length_m;
    if (score < best) {
      best = score;
      out.status = FrontierStatus::kChosen;
      out.frontier = f;
      out.path = std::move(path);
      out.score = score;
    }
  }
  return out;
}

FrontierExplorer::FrontierExplorer(FrontierOptions options, AStarOptions planner)
    : options_(options), planner_(planner) {
  options_.validate();
}

FrontierChoice FrontierExplorer::update(double t, const mapping::Grid& grid, const Costmap& costmap,
                                        const Eigen::Vector2d& robot, bool replan) {
  if (has_goal_) {
    const double d = (goal_ - robot).norm();
    if (d <= options_.goal_tolerance_m) {
      has_goal_ = false;  // reached: look for the next frontier
    } else if (d < best_distance_ - options_.progress_m) {
      best_distance_ = d;
      progress_time_ = t;
    } else if (t - progress_time_ > options_.progress_timeout_s) {
      blacklist_.push_back(goal_);  // no progress: never again
      has_goal_ = false;
    }
  }
  if (has_goal_ && !replan) {
    // Keep the goal while it is still (near) a frontier and reachable on the new map.
    const std::vector<Frontier> frontiers = find_frontiers(grid, costmap, options_);
    const Frontier* still = nullptr;
    for (const Frontier& f : frontiers) {
      for (const Eigen::Vector2i& cell : f.cells) {
        if ((grid.geometry.cell_centre(cell.x(), cell.y()) - goal_).norm() <=
            options_.blacklist_radius_m) {
          still = &f;
          break;
        }
      }
      if (still) break;
    }
    if (still) {
      GridPath path = planner_.plan(costmap, robot, goal_);
      if (path.status == PlanStatus::kFound) {
        FrontierChoice keep;
        keep.status = FrontierStatus::kChosen;
        keep.frontier = *still;
        keep.frontiers = static_cast<int>(frontiers.size());
        keep.path = std::move(path);
        return keep;
      }
      blacklist_.push_back(goal_);  // became unreachable
    }
    has_goal_ = false;
  }
  FrontierChoice choice = choose_frontier(grid, costmap, robot, blacklist_, planner_, options_);
  has_goal_ = choice.status == FrontierStatus::kChosen;
  if (has_goal_) {
    goal_ = choice.frontier.goal;
    best_distance_ = (goal_ - robot).norm();
    progress_time_ = t;
  }
  return choice;
}

}  // namespace visnav::planning
