// The key reference in the docs is the parser's own tables, regenerated: a key added to a table
// and not to docs/scenario-keys.md (or the reverse) fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/system.hpp"

using namespace visnav::runtime;

TEST(Schema, DocsKeyReferenceIsGeneratedFromTheTables) {
  const std::string path = std::string(VISNAV_SOURCE_DIR) + "/docs/scenario-keys.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), scenario_keys_markdown())
      << "docs/scenario-keys.md is stale: regenerate it with "
         "`visnav schema --markdown > docs/scenario-keys.md`";
}

TEST(Schema, EverySystemDeclaresItsSections) {
  for (const SystemInfo& info : systems()) {
    SCOPED_TRACE(info.name);
    ASSERT_TRUE(info.schema);
    const auto s = info.schema();
    for (const char* section : {"perception", "controller"}) {
      ASSERT_TRUE(s.contains(section));
      EXPECT_EQ(s[section]["additionalProperties"], false);
      EXPECT_FALSE(s[section]["properties"].empty());
    }
  }
}

TEST(Schema, OneSystemsSchemaNamesItAndItsKeys) {
  const auto s = scenario_schema("ibvs-colour");
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(s["properties"]["system"]["const"], "ibvs-colour");
  EXPECT_TRUE(s["properties"]["controller"]["properties"].contains("gain_at_zero"));
  EXPECT_THROW(scenario_schema("no-such-system"), visnav::Error);
}
