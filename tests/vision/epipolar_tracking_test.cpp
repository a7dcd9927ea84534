// Image-mode tracking of the epipolar homing with detection in a worker thread: the merge at a
// fixed frame (and carried forward to it), replenishing, independence from the worker's timing,
// and the removal of tracks inconsistent with the two-view geometry estimated from the tracks.
#include <gtest/gtest.h>

#include <chrono>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "two_view_scene.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/vision/epipolar_perception.hpp"

using namespace visnav;
using namespace visnav::vision;

namespace {

const cv::Point2f kShift(1.5f, 0.5f);  // image motion per frame

cv::Mat texture() {
  cv::Mat noise(240, 320, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat out;
  cv::GaussianBlur(noise, out, cv::Size(0, 0), 2.0);
  cv::normalize(out, out, 0, 255, cv::NORM_MINMAX);
  return out;
}

/// Frame i: the reference moved by i * kShift (what a pure image translation looks like).
camera::Frame frame(const cv::Mat& ref, int i) {
  const cv::Mat a = (cv::Mat_<double>(2, 3) << 1, 0, i * kShift.x, 0, 1, i * kShift.y);
  camera::Frame f;
  cv::warpAffine(ref, f.image, a, ref.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  f.index = i;
  f.stamp = 0.1 * i;
  return f;
}

EpipolarImagePerception::Options async_options(int latency, int redetect_every) {
  EpipolarImagePerception::Options o;
  o.features.max_features = 400;
  o.tracking.enabled = true;
  o.tracking.asynchronous = true;
  o.tracking.latency_frames = latency;
  o.tracking.redetect_every = redetect_every;
  o.tracking.min_tracks = 8;
  return o;
}

/// Tracks whose current point is not where the translation puts its reference point (away
/// from the border, where the shifted frames show reflected content).
int off_motion(const EpipolarImagePerception& p, int frame_index, float tol_px = 1.0f) {
  int n = 0;
  for (const auto& t : p.tracks()) {
    if (t.cur.x < 20 || t.cur.y < 20 || t.cur.x > 300 || t.cur.y > 220) continue;
    const cv::Point2f d = t.cur - (t.ref + frame_index * kShift);
    n += d.dot(d) > tol_px * tol_px;
  }
  return n;
}

}  // namespace

TEST(EpipolarTracking, DetectionMergesAtItsFrameCarriedForward) {
  const cv::Mat ref = texture();
  EpipolarImagePerception p(ref, async_options(3, 100));
  for (int i = 0; i < 3; ++i) {
    const Observation obs = p.process(frame(ref, i));
    EXPECT_FALSE(p.last_detected()) << "frame " << i;
    EXPECT_EQ(p.track_count(), 0) << "frame " << i;
    EXPECT_FALSE(obs.valid);
  }
  p.process(frame(ref, 3));  // the detection of frame 0 merges here, moved to frame 3
  EXPECT_TRUE(p.last_detected());
  EXPECT_GT(p.track_count(), 50);
  EXPECT_EQ(off_motion(p, 3, 0.3f), 0);
  for (int i = 4; i < 8; ++i) {
    const Observation obs = p.process(frame(ref, i));
    EXPECT_FALSE(p.last_detected());
    EXPECT_TRUE(obs.valid);
    EXPECT_EQ(off_motion(p, i, 0.3f), 0) << "frame " << i;
  }
}

TEST(EpipolarTracking, DetectionsReplenishTracksRatherThanReplaceThem) {
  const cv::Mat ref = texture();
  auto o = async_options(2, 4);
  o.tracking.merge_budget = 10;  // the second detection hands over few matches
  EpipolarImagePerception p(ref, o);
  for (int i = 0; i <= 2; ++i) p.process(frame(ref, i));
  const int first = p.track_count();
  ASSERT_GT(first, 50);
  for (int i = 3; i <= 6; ++i) p.process(frame(ref, i));  // second detection: start 4, merge 6
  ASSERT_TRUE(p.last_detected());
  int from_first = 0, from_second = 0;
  for (const auto& t : p.tracks()) {
    from_first += t.born == 0;
    from_second += t.born == 4;
  }
  // Replacing would leave only the second detection's tracks.
  EXPECT_GE(from_first, 0.8 * first);
  EXPECT_GT(from_second, 0);
  EXPECT_GE(p.track_count(), first - 5);
  EXPECT_LE(p.track_count(), o.tracking.max_tracks);
}

TEST(EpipolarTracking, ResultsDoNotDependOnTheWorkersTiming) {
  const cv::Mat ref = texture();
  auto run = [&](int latency, int sleep_ms, int frames) {
    auto o = async_options(latency, 3);
    o.tracking.worker_hook = [sleep_ms](auto&, auto&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    };
    EpipolarImagePerception p(ref, o);
    std::vector<std::vector<cv::Point2f>> out;
    std::vector<double> waits;
    for (int i = 0; i < frames; ++i) {
      p.process(frame(ref, i));
      out.emplace_back();
      for (const auto& t : p.tracks()) out.back().push_back(t.cur);
      waits.push_back(*p.last_wait_ms());
    }
    return std::pair(out, waits);
  };
  const auto [fast, fast_waits] = run(2, 0, 12);
  const auto [slow, slow_waits] = run(2, 150, 12);
  ASSERT_EQ(fast.size(), slow.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    ASSERT_EQ(fast[i].size(), slow[i].size()) << "frame " << i;
    for (std::size_t j = 0; j < fast[i].size(); ++j) EXPECT_EQ(fast[i][j], slow[i][j]);
  }
  EXPECT_GT(slow_waits[2], 50.0);  // the late worker was waited for at its merge frame
  // Control: merging when ready (latency 0) never waits, so a slow worker changes the tracks
  // (three frames take milliseconds, the worker sleeps 800 ms; the destructor waits for it).
  const auto [ready, ready_waits] = run(0, 800, 3);
  for (const auto& tracks : ready) EXPECT_TRUE(tracks.empty());  // nothing merged yet
  for (double w : ready_waits) EXPECT_EQ(w, 0.0);
  EXPECT_FALSE(fast[2].empty());
}

TEST(EpipolarTracking, TracksInconsistentWithTheGeometryAreRemoved) {
  // Every 5th match of the detection gets a wrong reference point (as a wrong SIFT match does).
  const cv::Mat ref = texture();
  auto run = [&](bool filter, int strikes = 2, int last_frame = 2) {
    auto o = async_options(1, 100);
    o.tracking.epipolar_filter = filter;
    o.tracking.filter_strikes = strikes;
    o.tracking.worker_hook = [](auto& cur, auto& r) {
      (void)cur;
      Rng rng(5);
      for (std::size_t i = 0; i < r.size(); i += 5)
        r[i] += cv::Point2f(static_cast<float>(rng.uniform(-40, 40)),
                            static_cast<float>(rng.uniform(-40, 40)));
    };
    EpipolarImagePerception p(ref, o);
    p.process(frame(ref, 0));
    // Frame 1 merges; the filter counts a strike after each frame's estimate, and a track goes
    // at its `strikes`-th inconsistent frame in a row.
    for (int i = 1; i <= last_frame; ++i) p.process(frame(ref, i));
    return std::pair(p.track_count(), off_motion(p, last_frame, 3.0f));
  };
  const auto [with_tracks, with_off] = run(true);
  const auto [without_tracks, without_off] = run(false);
  EXPECT_GE(without_off, 8);  // control: the corrupted tracks stay without the filter
  EXPECT_LE(with_off, without_off / 5) << with_off << " of " << without_off;  // >= 80 % removed
  EXPECT_GT(with_tracks, 0.7 * without_tracks);  // and not much else
  // Two strikes (the default): one inconsistent frame is survived, which keeps one wrong F from
  // dropping the correct tracks; one strike drops them at once.
  const int off_after_one = run(false, 2, 1).second;
  EXPECT_GE(off_after_one, 8);
  EXPECT_EQ(run(true, 2, 1).second, off_after_one);
  EXPECT_LE(run(true, 1, 1).second, without_off / 5);
}

TEST(EpipolarTracking, ConsistencyMaskFollowsTheTrueInliers) {
  // measure_epipolar's per-correspondence flag (inlier of F or H) on a 3-D scene with exact
  // truth: 30 % random outliers.
  vision::testing::SceneSpec spec;
  spec.num_points = 300;
  spec.noise_px = 0.5;
  const vision::testing::Scene sc = vision::testing::make_scene(spec);
  EpipolarMeasureOptions o;
  o.assumed = sc.camera.intrinsics();
  std::vector<std::uint8_t> consistent;
  measure_epipolar(sc.x1, sc.x2, o, {}, &consistent);
  ASSERT_EQ(consistent.size(), sc.x1.size());
  int in = 0, in_kept = 0, out = 0, out_kept = 0;
  for (std::size_t i = 0; i < consistent.size(); ++i) {
    (sc.inlier[i] ? in : out) += 1;
    (sc.inlier[i] ? in_kept : out_kept) += consistent[i];
  }
  EXPECT_GT(in_kept, 0.95 * in);
  EXPECT_LT(out_kept, 0.05 * out);
}
