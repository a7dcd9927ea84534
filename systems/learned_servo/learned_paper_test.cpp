// `visnav reproduce learned`'s definition: every experiment has variants, one run by --quick,
// figures, and its scenario loads with each configuration: "paper" runs the paper's network as
// the controller, trained by backpropagation; "ours" the goal-pose network and posture law.
#include <gtest/gtest.h>

#include <filesystem>

#include "systems/learned_servo/learned_servo.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/runtime/reproduce.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::systems {
namespace {

TEST(LearnedPaper, EveryExperimentRunsWithBothConfigurations) {
  const runtime::Paper& p = runtime::find_paper("learned");
  ASSERT_EQ(p.configs.size(), 2u);
  EXPECT_EQ(p.configs[0].name, "paper");
  EXPECT_EQ(p.configs[1].name, "ours");
  std::set<std::string> kinds;
  for (const auto& e : p.experiments) {
    ASSERT_FALSE(e.variants.empty()) << e.id;
    int quick = 0;
    for (const auto& v : e.variants) quick += v.quick;
    EXPECT_GE(quick, 1) << e.id;
    EXPECT_FALSE(e.figures.empty()) << e.id;
    for (const auto& f : e.figures) kinds.insert(f.kind);
    for (const auto& c : p.configs) {
      std::vector<std::string> o = c.overrides;
      o.insert(o.end(), e.variants.back().overrides.begin(), e.variants.back().overrides.end());
      const Scenario s = load_scenario(e.scenario, o);
      const auto& cfg = system_config<LearnedServoConfig>(s);
      if (c.name == "paper") {
        EXPECT_EQ(cfg.type, LearnedServoConfig::Type::kNetwork) << e.id;
        EXPECT_EQ(cfg.mlp.method, learning::TrainMethod::kBackprop) << e.id;
        // `visnav train learned-servo --paper` trains exactly this model.
        EXPECT_EQ(default_learned_model_path(s),
                  default_learned_model_path(load_scenario(
                      "learned-servo",
                      {"controller.type=network", "controller.training.method=backprop"})));
      } else {
        EXPECT_EQ(cfg.type, LearnedServoConfig::Type::kLearned) << e.id;
        EXPECT_EQ(cfg.mlp.method, learning::TrainMethod::kRprop) << e.id;
        // The same cached model as the system's own scenario.
        EXPECT_EQ(default_learned_model_path(s),
                  default_learned_model_path(load_scenario("learned-servo", {})));
      }
    }
  }
  // The paper's figure types: training curve, command errors, paths, image trajectories.
  for (const char* k : {"curve", "scatter", "path", "image", "series"})
    EXPECT_TRUE(kinds.count(k)) << k;
}

TEST(LearnedPaper, TheTrainingReportIsKeptBesideTheModel) {
  // The paper's problem, a small training: the report that metrics.json and the page show.
  const Scenario s = load_scenario("paper/learned/servo", {"controller.training.max_epochs=100"});
  LearnedTrainOptions o;
  o.samples = 300;
  const LearnedTraining t = train_learned_servo(s, o);
  // In a folder that does not exist yet, as a fresh cache.
  const auto dir = std::filesystem::temp_directory_path() / "visnav_learned_paper_report";
  std::filesystem::remove_all(dir);
  const auto model = dir / "model.yml";
  write_training_json(t, model.string());
  const nlohmann::json j = io::read_json_file(training_report_path(model.string()));
  EXPECT_EQ(training_report_path(model.string()),
            (dir / "model.json").string());
  EXPECT_EQ(j["samples"], 300);
  EXPECT_EQ(j["curve"].size(), t.result.curve.size());
  EXPECT_GT(j["curve"].size(), 0u);
  ASSERT_GT(j["wheels"].size(), 0u);
  EXPECT_LE(j["wheels"].size(), 300u);
  EXPECT_TRUE(j["wheels"][0]["network_left"].is_number());
  EXPECT_DOUBLE_EQ(j["command_rms"]["wheel_radps"].get<double>(), t.wheel_rms);
}

}  // namespace
}  // namespace visnav::systems
