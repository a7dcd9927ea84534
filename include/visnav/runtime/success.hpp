#pragma once
// How a run's success is judged, in one place: a system's metrics() lists its checks, each a
// condition on what the simulator's truth (or the run) measured, with its limit; the run is a
// success when every check passes. metrics.json holds `success` and `checks` (each check's name,
// value, limit, rule and verdict), so a reader sees why a run counted or not.
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace visnav::runtime {

struct SuccessCheck {
  enum class Rule {
    kAtMost,  ///< value <= limit
    kAtLeast, ///< value >= limit
    kHolds,   ///< a condition (value 1 or 0; no limit)
  };
  std::string name;  ///< what is measured, with its unit: "position_error_m"
  double value = std::numeric_limits<double>::quiet_NaN();  ///< NaN: not measured (fails)
  double limit = std::numeric_limits<double>::quiet_NaN();
  Rule rule = Rule::kHolds;

  bool passed() const;
};

/// value <= limit (a NaN value fails).
SuccessCheck at_most(std::string name, double value, double limit);
/// value >= limit (a NaN value fails).
SuccessCheck at_least(std::string name, double value, double limit);
/// A condition that must hold (e.g. the controller converged).
SuccessCheck holds(std::string name, bool condition);

/// Every check passed (false without checks).
bool all_passed(const std::vector<SuccessCheck>& checks);
/// Writes metrics["success"] and metrics["checks"] from `checks`.
void judge_success(nlohmann::json& metrics, const std::vector<SuccessCheck>& checks);

}  // namespace visnav::runtime
