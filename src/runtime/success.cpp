#include "visnav/runtime/success.hpp"

#include <cmath>

namespace visnav::runtime {

bool SuccessCheck::passed() const {
  switch (rule) {
    case Rule::kAtMost:
      return value <= limit;  // false for NaN
    case Rule::kAtLeast:
      return value >= limit;  // false for NaN
    case Rule::kHolds:
      return value == 1.0;
  }
  return false;
}

SuccessCheck at_most(std::string name, double value, double limit) {
  return {std::move(name), value, limit, SuccessCheck::Rule::kAtMost};
}

SuccessCheck at_least(std::string name, double value, double limit) {
  return {std::move(name), value, limit, SuccessCheck::Rule::kAtLeast};
}

SuccessCheck holds(std::string name, bool condition) {
  return {std::move(name), condition ? 1.0 : 0.0, std::numeric_limits<double>::quiet_NaN(),
          SuccessCheck::Rule::kHolds};
}

bool all_passed(const std::vector<SuccessCheck>& checks) {
  if (checks.empty()) return false;
  for (const auto& c : checks)
    if (!c.passed()) return false;
  return true;
}

void judge_success(nlohmann::json& metrics, const std::vector<SuccessCheck>& checks) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : checks) {
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    list.push_back({{"name", c.name},
                    {"value", c.rule == SuccessCheck::Rule::kHolds ? nlohmann::json(c.value == 1.0)
                                                                   : number(c.value)},
                    {"limit", number(c.limit)},
                    {"rule", c.rule == SuccessCheck::Rule::kAtMost    ? "<="
                             : c.rule == SuccessCheck::Rule::kAtLeast ? ">="
                                                                      : "holds"},
                    {"passed", c.passed()}});
  }
  metrics["success"] = all_passed(checks);
  metrics["checks"] = std::move(list);
}

}  // namespace visnav::runtime
