// The `faults:` section's profile: `profile: standard` gives sim::standard_fault_profile(), the
// keys next to it override its values (wherever they are written), an unknown name is an error
// naming the key.
#include <gtest/gtest.h>

#include "visnav/core/error.hpp"
#include "visnav/runtime/scenario.hpp"

using namespace visnav;
using namespace visnav::runtime;

TEST(FaultProfile, StandardParses) {
  const Scenario s = load_scenario("epipolar-homing-points", {"faults.profile=standard"});
  EXPECT_EQ(s.faults, sim::standard_fault_profile());
  EXPECT_NEAR(s.faults.camera.drop_probability, 1.0 / 27.0, 1e-15);
  EXPECT_EQ(s.faults.camera.drop_burst_max_frames, 5);
  EXPECT_DOUBLE_EQ(s.faults.outlier_match_fraction, 0.3);
  EXPECT_DOUBLE_EQ(s.faults.robot.command_loss_probability, 0.02);
  EXPECT_EQ(load_scenario("epipolar-homing-points", {"faults.profile=none"}).faults, sim::Faults{});
  EXPECT_EQ(load_scenario("epipolar-homing-points", {}).faults, sim::Faults{});
}

TEST(FaultProfile, KeysNextToItOverrideIt) {
  for (const bool key_first : {false, true}) {
    std::vector<std::string> o = {"faults.profile=standard", "faults.blur_probability=0.1",
                                  "faults.outlier_match_fraction=0"};
    if (key_first) std::swap(o[0], o[2]);
    const Scenario s = load_scenario("epipolar-homing-points", o);
    sim::Faults want = sim::standard_fault_profile();
    want.camera.blur_probability = 0.1;
    want.outlier_match_fraction = 0.0;
    EXPECT_EQ(s.faults, want) << key_first;
  }
}

TEST(FaultProfile, UnknownNameIsAnErrorNamingTheKey) {
  try {
    load_scenario("epipolar-homing-points", {"faults.profile=heavy"});
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("faults.profile"), std::string::npos) << what;
    EXPECT_NE(what.find("standard"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_THROW(load_scenario("epipolar-homing-points", {"faults.drop_burst_frames=4",
                                                        "faults.drop_burst_max_frames=2"}),
               Error);
}
