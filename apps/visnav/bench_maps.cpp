// `visnav bench` section "maps": the maps of the stereo mapping system against the simulator's
// true map. The local grid of one rendered pair (sim/stereo_benchmark.hpp, flat and sloped
// ground: the mapper's chain and the same grid from the true disparity, its ceiling), and, full
// mode only, the global map of the `stereo-mapping` drive (20 m, 263 frames: too slow for
// --quick, whose value is null with the reason).
#include <cmath>

#include "bench_section.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/sim/stereo_benchmark.hpp"

namespace visnav::cli {
namespace {

nlohmann::json score_json(const sim::OccupiedScore& s) {
  return {{"occupied_iou", s.iou},
          {"free_iou", s.free_iou},
          {"true_positive", s.true_positive},
          {"false_positive", s.false_positive},
          {"false_positive_next_to_true", s.false_positive_next_to},
          {"false_negative", s.false_negative}};
}

nlohmann::json maps_section(bool quick) {
  nlohmann::json out;
  for (const auto& [name, slope] : {std::pair{"flat", 0.0}, std::pair{"sloped", 0.12}}) {
    nlohmann::json g;
    const auto t0 = SteadyClock::now();
    const sim::LocalGridBenchmark b = sim::run_local_grid_benchmark(slope);
    g["plane_found"] = b.plane_found;
    g["slope"] = slope;
    g["estimate"] = score_json(b.estimate);
    g["true_disparity"] = score_json(b.true_disparity);
    g["plane_height_error_m"] = b.plane_height_error_m;
    g["plane_tilt_error_deg"] = b.plane_tilt_error_rad * 180.0 / M_PI;
    g["ms"] = ms_since(t0);
    out["local_grid"][name] = g;
  }
  if (quick) {
    out["global_map"] = {{"skipped",
                          "the 20 m stereo-mapping drive takes about a minute: full "
                          "bench only"}};
    return out;
  }
  const runtime::Scenario s = runtime::load_scenario("stereo-mapping", {"run.video=false"});
  runtime::RunScenarioOptions o;
  o.write_outputs = false;
  const nlohmann::json m = runtime::run_scenario(s, o).metrics;
  out["global_map"] = m["stereo"]["map"];
  out["global_map"]["scenario"] = s.name;
  out["global_map"]["success"] = m["success"];
  out["global_map"]["frames"] = m["stereo"]["frames"];
  // The same map on the cells its cameras could see (occlusion-aware truth; not a goal).
  out["global_map"]["seen"] = m["stereo"]["map_seen"];
  return out;
}

const bool registered = register_bench_section("maps", maps_section);

}  // namespace
}  // namespace visnav::cli
