// `world.posters[i].motion` is parsed strictly and reaches the built world; a poster without it
// is static.
#include <gtest/gtest.h>

#include "visnav/core/error.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/runtime/scenario.hpp"

using namespace visnav;
using namespace visnav::runtime;

namespace {

Scenario parse(const std::string& motion) {
  const std::string text =
      "system: ibvs-colour\n"
      "world:\n"
      "  posters:\n"
      "    - {centre: [3.0, 0.0, 0.3], yaw_deg: 180" +
      (motion.empty() ? std::string() : ", motion: " + motion) + "}\n";
  return parse_scenario(ConfigNode::load_string(text, "<test>"));
}

}  // namespace

TEST(PosterMotion, ParsedAndBuilt) {
  const Scenario s =
      parse("{velocity: [0.02, -0.01], amplitude: [0, 0.1], period_s: 8, start_s: 1, stop_s: 9}");
  ASSERT_EQ(s.world.posters.size(), 1u);
  const sim::Motion& m = s.world.posters[0].motion;
  EXPECT_EQ(m.velocity, Eigen::Vector2d(0.02, -0.01));
  EXPECT_EQ(m.amplitude, Eigen::Vector2d(0.0, 0.1));
  EXPECT_EQ(m.period_s, 8.0);
  EXPECT_EQ(m.start_s, 1.0);
  EXPECT_EQ(m.stop_s, 9.0);
  const sim::World w = build_world(s.world);
  ASSERT_EQ(w.posters().size(), 1u);
  EXPECT_TRUE(w.has_motion());
  EXPECT_TRUE(w.mesh_offset(w.posters()[0].mesh, 3.0).isApprox(Eigen::Vector3d(0.04, 0.08, 0)));

  const Scenario fixed = parse("");
  EXPECT_FALSE(fixed.world.posters[0].motion.moving());
  EXPECT_FALSE(build_world(fixed.world).has_motion());
}

TEST(PosterMotion, StrictKeysAndValues) {
  auto message = [](const std::string& motion) {
    try {
      parse(motion);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string typo = message("{velocty: [0.1, 0]}");
  EXPECT_NE(typo.find("unknown key"), std::string::npos) << typo;
  EXPECT_NE(typo.find("velocity"), std::string::npos) << typo;  // the nearest valid key
  EXPECT_NE(message("{velocity: [0.1]}"), "no error");
  EXPECT_NE(message("{amplitude: [0.1, 0]}").find("period_s"), std::string::npos);
  EXPECT_NE(message("{velocity: [0.1, 0], start_s: 5, stop_s: 2}").find("stop_s"),
            std::string::npos);
  EXPECT_NE(message("{velocity: [1000, 0]}"), "no error");
  EXPECT_NE(message("{period_s: -1}"), "no error");
  EXPECT_EQ(message("{velocity: [0.1, 0], stop_s: 3}"), "no error");
}
