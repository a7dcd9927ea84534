// The PBVS-towards-IBVS chapter's page definition (`visnav reproduce pbvs`): its runs are too
// long for a --quick CLI test (the visual map alone is ~1.5 CPU-minutes), so the definition is
// checked instead: every experiment has a quick variant, and its scenario loads with every
// configuration's and variant's overrides (each key is one the scenario's system knows).
#include <gtest/gtest.h>

#include <set>

#include "visnav/runtime/reproduce.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::runtime {
namespace {

TEST(ReproducePbvs, EveryExperimentHasAQuickVariantAndLoadsWithEveryConfiguration) {
  const Paper& paper = find_paper("pbvs");
  ASSERT_EQ(paper.configs.size(), 2u);
  std::set<std::string> ids;
  for (const auto& e : paper.experiments) {
    EXPECT_TRUE(ids.insert(e.id).second) << e.id;
    EXPECT_FALSE(e.figures.empty()) << e.id;
    int quick = 0;
    for (const auto& v : e.variants) quick += v.quick;
    EXPECT_GE(quick, 1) << e.id;
    for (const auto& [name, sets] : e.config_overrides) {
      bool known = false;
      for (const auto& c : paper.configs) known = known || c.name == name;
      EXPECT_TRUE(known) << e.id << ": " << name;
    }
    for (const auto& c : paper.configs)
      for (const auto& v : e.variants) {
        std::vector<std::string> o = c.overrides;
        if (const auto it = e.config_overrides.find(c.name); it != e.config_overrides.end())
          o.insert(o.end(), it->second.begin(), it->second.end());
        o.insert(o.end(), v.overrides.begin(), v.overrides.end());
        EXPECT_NO_THROW(load_scenario(e.scenario, o))
            << e.id << " / " << c.name << " / " << v.label;
      }
  }
  // The chapter's experiments: section 1.3.5's two, section 1.4.2's two, and law (1.7) alone.
  for (const char* id : {"parking", "single-law", "map", "fov-sl", "fov-sl-t1"})
    EXPECT_EQ(ids.count(id), 1u) << id;
}

}  // namespace
}  // namespace visnav::runtime
