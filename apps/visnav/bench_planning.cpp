// `visnav bench` section "planning": on the 1000 x 1000 benchmark grid (bench/planning_grid.hpp),
// A* with clearance against the textbook A*, the costmap against cv::distanceTransform alone,
// and the costmap's update for one new local grid against a full rebuild. Wall-clock medians,
// the candidates interleaved round by round so that ours and its reference share machine state.
#include <opencv2/core/utility.hpp>

#include "../../bench/planning_grid.hpp"
#include "bench_section.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/core/stats.hpp"

namespace visnav::cli {
namespace {

template <class F>
double time_ms(F&& f) {
  const auto t0 = SteadyClock::now();
  f();
  return ms_since(t0);
}

nlohmann::json planning_section(bool quick) {
  using namespace bench_planning;
  const planning::CostmapOptions co = costmap_options();
  const planning::Costmap map = planning::build_costmap(grid1000(), co);
  const LocalUpdate& local = local_update();
  const cv::Mat not_occupied = grid1000().cells != mapping::kOccupied;
  planning::Costmap rebuilt, updated = planning::build_costmap(local.before, co);
  cv::Mat dt;
  planning::GridPlanner planners[2] = {planning::GridPlanner({0.0, 0.0}),
                                       planning::GridPlanner({1.0, 0.0})};
  planning::GridPath paths[2];
  double textbook_cost[2] = {0.0, 0.0};
  std::vector<double> ours[2], textbook[2], costmap, transform, update, full;
  planning::CostmapUpdate window;
  bool equal = true;
  const int rounds = quick ? 2 : 21;
  for (int k = 0; k < rounds; ++k) {
    for (int w = 0; w < 2; ++w) {
      ours[w].push_back(time_ms([&] { paths[w] = planners[w].plan(map, kStart, kGoal); }));
      textbook[w].push_back(time_ms([&] { textbook_cost[w] = textbook_astar(map, w); }));
    }
    costmap.push_back(time_ms([&] { planning::build_costmap(grid1000(), co, rebuilt); }));
    transform.push_back(time_ms([&] {
      cv::distanceTransform(not_occupied, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    }));
    // The local grid fused in on even rounds and taken out on odd ones: every update changes
    // cells; each is checked against a full rebuild of the same grid (untimed).
    const mapping::Grid& now = k % 2 ? local.before : local.after;
    update.push_back(time_ms([&] { window = planning::update_costmap(updated, now, local.changed); }));
    full.push_back(time_ms([&] { planning::build_costmap(now, co, rebuilt); }));
    equal = equal && cv::countNonZero(updated.cost != rebuilt.cost) == 0 &&
            cv::countNonZero(updated.distance_m != rebuilt.distance_m) == 0 &&
            cv::countNonZero(updated.unknown != rebuilt.unknown) == 0;
  }
  nlohmann::json out;
  out["grid"] = "1000x1000 cells of 5 cm, 20 % occupied, corner to corner";
  out["clearance_m"] = co.clearance_m;
  out["opencv_threads"] = cv::getNumThreads();
  for (int w = 0; w < 2; ++w) {
    int textbook_expanded = 0;
    textbook_astar(map, w, &textbook_expanded);
    nlohmann::json& a = out[w == 0 ? "astar_weight0" : "astar_weight1"];
    a["ours_ms"] = median(ours[w]);
    a["textbook_ms"] = median(textbook[w]);
    a["ratio_vs_textbook"] = median(ours[w]) / median(textbook[w]);
    a["ours_expanded"] = paths[w].expanded;
    a["textbook_expanded"] = textbook_expanded;
    a["ours_cost"] = paths[w].cost;
    a["textbook_cost"] = textbook_cost[w];
  }
  out["costmap"] = {{"ours_ms", median(costmap)},
                    {"distance_transform_ms", median(transform)},
                    {"ratio_vs_distance_transform", median(costmap) / median(transform)}};
  out["costmap_update"] = {{"ms", median(update)},
                           {"full_rebuild_ms", median(full)},
                           {"changed_cells", local.changed.area()},
                           {"written_cells", window.written.area()},
                           {"recomputed_cells", window.recomputed.area()},
                           {"equal_to_full_rebuild", equal}};
  return out;
}

const bool registered = register_bench_section("planning", planning_section);

}  // namespace
}  // namespace visnav::cli
