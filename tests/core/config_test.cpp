#include "visnav/core/config.hpp"

#include <gtest/gtest.h>

using visnav::ConfigNode;

TEST(Config, UnknownKeyNamesLineAndNearest) {
  auto c = ConfigNode::load_string("robot:\n  wheel_radius: 0.09\n  axel_length: 0.3\n", "s.yaml");
  try {
    c.child("robot").check_keys({"wheel_radius", "axle_length"});
    FAIL() << "expected an error";
  } catch (const visnav::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s.yaml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("robot.axel_length"), std::string::npos) << m;
    EXPECT_NE(m.find("axle_length"), std::string::npos) << m;
  }
}

TEST(Config, RejectsNaNAndWrongType) {
  auto c = ConfigNode::load_string("a: .nan\nb: hello\nc: 3\n", "s.yaml");
  EXPECT_THROW(c.number("a", 0), visnav::Error);
  EXPECT_THROW(c.number("b", 0), visnav::Error);
  EXPECT_THROW(c.number("c", 0, 0, 1), visnav::Error);
  EXPECT_DOUBLE_EQ(c.number("c", 0), 3.0);
  EXPECT_DOUBLE_EQ(c.number("missing", 7.5), 7.5);
}

TEST(Config, MalformedYamlNamesFile) {
  try {
    ConfigNode::load_string("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL();
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos);
  }
  EXPECT_THROW(ConfigNode::load_file("/nonexistent/file.yaml"), visnav::Error);
}

TEST(Config, OverridesCreateAndReplace) {
  auto c = ConfigNode::load_string("robot:\n  wheel_radius: 0.09\n", "s.yaml");
  c.apply_override("robot.wheel_radius=0.1");
  c.apply_override("run.seed=5");
  EXPECT_DOUBLE_EQ(c.child("robot").number("wheel_radius", 0), 0.1);
  EXPECT_EQ(c.child("run").integer("seed", 0), 5);
  EXPECT_THROW(c.apply_override("novalue"), visnav::Error);
}

TEST(Config, NearestWord) {
  EXPECT_EQ(visnav::nearest_word("contoller", {"controller", "camera"}), "controller");
  EXPECT_EQ(visnav::nearest_word("zzzzzzzz", {"controller", "camera"}), "");
}
