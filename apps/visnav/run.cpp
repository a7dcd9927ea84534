// `visnav run [SCENARIO] [--out DIR] [--seed N] [--set key=value ...] [--bag FILE] [--json]
//  [--quiet]`
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "command.hpp"
#include <fstream>

#include "visnav/core/error.hpp"
#include "visnav/runtime/pipeline.hpp"
#include "visnav/runtime/run_scenario.hpp"
#ifdef VISNAV_HAVE_ROS
#include "visnav/ros/bag.hpp"
#include "visnav/ros/step_record.hpp"
#include "visnav/runtime/run_outputs.hpp"
#endif

namespace visnav::cli {
namespace {

struct RunArgs {
  std::string scenario;
  std::string out;
  int seed = -1;
  std::vector<std::string> sets;
  std::string bag;
  bool json = false;
  bool quiet = false;
};

/// `--bag FILE`: the run as a ROS bag (ros1::BagRecorder), opened at the first step (it needs the
/// pipeline's camera and goal).
runtime::RunScenarioOptions::StepHook bag_hook(const std::string& path,
                                               const runtime::Scenario& scenario) {
  if (path.empty()) return {};
#ifdef VISNAV_HAVE_ROS
  require(std::ofstream(path).good(), "--bag {}: cannot be written", path);
  auto recorder = std::make_shared<std::unique_ptr<ros1::BagRecorder>>();
  return [path, recorder, scenario](const runtime::Pipeline& p, const runtime::StepRecord& rec) {
    if (!*recorder) {
      ros1::BagRecorder::Options o;
      o.system = scenario.system;
      o.camera.intrinsics = p.camera_model().intrinsics();
      o.camera.distortion = p.camera_model().distortion();
      o.mount = scenario.camera.mount;
      o.desired_pixels = p.desired_pixels();
      o.goal_image = p.goal_image();
      for (const auto& poster : scenario.world.posters)
        o.targets.push_back({poster.centre, poster.yaw, poster.side_m, poster.colour_bgr});
      *recorder = std::make_unique<ros1::BagRecorder>(path, o);
    }
    ros1::StepView view = ros1::step_view(rec);
    if (rec.frame)
      view.view = runtime::annotate_view(rec.frame->image, rec.observation, p.desired_pixels());
    (*recorder)->record(view);
  };
#else
  (void)scenario;
  fail("--bag {}: this visnav was built without ROS 1 (scripts/install-deps installs ROS; then "
       "rebuild)",
       path);
#endif
}

int run_command(const RunArgs& a) {
  std::vector<std::string> overrides = a.sets;
  if (a.seed >= 0) overrides.push_back("run.seed=" + std::to_string(a.seed));
  const runtime::Scenario scenario = runtime::load_scenario(a.scenario, overrides);
  stop_runs_on_signals();

  runtime::RunScenarioOptions options;
  options.out_dir = a.out;
  options.on_step = bag_hook(a.bag, scenario);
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
  sub->add_option("--bag", args->bag,
                  "Also write the run as a ROS bag: images, camera_info, cmd_vel, odom, tf, the "
                  "true pose, markers (docs/ros.md)");
  sub->add_flag("--json", args->json, "Print metrics.json on stdout");
  sub->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] { return run_command(*args); };
});

}  // namespace
}  // namespace visnav::cli
