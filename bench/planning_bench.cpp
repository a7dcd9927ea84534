// Planning for stereo exploration (docs/stereo-navigation.md, "Planning"): A* with clearance on a
// 1000 x 1000 grid with 20 % obstacles against a textbook A* (binary heap, fresh buffers, no
// tie-breaking) in the same run, and the costmap (exact distance transform + inflation) against
// OpenCV's distanceTransform alone.
#include <benchmark/benchmark.h>

#include <numbers>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <random>

#include "visnav/planning/grid_planner.hpp"

namespace {

using namespace visnav;

// Obstacles as random discs and boxes until 20 % of the cells are occupied; corners kept free.
const mapping::Grid& grid1000() {
  static const mapping::Grid g = [] {
    mapping::Grid m;
    m.geometry = {0.05, {0.0, 0.0}, 1000, 1000};
    m.cells = cv::Mat(1000, 1000, CV_8U, cv::Scalar(mapping::kFree));
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pos(0, 999), size(3, 25);
    while (cv::countNonZero(m.cells == mapping::kOccupied) < 200000) {
      const cv::Point p(pos(rng), pos(rng));
      if (rng() % 2) {
        cv::circle(m.cells, p, size(rng), cv::Scalar(mapping::kOccupied), cv::FILLED);
      } else {
        cv::rectangle(m.cells, p, p + cv::Point(size(rng), size(rng)), cv::Scalar(mapping::kOccupied),
                      cv::FILLED);
      }
    }
    m.cells(cv::Rect(0, 0, 40, 40)).setTo(mapping::kFree);
    m.cells(cv::Rect(960, 960, 40, 40)).setTo(mapping::kFree);
    return m;
  }();
  return g;
}

const planning::Costmap& costmap1000() {
  static const planning::Costmap c = planning::build_costmap(grid1000(), {0.15, 3.0, true});
  return c;
}

const Eigen::Vector2d kStart{0.5, 0.5}, kGoal{49.5, 49.5};

// The textbook version: same move model and costs, everything allocated per call.
double textbook_astar(const planning::Costmap& m, double weight, int* expanded = nullptr) {
  const int rows = m.geometry.rows, cols = m.geometry.cols;
  const double res = m.geometry.resolution_m;
  int sr, sc, gr, gc;
  m.geometry.cell_of(kStart, sr, sc);
  m.geometry.cell_of(kGoal, gr, gc);
  std::vector<double> g(rows * cols, std::numeric_limits<double>::infinity());
  std::vector<int> parent(rows * cols, -1);
  std::vector<bool> closed(rows * cols, false);
  auto h = [&](int r, int c) {
    const int dr = std::abs(r - gr), dc = std::abs(c - gc);
    return res * (std::max(dr, dc) + (std::numbers::sqrt2 - 1.0) * std::min(dr, dc));
  };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  g[sr * cols + sc] = 0.0;
  open.push({h(sr, sc), sr * cols + sc});
  while (!open.empty()) {
    const int u = open.top().second;
    open.pop();
    if (closed[u]) continue;
    closed[u] = true;
    if (expanded) ++*expanded;
    if (u == gr * cols + gc) return g[u];
    const int r = u / cols, c = u % cols;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int nr = r + dr, nc = c + dc;
        if ((dr == 0 && dc == 0) || nr < 0 || nc < 0 || nr >= rows || nc >= cols) continue;
        if (!m.allowed(nr, nc) || closed[nr * cols + nc]) continue;
        if (dr && dc && (!m.allowed(r, nc) || !m.allowed(nr, c))) continue;
        const double step = (dr && dc ? std::numbers::sqrt2 : 1.0) * res *
                            (1.0 + weight / 252.0 * m.cost.at<std::uint8_t>(nr, nc));
        if (g[u] + step < g[nr * cols + nc]) {
          g[nr * cols + nc] = g[u] + step;
          parent[nr * cols + nc] = u;
          open.push({g[u] + step + h(nr, nc), nr * cols + nc});
        }
      }
    }
  }
  return -1.0;
}

void BM_AStarOurs(benchmark::State& state) {
  const planning::Costmap& m = costmap1000();
  planning::GridPlanner planner({static_cast<double>(state.range(0)), 0.0});
  planning::GridPath p;
  for (auto _ : state) {
    p = planner.plan(m, kStart, kGoal);
    benchmark::DoNotOptimize(p.cost);
  }
  if (p.status != planning::PlanStatus::kFound) state.SkipWithError("no path");
  state.counters["length_m"] = p.length_m;
  state.counters["expanded"] = p.expanded;
}
BENCHMARK(BM_AStarOurs)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_AStarTextbook(benchmark::State& state) {
  const planning::Costmap& m = costmap1000();
  double cost = 0.0;
  for (auto _ : state) {
    cost = textbook_astar(m, static_cast<double>(state.range(0)));
    benchmark::DoNotOptimize(cost);
  }
  if (cost < 0.0) state.SkipWithError("no path");
  int expanded = 0;
  textbook_astar(m, static_cast<double>(state.range(0)), &expanded);
  state.counters["cost"] = cost;
  state.counters["expanded"] = expanded;
}
BENCHMARK(BM_AStarTextbook)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CostmapOurs(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(planning::build_costmap(grid1000(), {0.15, 3.0, true}));
}
BENCHMARK(BM_CostmapOurs)->Unit(benchmark::kMillisecond);

void BM_OpenCvDistanceTransformOnly(benchmark::State& state) {
  const cv::Mat free = grid1000().cells != mapping::kOccupied;
  cv::Mat d;
  for (auto _ : state) {
    cv::distanceTransform(free, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    benchmark::DoNotOptimize(d.data);
  }
}
BENCHMARK(BM_OpenCvDistanceTransformOnly)->Unit(benchmark::kMillisecond);

}  // namespace
