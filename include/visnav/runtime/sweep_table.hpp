#pragma once
// The whole table (issue 24): every system's sweep over the starts a user would try (each
// built-in scenario with a `sweep:` section), clean and with the standard fault profile, as one
// folder: DIR/<scenario>/clean/ and DIR/<scenario>/faults/ (each a `visnav sweep` folder) and
// DIR/table.json + DIR/table.md (system, domain, N, rate, Wilson interval, median / p90 of each
// check's measured value, the same with faults). Shards of it (`shard` of `shards` in every
// sweep) merge into exactly the unsharded table.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "visnav/runtime/sweep.hpp"

namespace visnav::runtime {

/// The fault profile of the table's fault sweeps (sim::standard_fault_profile()).
inline constexpr const char* kFaultProfile = "standard";

/// The built-in scenarios with a `sweep:` section, in `visnav scenarios` order: the headline
/// domain of each system.
std::vector<std::string> swept_scenarios();

struct SweepTableOptions {
  /// starts: 0 = each scenario's sweep.starts; seed, shard / shards, jobs, progress, on_run as
  /// for one sweep (overrides apply to every run of every sweep; faults is set per sweep).
  SweepOptions sweep;
  int fault_starts = 0;  ///< starts with faults on; 0: half the clean sweep's (at least 1)
  bool clean = true;     ///< run the clean sweeps
  bool faults = true;    ///< run the sweeps with the standard fault profile
  std::vector<std::string> scenarios;  ///< empty: swept_scenarios()
  /// Called after each sweep with its scenario, profile ("clean" / "faults") and summary.
  std::function<void(const std::string&, const std::string&, const nlohmann::json&)> on_sweep;
};

/// Runs the sweeps into `dir` and writes its table; returns table.json's content. An interrupted
/// sweep stops the table; where `dir` already holds that sweep, the partial one is written beside
/// it (`<profile>.interrupted/`) and the table keeps the whole one. A bad scenario
/// is a visnav::Error before any run (every scenario is loaded first).
nlohmann::json run_sweep_table(const std::string& dir, const SweepTableOptions& options);

/// Merges the folders of the shards of one sweep table into `out` (each scenario and profile
/// with merge_sweeps) and writes its table; `complete`: every start of every sweep is present.
nlohmann::json merge_sweep_tables(const std::vector<std::string>& dirs, const std::string& out,
                                  bool* complete = nullptr);

/// The table of every sweep found in `dir` (DIR/<scenario>/<profile>/summary.json: a later
/// `--only` run adds or replaces its rows), the built-in swept scenarios first in their order;
/// writes dir/table.json and dir/table.md.
nlohmann::json write_sweep_table(const std::string& dir);

/// table.md: one row per scenario (see the header comment).
std::string sweep_table_markdown(const nlohmann::json& table);

}  // namespace visnav::runtime
