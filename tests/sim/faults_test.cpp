// Injected faults: drops in bursts (the standard profile's 10 %), stale frames in latency spikes,
// blur and noise bursts that change the image (both of a stereo pair), lost commands; and their
// settings checked.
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
        EXPECT_EQ(run, 6) << "a gap is one burst: bursts never merge";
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

TEST(FaultyCamera, StandardProfileDropsATenthOfTheFramesInBurstsOfOneToFive) {
  CountingSource src;
  const sim::CameraFaults f = sim::standard_fault_profile().camera;
  sim::FaultyCamera cam(src, f, Rng(11));
  constexpr int kFrames = 100000;
  int missing = 0, run = 0;
  std::vector<int> gaps(7, 0);  // gaps[k]: gaps of k frames
  for (int i = 0; i < kFrames; ++i) {
    if (cam.grab()) {
      if (run > 0) ++gaps[static_cast<std::size_t>(std::min(run, 6))];
      run = 0;
    } else {
      ++missing;
      ++run;
    }
  }
  EXPECT_EQ(gaps[6], 0) << "a gap longer than 5 frames";
  for (int k = 1; k <= 5; ++k) EXPECT_GT(gaps[static_cast<std::size_t>(k)], 300) << k;
  // Renewal cycles: a delivered frame, then with probability p a burst of L (uniform 1..5:
  // E[L] = 3, E[L^2] = 11). Dropped fraction r = 3p / (1 + 3p) = 0.1 for p = 1/27. Its standard
  // deviation over n cycles (delta method on the ratio of sums): sqrt(Var(D - r C) / n) / E[C]
  // with D = B L, C = 1 + B L, B ~ Bernoulli(p): D - r C = (1 - r) B L - r.
  const double p = f.drop_probability, r = 3 * p / (1 + 3 * p);
  EXPECT_NEAR(r, 0.1, 1e-12);
  const double var_bl = p * 11.0 - p * p * 9.0, mean_c = 1 + 3 * p;
  const double n_cycles = kFrames / mean_c;
  const double sd = std::sqrt((1 - r) * (1 - r) * var_bl / n_cycles) / mean_c;  // ~0.0017
  EXPECT_NEAR(static_cast<double>(missing) / kFrames, 0.1, 4 * sd) << "sd " << sd;
}

TEST(FaultyCamera, BurstLengthsAreChecked) {
  CountingSource src;
  sim::CameraFaults f;
  f.drop_burst_frames = 3;
  f.drop_burst_max_frames = 2;
  EXPECT_THROW(sim::FaultyCamera(src, f, Rng(1)), Error);
  f.drop_burst_max_frames = 3;  // fixed at 3, as with 0
  EXPECT_NO_THROW(sim::FaultyCamera(src, f, Rng(1)));
}

TEST(FaultyCamera, StereoFaultsTouchBothImages) {
  // Each image of frame k is flat grey k % 200 (right: + 50) with a bright bar, so a delivered
  // pair names its frame in both images.
  class StereoSource : public camera::CameraSource {
   public:
    std::optional<camera::Frame> grab() override {
      camera::Frame f;
      const double k = static_cast<double>(n_ % 200);
      f.image = cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(k));
      f.right = cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(k + 50));
      cv::rectangle(f.image, {10, 0}, {20, 23}, cv::Scalar::all(255), cv::FILLED);
      cv::rectangle(f.right, {8, 0}, {18, 23}, cv::Scalar::all(255), cv::FILLED);
      f.index = n_++;
      return f;
    }
    std::int64_t n_ = 0;
  };
  auto frame_of = [](const cv::Mat& img) { return static_cast<int>(img.at<cv::Vec3b>(0, 0)[0]); };
  // Blurred and noisy: both images differ from the clean pair.
  for (const bool blur : {true, false}) {
    StereoSource clean_src, src;
    sim::CameraFaults f;
    (blur ? f.blur_probability : f.noise_burst_probability) = 0.999;
    sim::FaultyCamera cam(src, f, Rng(2));
    const camera::Frame clean = *clean_src.grab();
    const camera::Frame faulty = *cam.grab();
    EXPECT_GT(cv::norm(clean.image, faulty.image, cv::NORM_L1), 1000.0) << blur;
    EXPECT_GT(cv::norm(clean.right, faulty.right, cv::NORM_L1), 1000.0) << blur;
  }
  // Dropped and stale: whole pairs, both images of one frame (standard drops and spikes,
  // spikes made frequent).
  StereoSource src;
  sim::CameraFaults f = sim::standard_fault_profile().camera;
  f.latency_spike_probability = 0.2;
  f.blur_probability = f.noise_burst_probability = 0;
  sim::FaultyCamera cam(src, f, Rng(4));
  int stale = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto frame = cam.grab();
    if (!frame) continue;
    ASSERT_FALSE(frame->image.empty());
    ASSERT_FALSE(frame->right.empty()) << "a pair delivered without its right image";
    EXPECT_EQ(frame_of(frame->image), static_cast<int>(frame->index % 200));
    EXPECT_EQ(frame_of(frame->right), static_cast<int>(frame->index % 200) + 50)
        << "the right image of another frame";
    stale += frame->index != src.n_ - 1;
  }
  EXPECT_GT(cam.dropped(), 100);
  EXPECT_GT(stale, 100);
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
