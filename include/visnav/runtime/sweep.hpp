#pragma once
// Monte-Carlo sweeps: a scenario run from many starts (random in a domain, or on a grid), each a
// full simulated run with its own seed, summarised as a success rate with its 95 % Wilson
// interval, quantiles of the final errors and the failure reasons. Sweeps shard (`shard` of
// `shards`: start k belongs to shard k % shards + 1) and shards merge into exactly the unsharded
// sweep, so a sweep spreads over cores, hosts (GNU parallel) or a Slurm job array.
#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "visnav/geometry/pose2.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::runtime {

/// Starts x in [x0, x1], y in [y0, y1] (m), heading in [th0, th1] (degrees), world frame.
struct SweepDomain {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, th0_deg = 0, th1_deg = 0;
};
/// "x0:x1,y0:y1,th0:th1"; visnav::Error naming the text otherwise.
SweepDomain parse_sweep_domain(const std::string& text);

struct SweepOptions {
  int starts = 0;  ///< random starts (ignored with a grid); 0: the scenario's sweep.starts
  /// Grid of nx * ny * nth starts over the domain (cell centres) instead of random ones.
  std::optional<std::array<int, 3>> grid;
  /// Default: the scenario's `sweep:` domain, else its start +-1 m in x and y, +-10 deg.
  std::optional<SweepDomain> domain;
  std::uint64_t seed = 1;              ///< draws the starts; run k uses run.seed = seed + k
  std::vector<std::string> overrides;  ///< --set for every run
  /// A fault profile for every run (`--faults standard`; sim::fault_profiles()), empty: none.
  /// Applied as the override faults.profile=NAME, so a failure's scenario file carries it.
  std::string faults;
  /// `overrides` and the fault profile's: what every run is given before its start.
  std::vector<std::string> run_overrides() const;
  /// Where what the starts share is written (SystemInfo::share, e.g. the visual map's map.yml;
  /// the CLI gives its --out folder); empty: a new folder under the system's temporary one.
  std::string shared_dir;
  int shard = 1;                       ///< 1-based: this process runs shard `shard` of `shards`
  int shards = 1;
  int jobs = 0;  ///< runs in parallel (threads); 0 = the machine's hardware threads
  /// Called after each run (runs done, runs in this shard), from the worker threads (serialised).
  std::function<void(int, int)> progress;
  /// Called with each run's record as it finishes (completion order), serialised like progress.
  std::function<void(const nlohmann::json&)> on_run;
  /// Runs one start's scenario and returns its metrics.json; empty: run_scenario without outputs.
  /// (A Python controller's sweep steps its own runs; it is not thread-safe, so jobs = 1.)
  std::function<nlohmann::json(const Scenario&)> run;
};

/// One start of a sweep: its index among all starts, pose and run seed.
struct SweepStart {
  int index = 0;
  geometry::Pose2 pose;
  int seed = 1;
  /// The overrides that make the scenario run this start (with SweepOptions::overrides first).
  std::vector<std::string> overrides(const std::vector<std::string>& base) const;
};

/// All starts of the sweep (before sharding), deterministic in the options.
std::vector<SweepStart> sweep_starts(const std::string& scenario, const SweepOptions& options);

struct SweepResult {
  nlohmann::json sweep;  ///< what was swept: scenario, seed, starts, domain, faults, shards
  std::vector<nlohmann::json> runs;  ///< one record per run, by start index
  nlohmann::json summary;            ///< summarize_sweep(runs) with `sweep`
};

/// Runs this shard's starts. Bad scenario input is a visnav::Error before any run; an error
/// inside one run is recorded as that run's failure (reason "error: ..."). A system that shares
/// work between its starts (SystemInfo::share) does it first, once; its overrides go to every
/// run (and so into each failure's scenario) and into the sweep record's `shared`.
SweepResult run_sweep(const std::string& scenario, const SweepOptions& options);

/// Success rate, Wilson interval, error quantiles, reasons (deterministic in the runs) and the
/// timing medians (not: they differ from machine to machine).
nlohmann::json summarize_sweep(const nlohmann::json& sweep,
                               const std::vector<nlohmann::json>& runs);

/// The 95 % Wilson score interval of a binomial proportion (z = 1.96).
std::array<double, 2> wilson_interval(int successes, int n, double z = 1.959963984540054);

/// Writes dir/runs.jsonl, dir/summary.json (last), dir/sweep.svg (the starts coloured by
/// outcome) and, for every failed run, dir/failures/<scenario>-start-<k>.yaml reproducing it.
/// (Each run record keeps the overrides that reproduce it.)
void write_sweep(const std::string& dir, const SweepResult& result);

/// Merges the runs.jsonl of shard folders of one sweep; visnav::Error for folders of different
/// sweeps or a start present twice. `complete`: every start of the sweep is present.
SweepResult merge_sweeps(const std::vector<std::string>& dirs, bool* complete = nullptr);

}  // namespace visnav::runtime
