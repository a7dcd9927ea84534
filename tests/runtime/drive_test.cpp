// runtime::drive on frames from a source that stalls: the watchdog stops the robot (zero command)
// and says so in a status line; control resumes when frames come back.
#include "visnav/runtime/drive.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

using namespace visnav;

namespace {

cv::Mat square_image(int shift_px) {
  cv::Mat m(240, 320, CV_8UC3, cv::Scalar(170, 170, 170));
  cv::rectangle(m, {120 + shift_px - 12, 80 - 12}, {200 + shift_px + 12, 160 + 12},
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(m, {120 + shift_px, 80}, {200 + shift_px, 160}, cv::Scalar(0, 0, 220), cv::FILLED);
  return m;
}

/// Frames of a shifted target, with no frames for steps [stall_from, stall_to).
class StallingSource : public camera::CameraSource {
 public:
  StallingSource(int stall_from, int stall_to, int total)
      : from_(stall_from), to_(stall_to), total_(total) {}
  std::optional<camera::Frame> grab() override {
    const int k = step_++;
    if (k >= total_ || (k >= from_ && k < to_)) return std::nullopt;
    camera::Frame f;
    f.image = square_image(30);
    f.stamp = 0.05 * k;
    f.index = k;
    return f;
  }

 private:
  int from_, to_, total_, step_ = 0;
};

class RecordingRobot : public robot::Robot {
 public:
  void annotate(double t, std::string_view phase, std::string_view) override {
    t_ = t;
    phase_ = phase;
  }
  void command(const geometry::Twist2& tw) override { log.push_back({t_, tw, phase_}); }
  geometry::Pose2 odometry() const override { return {}; }
  void stop() override {}
  struct Entry {
    double t;
    geometry::Twist2 twist;
    std::string phase;
  };
  std::vector<Entry> log;

 private:
  double t_ = 0;
  std::string phase_;
};

runtime::Scenario scenario() {
  // Real frames: IBVS alone (the PBVS phase localises with the simulator's odometry).
  return runtime::load_scenario(
      "ibvs-colour-left",
      {"controller.type=ibvs", "controller.depth=apparent_size", "safety.watchdog_timeout_s=0.3",
       "run.lost_timeout_s=2", "run.max_time=3"});
}

}  // namespace

TEST(Drive, WatchdogStopsTheRobotAndSaysSo) {
  const runtime::Scenario s = scenario();
  StallingSource source(10, 26, 1000);  // 0.8 s without frames from t = 0.5 s
  RecordingRobot robot;
  std::vector<std::string> status;
  runtime::DriveOptions o;
  o.stop_at_end_of_source = false;  // a live source: a missing frame is a stall, not the end
  o.status = [&](const std::string& line) { status.push_back(line); };
  const runtime::DriveResult r = runtime::drive(s, source, robot, square_image(0), o);
  ASSERT_GE(robot.log.size(), 30u);
  // Moving before the stall ...
  EXPECT_GT(std::abs(robot.log[9].twist.omega) + std::abs(robot.log[9].twist.v), 1e-3);
  // ... stopped once no fresh frame came for the watchdog period (0.3 s after t = 0.45 s) ...
  for (const auto& e : robot.log)
    if (e.t > 0.45 + 0.3 + 1e-9 && e.t < 1.3 - 1e-9) {
      EXPECT_EQ(e.twist.v, 0.0) << e.t;
      EXPECT_EQ(e.twist.omega, 0.0) << e.t;
    }
  // ... and moving again after it.
  bool resumed = false;
  for (const auto& e : robot.log)
    if (e.t > 1.4 && std::abs(e.twist.omega) + std::abs(e.twist.v) > 1e-3) resumed = true;
  EXPECT_TRUE(resumed);
  EXPECT_EQ(r.watchdog_trips, 1);
  ASSERT_EQ(status.size(), 2u);
  EXPECT_NE(status[0].find("robot stopped"), std::string::npos) << status[0];
  EXPECT_NE(status[1].find("resumed"), std::string::npos) << status[1];
  EXPECT_EQ(r.run.reason, "timed out");
  EXPECT_EQ(r.frames, 61 - 16);  // steps 0..60 of 3 s at 20 Hz, 16 of them without a frame
}

TEST(Drive, RecordingEndsTheRun) {
  StallingSource source(1000, 1000, 12);
  RecordingRobot robot;
  const runtime::DriveResult r = runtime::drive(scenario(), source, robot, square_image(0));
  EXPECT_EQ(r.run.reason, "end of frames");
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(robot.log.size(), 12u);  // one command per frame, none after the end
}

TEST(Drive, SimulationOnlyModesAreBadInput) {
  StallingSource source(0, 0, 1);
  RecordingRobot robot;
  const runtime::Scenario measured = runtime::load_scenario("ibvs-colour-left", {});
  EXPECT_THROW(runtime::drive(measured, source, robot, square_image(0)), Error);
  const runtime::Scenario no_target = scenario();
  EXPECT_THROW(
      runtime::drive(no_target, source, robot, cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(9))),
      Error);
  EXPECT_THROW(runtime::drive(no_target, source, robot, cv::Mat(100, 100, CV_8UC3)), Error);
  EXPECT_TRUE(robot.log.empty());
}
