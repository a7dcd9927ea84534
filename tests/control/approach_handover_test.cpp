#include "visnav/control/approach_handover.hpp"

#include <gtest/gtest.h>

namespace visnav::control {
namespace {

/// A straight 1 m path along x, sampled every centimetre.
planning::TimedPath straight_metre() {
  planning::SmoothPath s;
  for (int i = 0; i <= 100; ++i) {
    s.samples.push_back({i * 0.01, 0.0, 0.0});
    s.curvature.push_back(0.0);
  }
  s.length_m = 1.0;
  return planning::TimedPath(s, {0.5, 0.5, 0.4});
}

/// The servo: a fixed command and phase, so the test sees who is driving.
class FixedServo : public Controller {
 public:
  ControlOutput step(const vision::Observation&, const estimation::Estimate&, double) override {
    ControlOutput out;
    out.twist = {0.01, 0.02};
    out.phase = "servo";
    return out;
  }
};

/// A perception that sees the target when `seen` says so.
class Switchable : public vision::Perception {
 public:
  explicit Switchable(const bool& seen) : seen_(seen) {}
  vision::Observation process(const camera::Frame& f) override {
    vision::Observation o;
    o.stamp = f.stamp;
    o.valid = seen_;
    o.status = seen_ ? "ok" : "target lost";
    if (seen_) o.points.assign(4, Eigen::Vector2d(1, 1));
    return o;
  }

 private:
  const bool& seen_;
};

estimation::Estimate at(double x) { return {{x, 0.0, 0.0}, Eigen::Matrix3d::Zero(), true}; }

TEST(ApproachHandover, TracksThePathThenHandsOverWhenTheTargetIsSeenAtTheEnd) {
  const planning::TimedPath path = straight_metre();
  auto state = std::make_shared<HandoverState>();
  bool seen = false;
  ApproachPerception perception(std::make_unique<Switchable>(seen), state);
  HandoverOptions o;
  o.detect_frames = 2;
  ApproachController c(std::make_unique<FixedServo>(), state, path, {1.0, 0.0}, {}, o);

  camera::Frame f;
  f.stamp = 0.0;
  // Blind on the path: the observation is kept valid (the watchdog stays fed), backstepping drives.
  vision::Observation obs = perception.process(f);
  EXPECT_TRUE(obs.valid);
  EXPECT_TRUE(obs.points.empty());
  ControlOutput out = c.step(obs, at(0.0), 0.0);
  EXPECT_EQ(out.phase, kApproachPhase);
  EXPECT_EQ(out.status, Status::kRunning);
  // At the end with the target seen for two frames: the servo takes over, for good.
  seen = true;
  const double end = path.duration();
  c.step(perception.process(f), at(1.0), end + 0.1);
  EXPECT_FALSE(state->handed_over);
  out = c.step(perception.process(f), at(1.0), end + 0.2);
  EXPECT_TRUE(state->handed_over);
  EXPECT_DOUBLE_EQ(state->handover_time, end + 0.2);
  EXPECT_EQ(out.phase, "servo");
  seen = false;
  obs = perception.process(f);
  EXPECT_FALSE(obs.valid);  // after the handover a lost target is lost (the robot stops)
  EXPECT_EQ(c.step(obs, at(1.0), end + 0.3).phase, "servo");
}

TEST(ApproachHandover, NoHandoverAwayFromTheEndAndATimeoutFails) {
  const planning::TimedPath path = straight_metre();
  auto state = std::make_shared<HandoverState>();
  HandoverOptions o;
  o.detect_frames = 1;
  o.timeout_s = 2.0;
  ApproachController c(std::make_unique<FixedServo>(), state, path, {1.0, 0.0}, {}, o);
  vision::Observation seen;
  seen.valid = true;
  state->target_seen = true;
  c.step(seen, at(0.0), 0.0);
  const double end = path.duration();
  // Seen, the reference ended, but 0.5 m short of the end: still approaching.
  EXPECT_EQ(c.step(seen, at(0.5), end + 1.0).phase, kApproachPhase);
  EXPECT_FALSE(state->handed_over);
  const ControlOutput out = c.step(seen, at(0.5), end + 2.5);
  EXPECT_EQ(out.phase, kApproachTimeoutPhase);
  EXPECT_EQ(out.status, Status::kFailed);
}

TEST(ApproachHandover, TurnsOnTheSpotWhenFacingAwayFromThePath) {
  const planning::TimedPath path = straight_metre();
  auto state = std::make_shared<HandoverState>();
  ApproachController c(std::make_unique<FixedServo>(), state, path, {1.0, 0.0}, {}, {});
  const ControlOutput out =
      c.step(vision::Observation{}, {{0.0, 0.0, M_PI}, Eigen::Matrix3d::Zero(), true}, 0.0);
  EXPECT_EQ(out.phase, kApproachTurnPhase);
  EXPECT_EQ(out.twist.v, 0.0);
  EXPECT_NE(out.twist.omega, 0.0);
}

}  // namespace
}  // namespace visnav::control
