// The stereo visual odometry across the camera faults of a real robot (sim::CameraFaults): a turn
// on the spot in the rendered outdoor scene with five frames dropped (the gap of a 1-5 frame
// burst at 5 Hz, 0.6 rad/s: ~290 px of image motion at f = 400 px, beyond max_flow_px) and a
// stale frame re-delivered after it. With the frames' stamps and the guided search the motion
// across the gap is measured; the controls without them lose it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/vision/image_quality.hpp"
#include "visnav/vision/visual_odometry.hpp"

namespace visnav::sim {
namespace {

constexpr double kDt = 0.2;     // 5 Hz
constexpr double kOmega = 0.6;  // rad/s: the exploration's max_omega

struct Pair {
  cv::Mat left, right;
  Eigen::Isometry3d world_T_left;
};

// Frame k of a turn on the spot (yaw kOmega k kDt, to the left).
const std::vector<Pair>& turn() {
  static const std::vector<Pair> pairs = [] {
    const OutdoorScene scene = make_outdoor_scene(reference_outdoor_scene_options());
    const camera::Intrinsics K{400, 400, 319.5, 239.5, 640, 480};
    RenderOptions ro;
    ro.noise_sigma = 1.0;
    Renderer renderer(camera::PinholeCamera(K), ro);
    Rng rng(5);
    std::vector<Pair> out;
    for (int k = 0; k < 12; ++k) {
      Pair p;
      p.world_T_left = camera_pose_on_ground(scene, 0.0, 0.0, kOmega * kDt * k, 0.6, 0.12);
      render_stereo_pair(renderer, scene.world, p.world_T_left, 0.12, p.left, p.right, nullptr,
                         &rng);
      out.push_back(std::move(p));
    }
    return out;
  }();
  return pairs;
}

struct Drive {
  int failed = 0;              // steps after the first with ok == false
  int stale = 0;               // frames refused as stale
  double yaw_error_deg = 0.0;  // of the last pose, against the truth
};

// Delivers frames 0, 1, 2, (3..7 dropped) 8, 9, 10, then frame 6 again (stale: a latency spike),
// then 11; with their capture stamps unless `stamps` is false.
Drive drive(bool stamps, bool guided) {
  const auto& pairs = turn();
  vision::VisualOdometryOptions o;
  o.geometry = {400.0, 0.12, 319.5, 239.5};
  o.guided_matching = guided;
  vision::StereoVisualOdometry vo(o);
  Drive d;
  const int order[] = {0, 1, 2, 8, 9, 10, 6, 11};
  for (const int k : order) {
    const double stamp = stamps ? k * kDt : std::numeric_limits<double>::quiet_NaN();
    const vision::VisualOdometryStep& s = vo.process(
        pairs[static_cast<std::size_t>(k)].left, pairs[static_cast<std::size_t>(k)].right, stamp);
    d.stale += s.stale;
    d.failed += k > 0 && !s.ok && !s.stale;
  }
  const Eigen::Isometry3d truth = pairs.front().world_T_left.inverse() * pairs[11].world_T_left;
  const Eigen::Isometry3d error = truth.inverse() * vo.pose();
  d.yaw_error_deg = Eigen::AngleAxisd(error.rotation()).angle() * 180.0 / M_PI;
  std::printf(
      "stamps %d guided %d: %d failed steps, %d stale refused, final rotation error %.2f "
      "deg (turned %.1f deg)\n",
      stamps, guided, d.failed, d.stale, d.yaw_error_deg, kOmega * kDt * 11 * 180 / M_PI);
  return d;
}

TEST(VisualOdometryGaps, TurnAcrossDroppedFramesAndAStaleFrame) {
  const Drive both = drive(true, true);
  EXPECT_EQ(both.failed, 0);
  EXPECT_EQ(both.stale, 1);
  EXPECT_LT(both.yaw_error_deg, 1.0);
  // Controls: the old pixel alone cannot find the features 290 px away; without stamps the gap
  // is predicted as one frame's motion and the stale frame is taken as the present.
  const Drive unguided = drive(true, false);
  EXPECT_GE(unguided.failed, 1);
  const Drive unstamped = drive(false, true);
  EXPECT_EQ(unstamped.stale, 0);
  EXPECT_GE(unstamped.failed, 1);
}

TEST(VisualOdometryGaps, StaleFrameChangesNothing) {
  const auto& pairs = turn();
  vision::VisualOdometryOptions o;
  o.geometry = {400.0, 0.12, 319.5, 239.5};
  vision::StereoVisualOdometry vo(o);
  vo.process(pairs[0].left, pairs[0].right, 0.0);
  vo.process(pairs[1].left, pairs[1].right, kDt);
  const Eigen::Isometry3d pose = vo.pose();
  const int frames = vo.frames();
  // The same stamp again and an older one: both refused, the pose and frame count unchanged.
  EXPECT_TRUE(vo.process(pairs[1].left, pairs[1].right, kDt).stale);
  EXPECT_TRUE(vo.process(pairs[0].left, pairs[0].right, 0.0).stale);
  EXPECT_FALSE(vo.process(pairs[0].left, pairs[0].right, 0.0).ok);
  EXPECT_TRUE(vo.pose().isApprox(pose));
  EXPECT_EQ(vo.frames(), frames);
  // The next fresh frame is measured against frame 1, as if the stale ones never came.
  const vision::VisualOdometryStep& s = vo.process(pairs[2].left, pairs[2].right, 2 * kDt);
  EXPECT_TRUE(s.ok);
  EXPECT_FALSE(s.stale);
  EXPECT_THROW(vo.process(pairs[3].left, pairs[3].right, std::numeric_limits<double>::infinity()),
               Error);
}

// The gate that refuses blurred and noisy frames (vision::SharpnessGate): the turn's frames pass
// (the view changes by 75 deg), a 7 px horizontal blur and a sigma-25 noise burst (the fault
// profile's) do not; a lasting change is accepted after max_refused frames.
TEST(SharpnessGate, RefusesBlurredAndNoisyFramesOfATurn) {
  const auto& pairs = turn();
  vision::SharpnessGate gate;
  Rng rng(11);
  int refused = 0;
  EXPECT_FALSE(gate.accept(pairs[0].left));  // the first frame: nothing to judge it against
  EXPECT_TRUE(gate.settling());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const cv::Mat& clean = pairs[k].left;
    if (k % 3 == 1) {
      cv::Mat blurred;
      cv::blur(clean, blurred, cv::Size(7, 1));
      EXPECT_FALSE(gate.accept(blurred)) << "blurred frame " << k;
      const double blur_ratio = gate.last_sharpness() / gate.reference();
      cv::Mat noise(clean.size(), CV_32FC3), noisy;
      cv::randn(noise, 0.0, 25.0);
      clean.convertTo(noisy, CV_32FC3);
      noisy += noise;
      noisy.convertTo(noisy, CV_8UC3);
      EXPECT_FALSE(gate.accept(noisy)) << "noisy frame " << k;
      std::printf("frame %zu: blurred %.2f, noisy %.1f of the reference\n", k, blur_ratio,
                  gate.last_sharpness() / gate.reference());
      refused += 2;
    }
    EXPECT_TRUE(gate.accept(clean)) << "clean frame " << k;
  }
  EXPECT_EQ(gate.refused(), refused);
  // A lasting change (here: the whole view blurred from now on) is the scene's, not a fault's.
  cv::Mat blurred;
  cv::blur(pairs[0].left, blurred, cv::Size(7, 1));
  for (int k = 0; k < vision::SharpnessGateOptions{}.max_refused; ++k)
    EXPECT_FALSE(gate.accept(blurred));
  EXPECT_TRUE(gate.accept(blurred));
  EXPECT_TRUE(gate.accept(blurred));
  EXPECT_THROW(gate.accept(cv::Mat()), Error);
  EXPECT_EQ(gate.refused(), refused + vision::SharpnessGateOptions{}.max_refused);
  vision::SharpnessGateOptions bad;
  bad.min_ratio = 1.5;
  EXPECT_THROW(vision::SharpnessGate{bad}, Error);
}

// A blurred first frame (the fault hit frame 0 of seed 25 of the stereo-mapping faults sweep):
// taken as the reference, it refused the sharp frames after it as "noisy" and seeded the map
// and the odometry; the map's occupied IoU fell from 0.33 to 0.18. Now the first frame is held
// back until the next agrees with it; one that disagrees holds back both, and the first of two
// sharp frames in a row starts the reference.
TEST(SharpnessGate, ABlurredFirstFrameIsNeverTheReference) {
  const auto& pairs = turn();
  cv::Mat blurred;
  cv::blur(pairs[0].left, blurred, cv::Size(7, 1));
  vision::SharpnessGate gate;
  EXPECT_FALSE(gate.accept(blurred));
  EXPECT_FALSE(gate.accept(pairs[1].left));  // disagrees with the blurred one: still settling
  EXPECT_TRUE(gate.settling());
  EXPECT_TRUE(gate.accept(pairs[2].left));  // agrees with frame 1: both are the reference
  EXPECT_FALSE(gate.settling());
  EXPECT_TRUE(gate.accept(pairs[3].left));
  cv::Mat later;
  cv::blur(pairs[4].left, later, cv::Size(7, 1));
  EXPECT_FALSE(gate.accept(later));  // judged against the sharp frames, not the blurred one
  EXPECT_EQ(gate.refused(), 1);  // the settling frames are not counted as refused
  EXPECT_TRUE(gate.accept(pairs[4].left));
}

}  // namespace
}  // namespace visnav::sim
