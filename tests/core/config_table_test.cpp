#include "visnav/core/config_table.hpp"

#include <gtest/gtest.h>

using visnav::ConfigNode;
using visnav::ConfigTable;

namespace {

enum class Mode { kFast, kSafe };

struct Inner {
  double gain = 2.0;
};

struct Options {
  double speed = 0.5;
  double angle = 0.25;  // radians
  int count = 3;
  bool verbose = false;
  std::string texture = "grass";
  Mode mode = Mode::kSafe;
  std::array<double, 2> point{1.0, 2.0};
  Inner inner;
  std::optional<Inner> extra;
  std::vector<Inner> items;
  double lo = 0.0, hi = 1.0;
};

const ConfigTable<Inner>& inner_keys() {
  static const auto t = ConfigTable<Inner>().number("gain", &Inner::gain, 0, 10, "", "a gain");
  return t;
}

const ConfigTable<Options>& keys() {
  static const auto t =
      ConfigTable<Options>()
          .number("speed", &Options::speed, 0, 2, "m/s", "top speed")
          .degrees("angle_deg", &Options::angle, -90, 90, "an angle")
          .integer("count", &Options::count, 1, 10, "", "how many")
          .flag("verbose", &Options::verbose, "say more")
          .choice("texture", &Options::texture, {"grass", "brick"}, "floor texture")
          .named("mode", &Options::mode, {{"fast", Mode::kFast}, {"safe", Mode::kSafe}}, "mode")
          .numbers("point", &Options::point, 2, -5, 5, "m", "a point")
          .section("inner", &Options::inner, inner_keys(), "nested")
          .optional_section("extra", &Options::extra, inner_keys(), "only when given")
          .list("items", &Options::items, inner_keys(), "a list")
          .number("lo", &Options::lo, -10, 10, "", "lower")
          .number("hi", &Options::hi, -10, 10, "", "upper")
          .check([](const ConfigNode& n, const Options& o) {
            visnav::require(o.lo < o.hi, "{}: lo must be below hi", n.where());
          });
  return t;
}

Options read(const std::string& yaml) {
  Options o;
  keys().read(ConfigNode::load_string(yaml, "t.yaml"), o);
  return o;
}

std::string error_of(const std::string& yaml) {
  try {
    read(yaml);
  } catch (const visnav::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigTable, AbsentKeysKeepTheirValue) {
  const Options o = read("count: 4\n");
  EXPECT_EQ(o.count, 4);
  EXPECT_EQ(o.speed, 0.5);
  EXPECT_EQ(o.angle, 0.25);  // not round-tripped through degrees
  EXPECT_EQ(o.mode, Mode::kSafe);
  EXPECT_FALSE(o.extra.has_value());
}

TEST(ConfigTable, ReadsEveryKind) {
  const Options o = read(
      "speed: 1.5\nangle_deg: 90\nverbose: true\ntexture: brick\nmode: fast\npoint: [3, -4]\n"
      "inner: {gain: 5}\nextra: {}\nitems: [{gain: 1}, {}]\n");
  EXPECT_EQ(o.speed, 1.5);
  EXPECT_DOUBLE_EQ(o.angle, M_PI / 2);
  EXPECT_TRUE(o.verbose);
  EXPECT_EQ(o.texture, "brick");
  EXPECT_EQ(o.mode, Mode::kFast);
  EXPECT_EQ(o.point, (std::array<double, 2>{3, -4}));
  EXPECT_EQ(o.inner.gain, 5.0);
  ASSERT_TRUE(o.extra.has_value());
  EXPECT_EQ(o.extra->gain, 2.0);
  ASSERT_EQ(o.items.size(), 2u);
  EXPECT_EQ(o.items[0].gain, 1.0);
  EXPECT_EQ(o.items[1].gain, 2.0);
}

TEST(ConfigTable, RejectsWithFileLineAndNearestKey) {
  const std::string unknown = error_of("speed: 1\nsped: 2\n");
  EXPECT_NE(unknown.find("t.yaml:2"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean 'speed'"), std::string::npos) << unknown;
  EXPECT_NE(error_of("inner: {gian: 1}\n").find("inner.gian"), std::string::npos);
  EXPECT_NE(error_of("speed: 3\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("speed: .nan\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of("count: 0\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("mode: slow\n").find("not one of: fast, safe"), std::string::npos);
  EXPECT_NE(error_of("texture: marble\n").find("not one of"), std::string::npos);
  EXPECT_NE(error_of("point: [1, 2, 3]\n").find("list of 2 numbers"), std::string::npos);
  EXPECT_NE(error_of("point: [1, 9]\n").find("[-5, 5]"), std::string::npos);
  EXPECT_NE(error_of("items: 3\n").find("must be a list"), std::string::npos);
  EXPECT_NE(error_of("lo: 2\nhi: 1\n").find("lo must be below hi"), std::string::npos);
  EXPECT_NE(error_of("verbose: maybe\n").find("wrong type"), std::string::npos);
}

TEST(ConfigTable, RequiredKeys) {
  const auto t = ConfigTable<Inner>().number("gain", &Inner::gain, 0, 10, "", "a gain").required();
  Inner i;
  EXPECT_THROW(t.read(ConfigNode::load_string("{}", "t.yaml"), i), visnav::Error);
  EXPECT_NO_THROW(t.read(ConfigNode::load_string("gain: 1", "t.yaml"), i));
  EXPECT_EQ(t.schema()["required"][0], "gain");
}

TEST(ConfigTable, SchemaDescribesEachKeyWithItsDefault) {
  const auto s = keys().schema();
  EXPECT_EQ(s["type"], "object");
  EXPECT_EQ(s["additionalProperties"], false);
  const auto& p = s["properties"];
  EXPECT_EQ(p["speed"]["type"], "number");
  EXPECT_EQ(p["speed"]["minimum"], 0.0);
  EXPECT_EQ(p["speed"]["maximum"], 2.0);
  EXPECT_EQ(p["speed"]["default"], 0.5);
  EXPECT_EQ(p["speed"]["x-unit"], "m/s");
  EXPECT_EQ(p["speed"]["description"], "top speed");
  EXPECT_DOUBLE_EQ(p["angle_deg"]["default"].get<double>(), 0.25 * 180 / M_PI);
  EXPECT_EQ(p["count"]["type"], "integer");
  EXPECT_EQ(p["mode"]["enum"], nlohmann::ordered_json::array({"fast", "safe"}));
  EXPECT_EQ(p["mode"]["default"], "safe");
  EXPECT_EQ(p["point"]["minItems"], 2);
  EXPECT_EQ(p["inner"]["properties"]["gain"]["default"], 2.0);
  EXPECT_EQ(p["items"]["type"], "array");
  EXPECT_EQ(p["items"]["items"]["additionalProperties"], false);
  // Keys in table order, as the docs list them.
  EXPECT_EQ(p.begin().key(), "speed");
}

TEST(ConfigTable, KeyTableHasARowPerKey) {
  const std::string md = visnav::config_key_table(keys().schema(), "x.");
  EXPECT_NE(md.find("| `x.speed` | number | 0.0 .. 2.0 | m/s | `0.5` | top speed |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `x.inner.gain` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `x.items[].gain` |"), std::string::npos) << md;
  EXPECT_NE(md.find("`fast`, `safe`"), std::string::npos) << md;
}

TEST(ConfigTable, KeysOfAMemberSpreadAtThisLevel) {
  struct Outer {
    Inner inner;
    int n = 0;
  };
  const auto t = ConfigTable<Outer>()
                     .keys_of(&Outer::inner, inner_keys())
                     .integer("n", &Outer::n, 0, 5, "", "n");
  Outer o;
  t.read(ConfigNode::load_string("gain: 7\nn: 2\n", "t.yaml"), o);
  EXPECT_EQ(o.inner.gain, 7.0);
  EXPECT_EQ(o.n, 2);
  EXPECT_EQ(t.names(), (std::vector<std::string>{"gain", "n"}));
}
