// `visnav systems` and `visnav scenarios`: every registered system and built-in scenario, as
// text and as JSON.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/system.hpp"

using visnav::test::run_cli;

TEST(SystemsCli, ListsEverySystem) {
  const auto r = run_cli("systems --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), visnav::runtime::systems().size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    EXPECT_EQ(j[i]["name"], visnav::runtime::systems()[i].name);
    EXPECT_GE(j[i]["builtin_scenarios"].get<int>(), 1);
    EXPECT_FALSE(j[i]["description"].get<std::string>().empty());
  }
  const auto text = run_cli("systems");
  ASSERT_EQ(text.code, 0);
  for (const auto& s : visnav::runtime::systems())
    EXPECT_NE(text.out.find(s.name), std::string::npos) << text.out;
}

TEST(SystemsCli, ListsEveryBuiltinScenarioWithItsSystem) {
  const auto r = run_cli("scenarios --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), visnav::runtime::builtin_scenarios().size());
  bool default_seen = false;
  for (const auto& s : j) {
    EXPECT_NO_THROW(visnav::runtime::find_system(s["system"].get<std::string>()));
    default_seen = default_seen || s["name"] == "default";
  }
  EXPECT_TRUE(default_seen);
  EXPECT_NE(run_cli("scenarios").out.find("ibvs-colour-left"), std::string::npos);
}
