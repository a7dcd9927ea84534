// `visnav reproduce learned`'s definition: every experiment has variants, one run by --quick,
// figures, and its scenario loads with each configuration: "paper" runs the paper's network as
// the controller, trained by backpropagation; "ours" the goal-pose network and posture law.
#include <gtest/gtest.h>

#include "systems/learned_servo/learned_servo.hpp"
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

}  // namespace
}  // namespace visnav::systems
