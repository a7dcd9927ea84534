// Planning for stereo exploration (docs/stereo-navigation.md, "Performance"): A* with clearance on
// a 1000 x 1000 grid with 20 % obstacles against a textbook A* (binary heap, fresh buffers, no
// tie-breaking) in the same run, the costmap (exact distance transform + inflation) against
// OpenCV's distanceTransform alone, and the costmap's update for one new local grid.
// `visnav bench` measures the same (apps/visnav/bench_planning.cpp) for its goals.
#include <benchmark/benchmark.h>

#include "planning_grid.hpp"

namespace {

using namespace visnav;
using bench_planning::costmap_options;
using bench_planning::grid1000;

const planning::Costmap& costmap1000() {
  static const planning::Costmap c = planning::build_costmap(grid1000(), costmap_options());
  return c;
}

void BM_AStarOurs(benchmark::State& state) {
  const planning::Costmap& m = costmap1000();
  planning::GridPlanner planner({static_cast<double>(state.range(0)), 0.0});
  planning::GridPath p;
  for (auto _ : state) {
    p = planner.plan(m, bench_planning::kStart, bench_planning::kGoal);
    benchmark::DoNotOptimize(p.cost);
  }
  if (p.status != planning::PlanStatus::kFound) state.SkipWithError("no path");
  state.counters["cost"] = p.cost;
  state.counters["expanded"] = p.expanded;
}
BENCHMARK(BM_AStarOurs)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_AStarTextbook(benchmark::State& state) {
  const planning::Costmap& m = costmap1000();
  double cost = 0.0;
  for (auto _ : state) {
    cost = bench_planning::textbook_astar(m, static_cast<double>(state.range(0)));
    benchmark::DoNotOptimize(cost);
  }
  if (cost < 0.0) state.SkipWithError("no path");
  int expanded = 0;
  bench_planning::textbook_astar(m, static_cast<double>(state.range(0)), &expanded);
  state.counters["cost"] = cost;
  state.counters["expanded"] = expanded;
}
BENCHMARK(BM_AStarTextbook)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CostmapOurs(benchmark::State& state) {
  planning::Costmap m;
  for (auto _ : state) {
    planning::build_costmap(grid1000(), costmap_options(), m);
    benchmark::DoNotOptimize(m.cost.data);
  }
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

// One new local grid, alternately fused in and taken out again, so every update changes cells.
void BM_CostmapUpdate(benchmark::State& state) {
  const bench_planning::LocalUpdate& u = bench_planning::local_update();
  planning::Costmap m = planning::build_costmap(u.before, costmap_options());
  bool fused = false;
  for (auto _ : state) {
    fused = !fused;
    planning::update_costmap(m, fused ? u.after : u.before, u.changed);
    benchmark::DoNotOptimize(m.cost.data);
  }
}
BENCHMARK(BM_CostmapUpdate)->Unit(benchmark::kMillisecond);

}  // namespace
