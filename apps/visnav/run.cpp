// `visnav run [SCENARIO] [--out DIR] [--seed N] [--set key=value ...] [--json] [--quiet]`
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "visnav/runtime/run_scenario.hpp"

namespace visnav::cli {
namespace {

struct RunArgs {
  std::string scenario;
  std::string out;
  int seed = -1;
  std::vector<std::string> sets;
  bool json = false;
  bool quiet = false;
};

int run_command(const RunArgs& a) {
  std::vector<std::string> overrides = a.sets;
  if (a.seed >= 0) overrides.push_back("run.seed=" + std::to_string(a.seed));
  const runtime::Scenario scenario = runtime::load_scenario(a.scenario, overrides);
  stop_runs_on_signals();

  runtime::RunScenarioOptions options;
  options.out_dir = a.out;
  const bool tty = isatty(STDOUT_FILENO) && !a.quiet && !a.json;
  if (tty) {
    options.progress = [](double fraction, const std::string& status) {
      std::fprintf(stdout, "\r  [%-30s] %3.0f%%  %-40s",
                   std::string(int(fraction * 30), '#').c_str(), fraction * 100.0, status.c_str());
      std::fflush(stdout);
    };
  }
  if (!a.quiet && !a.json)
    std::cout << "visnav run: " << scenario.name << " (" << scenario.source << ")\n";
  const runtime::RunScenarioResult r = runtime::run_scenario(scenario, options);
  if (tty) std::cout << "\r" << std::string(80, ' ') << "\r";

  const auto& m = r.metrics;
  if (a.json) {
    std::cout << m.dump(2) << "\n";
  } else if (!a.quiet) {
    const auto& f = m["final"];
    std::cout << fmt::format(
        "  status: {}  ({} steps, {:.2f} s simulated)\n"
        "  final: position error {:.3f} m, heading error {:.2f} deg, feature error {}\n"
        "  path {:.2f} m, max |v| {:.2f} m/s, max |omega| {:.2f} rad/s, frame {:.2f} ms median\n",
        m["status"].get<std::string>(), m["steps"].get<int>(), m["sim_time_s"].get<double>(),
        f["position_error_m"].get<double>(), f["heading_error_deg"].get<double>(),
        f["feature_error_px"].is_number()
            ? fmt::format("{:.2f} px", f["feature_error_px"].get<double>())
            : std::string("n/a"),
        m["path_length_m"].get<double>(), m["max_abs_v"].get<double>(),
        m["max_abs_omega"].get<double>(), m["timing"]["frame_ms_median"].get<double>());
    std::cout << (r.success ? "  goal reached" : "  goal NOT reached") << "\n";
    if (!r.report.empty()) std::cout << "  report: " << r.report << "\n";
  }
  return r.success ? 0 : 1;
}

const bool registered = register_command(10, [](CLI::App& app) -> Runner {
  auto args = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand("run", "Run a scenario in simulation (default: the built-in one)");
  sub->add_option("scenario", args->scenario,
                  "Scenario YAML file or built-in name (ibvs-colour-left, ...)");
  sub->add_option("--out", args->out, "Run folder (default runs/<scenario>-<time>/)");
  sub->add_option("--seed", args->seed, "Random seed (overrides run.seed)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--set", args->sets, "Override a scenario value: key.path=value (repeatable)");
  sub->add_flag("--json", args->json, "Print metrics.json on stdout");
  sub->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] { return run_command(*args); };
});

}  // namespace
}  // namespace visnav::cli
