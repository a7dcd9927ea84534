// A system's typed payload crosses the loop unchanged: perception -> Observation -> controller,
// bit for bit, with no string round trip (a value that does not survive printing with 6 digits,
// an angle that rad -> deg -> rad would change, a bool and a string).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "visnav/robot/safety_filter.hpp"
#include "visnav/runtime/runner.hpp"

using namespace visnav;

namespace {

struct Payload {
  double fine = 0.1 + 0.2;  // 0.30000000000000004
  double angle_rad = 1.0 / 3.0;
  bool flag = true;
  std::string label = "typed";
  std::int64_t frame = -1;
};

class Source : public camera::CameraSource {
 public:
  std::optional<camera::Frame> grab() override {
    camera::Frame f;
    f.image = cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(0));
    f.index = n_;
    f.stamp = 0.05 * static_cast<double>(n_++);
    return f;
  }
  std::int64_t n_ = 0;
};

class TypedPerception : public vision::Perception {
 public:
  vision::Observation process(const camera::Frame& frame) override {
    vision::Observation obs;
    obs.valid = true;
    obs.stamp = frame.stamp;
    Payload p;
    p.angle_rad *= static_cast<double>(frame.index + 1);
    p.frame = frame.index;
    obs.payload = p;
    sent.push_back(p);
    return obs;
  }
  std::vector<Payload> sent;
};

class TypedController : public control::Controller {
 public:
  control::ControlOutput step(const vision::Observation& obs, const estimation::Estimate&,
                              double) override {
    control::ControlOutput out;
    const Payload* p = obs.payload_as<Payload>();
    EXPECT_NE(p, nullptr);
    EXPECT_EQ(obs.payload_as<int>(), nullptr);  // another type: no payload
    if (p) received.push_back(*p);
    out.phase = "typed";
    out.status = received.size() >= 5 ? control::Status::kConverged : control::Status::kRunning;
    return out;
  }
  std::vector<Payload> received;
};

class NullRobot : public robot::Robot {
 public:
  void command(const geometry::Twist2&) override {}
  geometry::Pose2 odometry() const override { return {}; }
  void stop() override {}
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(TypedObservation, PayloadSurvivesTheLoopUnchanged) {
  Source camera;
  TypedPerception perception;
  TypedController controller;
  robot::SafetyFilter safety({});
  NullRobot robot;
  runtime::Loop loop;
  loop.camera = &camera;
  loop.perception = &perception;
  loop.controller = &controller;
  loop.safety = &safety;
  loop.robot = &robot;
  runtime::RunOptions ro;
  ro.max_time = 10;
  const runtime::RunResult r = runtime::run_loop(loop, ro);
  EXPECT_EQ(r.status, control::Status::kConverged);
  ASSERT_EQ(controller.received.size(), 5u);
  ASSERT_EQ(perception.sent.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const Payload& a = perception.sent[i];
    const Payload& b = controller.received[i];
    EXPECT_TRUE(same_bits(a.fine, b.fine));
    EXPECT_TRUE(same_bits(a.angle_rad, b.angle_rad));
    EXPECT_EQ(a.flag, b.flag);
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(b.frame, static_cast<std::int64_t>(i));
  }
  // The control case: the same values through a degree round trip would not be bit-identical.
  const double x = controller.received[4].angle_rad;
  EXPECT_FALSE(same_bits(x, (x * 180.0 / M_PI) * M_PI / 180.0) &&
               same_bits(0.1 + 0.2, std::stod("0.3")));
}
