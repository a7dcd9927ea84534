#pragma once
// `visnav bench` is assembled from sections that register themselves (renderer, loop, two-view,
// stereo...). Each returns a JSON object of medians and ratios measured in this process.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

/// Issue 15's goals from the sections' results: {id: {measure, value, goal, comparison, unit,
/// ratio = value / goal, met}}; value, ratio and met are null where no section measured it.
nlohmann::json bench_goals(const nlohmann::json& sections);
/// The goals as a table on stdout.
void print_goals(const nlohmann::json& goals);

}  // namespace visnav::cli
