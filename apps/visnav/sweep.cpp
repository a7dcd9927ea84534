// `visnav sweep SCENARIO --starts N [--domain x0:x1,y0:y1,th0:th1] [--grid NX,NY,NTH] [--seed S]
//  [--set k=v ...] [--faults standard] [--shard I/K] [--jobs J] --out DIR [--json]` and
// `visnav sweep merge DIR... --out DIR [--json]`, and the whole table (issue 24):
// `visnav sweep --all [--starts N] [--fault-starts M] [--clean-only | --faults-only] [--only NAME]
//  [--shard I/K] --out DIR` and `visnav sweep merge --all DIR... --out DIR`.
#include "visnav/runtime/sweep.hpp"
#include "visnav/runtime/sweep_table.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include "command.hpp"
#include "visnav/core/error.hpp"

namespace visnav::cli {
namespace {

struct SweepArgs {
  std::string scenario, domain, grid, shard = "1/1", out, faults;
  std::vector<std::string> sets, merge_dirs, only;
  int starts = 0, jobs = 0;  // 0: the scenario's sweep.starts
  int fault_starts = 0;      // --all: 0 = half the clean starts
  std::uint64_t seed = 1;
  bool json = false, all = false, clean_only = false, faults_only = false;
};

void print_summary(const nlohmann::json& s, const std::string& out) {
  const auto ci = s["wilson95"];
  const nlohmann::json sweep = s.value("sweep", nlohmann::json::object());
  if (sweep.contains("faults") && sweep["faults"].is_string())
    std::cout << fmt::format("  with the '{}' fault profile\n", sweep["faults"].get<std::string>());
  std::cout << fmt::format(
      "  {} of {} starts succeeded: {:.1f} % (95 % Wilson interval {:.1f}-{:.1f} %)\n",
      s["successes"].get<int>(), s["runs"].get<int>(), 100.0 * s["success_rate"].get<double>(),
      100.0 * ci[0].get<double>(), 100.0 * ci[1].get<double>());
  const auto& p = s["position_error_m"]["successes"];
  if (p.is_object())
    std::cout << fmt::format(
        "  final position error of the successes: median {:.3f} m, p90 {:.3f} m\n",
        p["median"].get<double>(), p["p90"].get<double>());
  for (const auto& [reason, count] : s["failure_reasons"].items())
    std::cout << fmt::format("  {} x {}\n", count.get<int>(), reason);
  std::cout << "  wrote " << out << "/ (runs.jsonl, summary.json, sweep.svg"
            << (s["successes"] != s["runs"] ? ", failures/" : "") << ")\n";
}

/// The options of one sweep (and of each sweep of --all) from the arguments.
runtime::SweepOptions sweep_options(const SweepArgs& a) {
  runtime::SweepOptions o;
  o.starts = a.starts;
  o.seed = a.seed;
  o.overrides = a.sets;
  o.faults = a.faults;
  o.jobs = a.jobs;
  if (!a.domain.empty()) o.domain = runtime::parse_sweep_domain(a.domain);
  if (!a.grid.empty()) {
    int nx = 0, ny = 0, nt = 0;
    char tail = 0;
    require(std::sscanf(a.grid.c_str(), "%d,%d,%d%c", &nx, &ny, &nt, &tail) == 3,
            "--grid '{}': expected NX,NY,NTH", a.grid);
    o.grid = std::array<int, 3>{nx, ny, nt};
  }
  std::smatch m;
  static const std::regex shard_re(R"(^(\d{1,7})/(\d{1,7})$)");
  require(std::regex_match(a.shard, m, shard_re), "--shard '{}': expected I/K", a.shard);
  o.shard = std::stoi(m[1].str());
  o.shards = std::stoi(m[2].str());
  return o;
}

int sweep_command(const SweepArgs& a) {
  require(!a.out.empty(), "sweep: --out DIR is required");
  runtime::SweepOptions o = sweep_options(a);
  o.shared_dir = a.out;
  stop_runs_on_signals();
  const bool tty = isatty(STDOUT_FILENO) && !a.json;
  if (tty)
    o.progress = [](int done, int total) {
      std::fprintf(stdout, "\r  [%-30s] %d/%d", std::string(30 * done / total, '#').c_str(), done,
                   total);
      std::fflush(stdout);
    };
  // A long sweep shows its runs as they finish (completion order) in runs.partial.jsonl; the
  // sorted runs.jsonl replaces it at the end.
  // Opened at the first finished run (a sweep that fails to start leaves no folder); no throw
  // from a worker thread: if it cannot be written, write_sweep reports the folder at the end.
  const std::string partial = a.out + "/runs.partial.jsonl";
  std::ofstream partial_out;
  o.on_run = [&](const nlohmann::json& run) {
    if (!partial_out.is_open()) {
      std::error_code dir_ec;
      std::filesystem::create_directories(a.out, dir_ec);
      partial_out.open(partial);
    }
    partial_out << run.dump() << std::endl;
  };
  const runtime::SweepResult r = runtime::run_sweep(a.scenario, o);
  if (tty) std::cout << "\r" << std::string(60, ' ') << "\r";
  runtime::write_sweep(a.out, r);
  partial_out.close();
  std::error_code ec;
  std::filesystem::remove(partial, ec);
  if (a.json)
    std::cout << r.summary.dump(2) << "\n";
  else
    print_summary(r.summary, a.out);
  return 0;
}

void print_table_row(const std::string& scenario, const std::string& profile,
                     const nlohmann::json& s) {
  const auto ci = s["wilson95"];
  std::cout << fmt::format("  {:<24} {:<6} {:>4} of {:<4} {:5.1f} % ({:.1f}-{:.1f} %)\n", scenario,
                           profile, s["successes"].get<int>(), s["runs"].get<int>(),
                           100.0 * s["success_rate"].get<double>(), 100.0 * ci[0].get<double>(),
                           100.0 * ci[1].get<double>());
  std::cout.flush();
}

int table_command(const SweepArgs& a) {
  require(!a.out.empty(), "sweep --all: --out DIR is required");
  require(a.scenario.empty(), "sweep --all runs every swept scenario: give no SCENARIO (--only "
                              "NAME picks some)");
  require(a.domain.empty() && a.grid.empty(),
          "sweep --all: --domain and --grid are per scenario; each scenario's sweep: is used");
  require(!(a.clean_only && a.faults_only), "sweep --all: --clean-only or --faults-only, not both");
  require(a.faults.empty(), "sweep --all: its fault sweeps use the standard profile; no --faults");
  runtime::SweepTableOptions o;
  o.sweep = sweep_options(a);
  o.fault_starts = a.fault_starts;
  o.clean = !a.faults_only;
  o.faults = !a.clean_only;
  o.scenarios = a.only;
  if (!a.json) o.on_sweep = print_table_row;
  stop_runs_on_signals();
  const nlohmann::json table = runtime::run_sweep_table(a.out, o);
  if (a.json)
    std::cout << table.dump(2) << "\n";
  else
    std::cout << "  wrote " << a.out << "/ (table.md, table.json, <scenario>/clean/, "
              << "<scenario>/faults/)\n";
  return 0;
}

int merge_command(const SweepArgs& a) {
  require(!a.out.empty(), "sweep merge: --out DIR is required");
  if (a.all) {
    bool complete = false;
    const nlohmann::json table = runtime::merge_sweep_tables(a.merge_dirs, a.out, &complete);
    if (a.json) std::cout << table.dump(2) << "\n";
    else std::cout << runtime::sweep_table_markdown(table);
    if (!complete) std::cout << "  incomplete: some sweep misses starts\n";
    return complete ? 0 : 1;
  }
  bool complete = false;
  const runtime::SweepResult r = runtime::merge_sweeps(a.merge_dirs, &complete);
  runtime::write_sweep(a.out, r);
  if (a.json) {
    std::cout << r.summary.dump(2) << "\n";
  } else {
    print_summary(r.summary, a.out);
    if (!complete)
      std::cout << fmt::format("  incomplete: {} of {} starts\n", r.runs.size(),
                               r.sweep["starts"].get<std::size_t>());
  }
  return complete ? 0 : 1;
}

const bool registered = register_command(12, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<SweepArgs>();
  auto* sub = app.add_subcommand(
      "sweep", "Run a scenario from many starts: success rate with its 95 % interval");
  sub->add_option("scenario", a->scenario, "Scenario YAML file or built-in name");
  sub->add_option("--starts", a->starts, "Random starts (default: the scenario's sweep.starts)");
  sub->add_option("--domain", a->domain,
                  "Start domain x0:x1,y0:y1,th0:th1 (m, m, deg; default: the scenario's "
                  "sweep: section, else its start +-1 m, +-10 deg)");
  sub->add_option("--grid", a->grid, "Grid NX,NY,NTH over the domain instead of random starts");
  sub->add_option("--seed", a->seed, "Seed of the starts; run k uses run.seed = seed + k");
  sub->add_option("--set", a->sets, "Override a scenario value for every run (repeatable)");
  sub->add_option("--faults", a->faults,
                  "Run every start with this fault profile (standard: README.md, Faults)");
  sub->add_option("--shard", a->shard, "Run shard I of K (start k is in shard k % K + 1)");
  sub->add_option("--jobs", a->jobs, "Runs in parallel (default: all hardware threads)");
  sub->add_option("--out", a->out, "Sweep folder");
  sub->add_flag("--json", a->json, "Print summary.json");
  sub->add_flag("--all", a->all,
                "Every swept built-in scenario, clean and with the standard fault profile: "
                "writes DIR/table.md (the README's table)");
  sub->add_option("--fault-starts", a->fault_starts,
                  "--all: starts with faults on (default: half the clean starts)");
  sub->add_flag("--clean-only", a->clean_only, "--all: only the clean sweeps");
  sub->add_flag("--faults-only", a->faults_only, "--all: only the sweeps with faults");
  sub->add_option("--only", a->only, "--all: only these scenarios (repeatable)");
  auto* merge = sub->add_subcommand("merge", "Merge the folders of a sweep's shards");
  merge->add_option("dirs", a->merge_dirs, "Shard folders")->required();
  merge->add_option("--out", a->out, "Merged sweep folder");
  merge->add_flag("--json", a->json, "Print summary.json");
  merge->add_flag("--all", a->all, "Merge the shards of a `sweep --all` table");
  return [a, merge] {
    if (merge->parsed()) return merge_command(*a);
    if (a->all) return table_command(*a);
    require(!a->scenario.empty(), "sweep: give a SCENARIO (or 'sweep merge DIR...')");
    return sweep_command(*a);
  };
});

}  // namespace
}  // namespace visnav::cli
