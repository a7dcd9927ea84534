#pragma once
// `visnav bench` is assembled from sections that register themselves (renderer, loop, two-view,
// stereo...). Each returns a JSON object of medians and ratios measured in this process.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "visnav/core/stage_clock.hpp"
#include "visnav/core/stats.hpp"

namespace visnav::cli {

struct BenchSection {
  std::string name;
  /// quick = true for a short run (tests use it); false for the full measurement.
  std::function<nlohmann::json(bool quick)> run;
};

inline std::vector<BenchSection>& bench_registry() {
  static std::vector<BenchSection> registry;
  return registry;
}

inline bool register_bench_section(std::string name, std::function<nlohmann::json(bool)> run) {
  bench_registry().push_back({std::move(name), std::move(run)});
  return true;
}

/// Median wall time of `reps` calls of `f`, milliseconds.
inline double median_ms(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = SteadyClock::now();
    f();
    t.push_back(ms_since(t0));
  }
  return median(t);
}

/// Median wall and process CPU time (every thread) of `reps` calls of `f`, milliseconds: on a
/// shared machine the CPU time is the steadier measure of a multi-threaded call's cost.
struct WallAndCpuMs {
  double wall = 0.0, cpu = 0.0;
};
inline WallAndCpuMs median_wall_and_cpu_ms(int reps, const std::function<void()>& f) {
  std::vector<double> wall, cpu;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = SteadyClock::now();
    const double c0 = core::process_cpu_ms();
    f();
    cpu.push_back(core::process_cpu_ms() - c0);
    wall.push_back(ms_since(t0));
  }
  return {median(wall), median(cpu)};
}

/// Issue 15's goals from the sections' results: {id: {measure, value, goal, comparison, unit,
/// ratio = value / goal, met}}; value, ratio and met are null where no section measured it.
nlohmann::json bench_goals(const nlohmann::json& sections);
/// The goals as a table on stdout.
void print_goals(const nlohmann::json& goals);

}  // namespace visnav::cli
