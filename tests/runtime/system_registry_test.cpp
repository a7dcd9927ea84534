// The system registry: every built-in scenario's system is registered, unknown systems list the
// known ones, each system parses its own sections strictly and documents itself.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "visnav/core/error.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/system.hpp"

using namespace visnav;
using namespace visnav::runtime;

TEST(SystemRegistry, EveryBuiltinScenarioHasARegisteredSystem) {
  std::set<std::string> used;
  for (const auto& [name, text] : builtin_scenarios()) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(name, {});
    EXPECT_NO_THROW(find_system(s.system));
    EXPECT_TRUE(s.config.has_value());
    used.insert(s.system);
  }
  // ... and every registered system has a built-in scenario.
  for (const auto& s : systems()) EXPECT_TRUE(used.count(s.name)) << s.name;
}

TEST(SystemRegistry, NamesUniqueDescribedDocumented) {
  std::set<std::string> names;
  for (const auto& s : systems()) {
    SCOPED_TRACE(s.name);
    EXPECT_TRUE(names.insert(s.name).second);
    EXPECT_FALSE(s.description.empty());
    EXPECT_TRUE(std::filesystem::exists(std::string(VISNAV_SOURCE_DIR) + "/" + s.docs)) << s.docs;
    EXPECT_TRUE(static_cast<bool>(s.parse));
    EXPECT_TRUE(static_cast<bool>(s.simulate));
  }
  EXPECT_GE(names.size(), 2u);
}

TEST(SystemRegistry, UnknownSystemListsTheKnownOnes) {
  try {
    find_system("pbvs-nonexistent", "here.yaml:3");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("here.yaml:3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pbvs-nonexistent"), std::string::npos) << msg;
    for (const auto& s : systems()) EXPECT_NE(msg.find(s.name), std::string::npos) << msg;
  }
  EXPECT_THROW(load_scenario("epipolar-homing", {"system=nope"}), Error);
}

TEST(SystemRegistry, EachSystemParsesItsSectionsStrictly) {
  for (const auto& s : systems()) {
    SCOPED_TRACE(s.name);
    std::string builtin;
    for (const auto& [name, text] : builtin_scenarios())
      if (load_scenario(name, {}).system == s.name) builtin = name;
    ASSERT_FALSE(builtin.empty());
    EXPECT_THROW(load_scenario(builtin, {"controller.no_such_key=1"}), Error);
    EXPECT_THROW(load_scenario(builtin, {"perception.no_such_key=1"}), Error);
  }
}

TEST(SystemRegistry, ConfigOfAnotherTypeIsALogicError) {
  const Scenario s = load_scenario("epipolar-homing-points", {});
  struct Other {};
  EXPECT_THROW(system_config<Other>(s), std::logic_error);
}
