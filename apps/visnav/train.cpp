// `visnav train SCENARIO [--samples N] [--seed S] [--hidden A,B] [--paper] [--out MODEL]
// [--report DIR] [--json]`: trains the network of a learned-servo scenario
// (docs/learned-servoing.md). Default output: the cached model that `visnav run SCENARIO` uses
// when the scenario names none, with its training report beside it (MODEL.json); --report writes
// the report's SVGs (loss curve, command scatter) into DIR; --paper trains the paper's network
// (controller.type network) instead of ours.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "systems/learned_servo/learned_servo.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::cli {
namespace {

struct TrainArgs {
  std::string scenario = "learned-servo";
  int samples = -1;
  int seed = -1;
  std::string hidden;
  std::string out;
  std::string report;
  bool json = false;
  bool paper = false;
};

void bar(const char* what, double fraction, const std::string& tail) {
  std::fprintf(stderr, "\r  %-5s [%-30s] %3.0f%%  %-34s", what,
               std::string(static_cast<std::size_t>(fraction * 30), '#').c_str(), fraction * 100.0,
               tail.c_str());
  std::fflush(stderr);
}

int train_command(const TrainArgs& a) {
  // Overrides go into the scenario, so the default output path (a hash of the training settings)
  // names exactly the model trained; `visnav run` with the same --set finds it.
  std::vector<std::string> overrides;
  if (a.samples > 0) overrides.push_back(fmt::format("controller.training.samples={}", a.samples));
  if (a.seed >= 0) overrides.push_back(fmt::format("controller.training.seed={}", a.seed));
  if (!a.hidden.empty())
    overrides.push_back(fmt::format("controller.training.hidden=[{}]", a.hidden));
  if (a.paper) {
    overrides.push_back("controller.type=network");
    overrides.push_back("controller.training.method=backprop");
  }
  const runtime::Scenario scenario = runtime::load_scenario(a.scenario, overrides);
  require(scenario.system == "learned-servo",
          "scenario '{}' runs system '{}'; visnav train needs a learned-servo scenario",
          scenario.name, scenario.system);
  const std::string out = a.out.empty() ? systems::default_learned_model_path(scenario) : a.out;
  systems::LearnedTrainOptions o;
  const bool tty = isatty(STDERR_FILENO) && !a.json;
  if (tty) {
    o.data_progress = [](int done, int total) {
      bar("data", double(done) / total, fmt::format("{}/{} samples", done, total));
    };
    o.train_progress = [](int epoch, int max, double tr, double val) {
      bar("train", double(epoch) / max,
          fmt::format("epoch {} mse {:.2e} / val {:.2e}", epoch, tr, val));
    };
  }
  const systems::LearnedTraining t = systems::train_learned_servo(scenario, o);
  if (tty) std::fprintf(stderr, "\r%s\r", std::string(90, ' ').c_str());
  std::error_code ec;
  const auto parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  t.mlp.save(out);
  systems::write_training_json(t, out);

  nlohmann::json j = t.to_json();
  j["model"] = out;
  if (!a.report.empty()) j["report"] = systems::write_training_report(t, a.report);
  j["scenario"] = scenario.name;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  const auto& r = t.result;
  const std::string report_line =
      a.report.empty() ? std::string()
                       : fmt::format("  report: {}\n",
                                     fmt::join(j["report"].get<std::vector<std::string>>(), ", "));
  std::cout << fmt::format(
      "visnav train: {} ({} samples: {} training, {} validation; {} postures out of view)\n"
      "  data {:.2f} s, training {:.2f} s, best epoch {}\n"
      "  error (23), scaled outputs: training {:.3e}, validation {:.3e}\n"
      "  validation RMS: dx {:.4f} m, dy {:.4f} m, dtheta {:.3f} deg\n"
      "  command vs true-pose command (RMS): v {:.4f} m/s, omega {:.4f} rad/s, wheels {:.4f} "
      "rad/s\n"
      "  model: {}\n{}",
      scenario.name, t.samples, r.train_samples, r.validation_samples, t.rejected, t.data_seconds,
      r.seconds, r.best_epoch, r.train_mse, r.validation_mse, r.validation_rms.at(0),
      r.validation_rms.at(1), r.validation_rms.at(2) * 180.0 / M_PI, t.command_rms_v,
      t.command_rms_omega, t.wheel_rms, out, report_line);
  return 0;
}

const bool registered = register_command(35, [](CLI::App& app) -> Runner {
  auto args = std::make_shared<TrainArgs>();
  auto* sub = app.add_subcommand("train", "Train the network of a learned-servo scenario");
  sub->add_option("scenario", args->scenario,
                  "Scenario YAML file or built-in name (default learned-servo)");
  sub->add_option("--samples", args->samples, "Training samples (overrides the scenario)")
      ->check(CLI::Range(10, 10000000));
  sub->add_option("--seed", args->seed, "Seed of data and weights (overrides the scenario)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--hidden", args->hidden, "Hidden layer sizes A,B (overrides the scenario)");
  sub->add_option("--out", args->out,
                  "Model file (default: the cached model `visnav run` uses for this scenario)");
  sub->add_option("--report", args->report,
                  "Folder for the training report's SVGs (loss against epoch, command scatter)");
  sub->add_flag("--json", args->json, "Print the training report as JSON");
  sub->add_flag("--paper", args->paper,
                "The paper's learning problem: differential feature changes -> differential "
                "posture changes, backpropagation (controller.type=network, "
                "training.method=backprop)");
  return [args] { return train_command(*args); };
});

}  // namespace
}  // namespace visnav::cli
