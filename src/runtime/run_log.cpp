#include "visnav/runtime/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "visnav/core/stats.hpp"

namespace visnav::runtime {

void RunLog::add(const StepRecord& rec, const robot::DiffDriveParams& drive) {
  t.push_back(rec.t);
  truth.push_back(rec.true_pose.value_or(rec.odometry));
  odometry.push_back(rec.odometry);
  desired.push_back(rec.desired);
  commanded.push_back(rec.commanded);
  wheels.push_back(robot::to_wheel_speeds(rec.commanded, drive));
  phase.emplace_back(rec.control ? rec.control->phase : std::string_view());
  valid.push_back(rec.observation && rec.observation->valid);
  points.push_back(rec.observation && rec.observation->valid ? rec.observation->points
                                                             : std::vector<Eigen::Vector2d>{});
  std::map<std::string, double> diag;
  if (rec.observation)
    for (const auto& [k, v] : rec.observation->diagnostics) diag[k] = v;
  if (rec.control)
    for (const auto& [k, v] : rec.control->diagnostics) diag[k] = v;
  const auto fe = diag.find("feature_error_px");
  feature_error_px.push_back(
      fe != diag.end() && valid.back() ? fe->second : std::numeric_limits<double>::quiet_NaN());
  diagnostics.push_back(std::move(diag));
  double total = 0;
  for (const auto& [name, ms] : rec.stage_ms) {
    stage_ms[name].push_back(ms);
    total += ms;
  }
  frame_ms.push_back(total);
  for (const auto& [name, ms] : rec.stage_cpu_ms) stage_cpu_ms[name].push_back(ms);
}

double path_length(const RunLog& log) {
  double len = 0;
  for (std::size_t i = 1; i < log.truth.size(); ++i)
    len += geometry::position_distance(log.truth[i - 1], log.truth[i]);
  return len;
}

nlohmann::json timing_json(const RunLog& log) {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, ms] : log.stage_ms)
    stages[name] = {{"median_ms", median(ms)}, {"p99_ms", percentile(ms, 99)}};
  for (const auto& [name, ms] : log.stage_cpu_ms) {
    stages[name]["cpu_median_ms"] = median(ms);
    stages[name]["cpu_p99_ms"] = percentile(ms, 99);
  }
  return {{"frame_ms_median", median(log.frame_ms)},
          {"frame_ms_p99", percentile(log.frame_ms, 99)},
          {"stages", stages}};
}

}  // namespace visnav::runtime
