// Injected faults: drops in bursts, stale frames in latency spikes, blur and noise bursts that
// change the image, lost commands; and their settings checked.
#include "visnav/sim/faults.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

using namespace visnav;

namespace {

class CountingSource : public camera::CameraSource {
 public:
  std::optional<camera::Frame> grab() override {
    camera::Frame f;
    f.image = cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(0));
    cv::rectangle(f.image, {10, 0}, {20, 23}, cv::Scalar::all(200), cv::FILLED);
    f.index = n_;
    f.stamp = 0.1 * static_cast<double>(n_++);
    return f;
  }
  std::int64_t n_ = 0;
};

class CountingRobot : public robot::Robot {
 public:
  void command(const geometry::Twist2&) override { ++commands; }
  geometry::Pose2 odometry() const override { return {}; }
  void stop() override { ++stops; }
  int commands = 0, stops = 0;
};

}  // namespace

TEST(FaultyCamera, DropsComeInBursts) {
  CountingSource src;
  sim::CameraFaults f;
  f.drop_probability = 0.05;
  f.drop_burst_frames = 6;
  sim::FaultyCamera cam(src, f, Rng(3));
  int missing = 0, run = 0, bursts = 0;
  for (int i = 0; i < 4000; ++i) {
    if (cam.grab()) {
      if (run > 0) {
        ++bursts;
        EXPECT_EQ(run % 6, 0) << "a burst is a whole number of drop_burst_frames";
      }
      run = 0;
    } else {
      ++missing;
      ++run;
    }
  }
  EXPECT_EQ(missing, cam.dropped());
  EXPECT_GT(bursts, 50);
  // About p * burst / (1 + p * burst) of the frames are lost (0.23 here).
  EXPECT_NEAR(missing / 4000.0, 0.3 / 1.3, 0.05);
}

TEST(FaultyCamera, LatencySpikesDeliverOldFramesWithTheirOldStamps) {
  CountingSource src;
  sim::CameraFaults f;
  f.latency_spike_probability = 0.1;
  f.latency_spike_frames = 4;
  sim::FaultyCamera cam(src, f, Rng(5));
  int stale = 0;
  for (int i = 0; i < 500; ++i) {
    const auto frame = cam.grab();
    ASSERT_TRUE(frame);
    const std::int64_t lag = (src.n_ - 1) - frame->index;
    EXPECT_TRUE(lag == 0 || (lag >= 1 && lag <= 4)) << lag;
    EXPECT_DOUBLE_EQ(frame->stamp, 0.1 * static_cast<double>(frame->index));
    stale += lag > 0;
  }
  EXPECT_GT(stale, 50);
  EXPECT_LE(stale, cam.stale());
}

TEST(FaultyCamera, BlurAndNoiseChangeTheImageAndNotTheSource) {
  CountingSource clean_src, blur_src, noise_src;
  sim::CameraFaults blur;
  blur.blur_probability = 0.999;
  blur.blur_px = 9;
  sim::CameraFaults noise;
  noise.noise_burst_probability = 0.999;
  noise.noise_burst_sigma = 30;
  sim::FaultyCamera b(blur_src, blur, Rng(1)), n(noise_src, noise, Rng(1));
  const cv::Mat clean = clean_src.grab()->image;
  const cv::Mat blurred = b.grab()->image, noisy = n.grab()->image;
  EXPECT_GT(cv::norm(clean, blurred, cv::NORM_L1), 1000.0);
  EXPECT_GT(cv::norm(clean, noisy, cv::NORM_L1), 1000.0);
  // Blur keeps the mean brightness of a row (a box filter); noise is zero-mean where it does not
  // clip (the grey band; on black pixels the clipping at 0 raises the mean).
  EXPECT_NEAR(cv::mean(blurred)[0], cv::mean(clean)[0], 3.0);
  const cv::Rect band(12, 0, 7, 24);
  EXPECT_NEAR(cv::mean(noisy(band))[0], 200.0, 6.0);
  // No fault: the frames pass unchanged.
  CountingSource a_src;
  sim::FaultyCamera none(a_src, {}, Rng(1));
  EXPECT_EQ(cv::norm(clean, none.grab()->image, cv::NORM_L1), 0.0);
}

TEST(FaultyRobot, LosesCommandsAtTheGivenRate) {
  CountingRobot inner;
  sim::RobotFaults f;
  f.command_loss_probability = 0.2;
  sim::FaultyRobot robot(inner, f, Rng(9));
  for (int i = 0; i < 5000; ++i) robot.command({0.1, 0.0});
  EXPECT_EQ(inner.commands + robot.lost(), 5000);
  EXPECT_NEAR(robot.lost() / 5000.0, 0.2, 0.02);
}

TEST(Faults, SettingsAreChecked) {
  CountingSource src;
  sim::CameraFaults f;
  f.drop_probability = 1.0;
  EXPECT_THROW(sim::FaultyCamera(src, f, Rng(1)), Error);
  f = {};
  f.drop_burst_frames = 0;
  EXPECT_THROW(sim::FaultyCamera(src, f, Rng(1)), Error);
  f = {};
  f.noise_burst_sigma = std::nan("");
  EXPECT_THROW(sim::FaultyCamera(src, f, Rng(1)), Error);
  CountingRobot inner;
  sim::RobotFaults r;
  r.command_loss_probability = -0.1;
  EXPECT_THROW(sim::FaultyRobot(inner, r, Rng(1)), Error);
}
