// Runs with injected faults keep the safety promises: the robot is commanded to zero within one
// control period after the watchdog expires, and no run ends with a moving robot.
#include <gtest/gtest.h>

#include "visnav/core/error.hpp"
#include "visnav/runtime/pipeline.hpp"
#include "visnav/runtime/run_log.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/simulation.hpp"

using namespace visnav;
using namespace visnav::runtime;

namespace {

struct Step {
  double t;
  bool valid;
  double stamp;
  geometry::Twist2 commanded;
  geometry::Pose2 truth;
};

std::vector<Step> run_steps(const Scenario& s, RunResult* result) {
  auto pipeline = make_pipeline(s);
  Loop loop = pipeline->loop();
  std::vector<Step> steps;
  loop.on_step = [&](const StepRecord& rec) {
    steps.push_back({rec.t, rec.frame_arrived && rec.observation && rec.observation->valid,
                     rec.observation ? rec.observation->stamp : -1.0, rec.commanded,
                     rec.true_pose.value_or(geometry::Pose2{})});
  };
  *result = run_loop(loop, run_options(s));
  return steps;
}

void expect_promises(const Scenario& s, const std::vector<Step>& steps) {
  double last_fresh = -1e9;
  int held = 0;
  for (const auto& st : steps) {
    if (st.valid) last_fresh = st.stamp;
    // Past the watchdog period by more than one control period: the command is zero.
    if (st.t - last_fresh > s.safety.watchdog_timeout_s + s.run.dt + 1e-9) {
      ++held;
      EXPECT_EQ(st.commanded.v, 0.0) << "t=" << st.t;
      EXPECT_EQ(st.commanded.omega, 0.0) << "t=" << st.t;
    }
  }
  ASSERT_GE(steps.size(), 3u);
  // The run ends at rest: zero commands, and the true pose no longer changing.
  const Step& a = steps[steps.size() - 2];
  const Step& b = steps.back();
  EXPECT_EQ(b.commanded.v, 0.0);
  EXPECT_EQ(b.commanded.omega, 0.0);
  EXPECT_LT(geometry::position_distance(a.truth, b.truth), 1e-9);
  EXPECT_LT(std::abs(a.truth.theta - b.truth.theta), 1e-9);
  ::testing::Test::RecordProperty("watchdog_steps", held);
}

}  // namespace

TEST(Faults, FrameDropBurstsAndLostCommandsKeepTheSafetyPromises) {
  // 0.6 s bursts without frames (watchdog 0.3 s), 10 % of the commands lost.
  const Scenario s = load_scenario(
      "ibvs-colour-ahead", {"run.video=false", "faults.drop_probability=0.03",
                            "faults.drop_burst_frames=12", "faults.command_loss_probability=0.1"});
  RunResult r;
  const auto steps = run_steps(s, &r);
  expect_promises(s, steps);
  int watchdog_steps = 0;
  double last_fresh = -1e9;
  for (const auto& st : steps) {
    if (st.valid) last_fresh = st.stamp;
    watchdog_steps += st.t - last_fresh > s.safety.watchdog_timeout_s + s.run.dt + 1e-9;
  }
  EXPECT_GT(watchdog_steps, 10) << "the bursts must trip the watchdog for the test to mean much";
}

TEST(Faults, StaleFramesStopTheRobot) {
  // Latency spikes of 10 frames (0.5 s old) and noise bursts: the watchdog sees old stamps.
  const Scenario s = load_scenario(
      "ibvs-colour-left",
      {"run.video=false", "faults.latency_spike_probability=0.05", "faults.latency_spike_frames=10",
       "faults.noise_burst_probability=0.1", "faults.blur_probability=0.1"});
  RunResult r;
  expect_promises(s, run_steps(s, &r));
}

TEST(Faults, SectionIsStrict) {
  EXPECT_THROW(load_scenario("ibvs-colour-left", {"faults.drop_prob=0.1"}), Error);
  EXPECT_THROW(load_scenario("ibvs-colour-left", {"faults.drop_probability=1.5"}), Error);
  EXPECT_THROW(load_scenario("ibvs-colour-left", {"faults.drop_burst_frames=0"}), Error);
  const Scenario s = load_scenario("ibvs-colour-left", {"faults.blur_px=3"});
  EXPECT_DOUBLE_EQ(s.faults.camera.blur_px, 3.0);
}
