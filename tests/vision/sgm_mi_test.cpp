// SGM with the mutual-information cost (vision/sgm_mi.hpp) on the real Middlebury 2001 pairs
// (data/middlebury/, their published truth), with the radiometric change the MI cost is made for.
#include "visnav/vision/sgm_mi.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "visnav/core/error.hpp"
#include "visnav/vision/stereo.hpp"

namespace visnav::vision {
namespace {

struct Pair {
  cv::Mat left, right, truth;
  int range = 0;        // largest true disparity + 1: the left border left out
  int disparities = 0;  // searched, a multiple of 16 as the bench's
};

Pair load(const std::string& name) {
  const std::string dir = std::string(VISNAV_SOURCE_DIR) + "/data/middlebury/" + name + "/";
  const bool tsukuba = name == "tsukuba";
  Pair p;
  p.left = cv::imread(dir + (tsukuba ? "im3.png" : "im2.png"), cv::IMREAD_GRAYSCALE);
  p.right = cv::imread(dir + (tsukuba ? "im4.png" : "im6.png"), cv::IMREAD_GRAYSCALE);
  cv::imread(dir + (tsukuba ? "disp3.pgm" : "disp2.pgm"), cv::IMREAD_GRAYSCALE)
      .convertTo(p.truth, CV_32F, tsukuba ? 1.0 / 16.0 : 1.0 / 8.0);
  p.range = tsukuba ? 16 : 20;
  p.disparities = (p.range + 15) / 16 * 16;
  return p;
}

// A camera with another response: gamma 0.5 and a gain of 0.8 (I' = 0.8 * 255 (I / 255)^0.5).
cv::Mat tone_curve(const cv::Mat& grey) {
  cv::Mat lut(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i)
    lut.at<std::uint8_t>(i) = cv::saturate_cast<std::uint8_t>(0.8 * 255.0 * std::sqrt(i / 255.0));
  cv::Mat out;
  cv::LUT(grey, lut, out);
  return out;
}

// Bad 1 px and 2 px over all pixels with truth (holes count bad), the bench's measure.
DisparityErrorStats score(const Pair& p, const cv::Mat& right, SgmCost cost) {
  SgmOptions o;
  o.max_disparity = p.disparities;
  o.cost = cost;
  SgmMatcher m(o);
  return evaluate_disparity(m.compute(p.left, right), p.truth, p.range, 0);
}

// The scalar SGM the vectorised SgmMatcher::match replaced (as it was before the forward and
// backward sweeps, commit 4bd4056), on the absolute-difference table, with the first `paths` of
// its 8 path directions: one pass per path over the whole cost volume, unsigned 16-bit, arg-mins
// scalar. The vectorised matcher has to give exactly its disparity.
cv::Mat scalar_reference(const cv::Mat& left, const cv::Mat& right, const SgmOptions& o) {
  const int w = left.cols, h = left.rows, nd = o.max_disparity;
  constexpr std::uint16_t kBig = 0x3FFF;
  constexpr int kPaths[8][2] = {{1, 0},  {1, 1},   {0, 1},  {-1, 1},
                                {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  const int paths = o.paths;
  std::uint16_t table[256][256];
  for (int i = 0; i < 256; ++i)
    for (int k = 0; k < 256; ++k)
      table[i][k] = static_cast<std::uint16_t>(
          std::min<long>(o.max_cost, std::lround(o.ad_scale * std::abs(i - k))));
  const std::size_t volume = static_cast<std::size_t>(w) * h * nd;
  std::vector<std::uint16_t> cost(volume), sum(volume, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < nd; ++d)
        cost[(static_cast<std::size_t>(y) * w + x) * nd + d] =
            d <= x ? table[left.at<std::uint8_t>(y, x)][right.at<std::uint8_t>(y, x - d)]
                   : static_cast<std::uint16_t>(o.max_cost);
  const int stride = nd + 2;
  std::vector<std::uint16_t> rows(static_cast<std::size_t>(2) * w * stride, kBig);
  std::vector<std::uint16_t> zero(stride, kBig), mins(static_cast<std::size_t>(2) * w, 0);
  std::fill(zero.begin() + 1, zero.begin() + 1 + nd, std::uint16_t{0});
  for (int r = 0; r < paths; ++r) {
    const int dx = kPaths[r][0], dy = kPaths[r][1];
    const bool down = dy > 0 || (dy == 0 && dx > 0);
    for (int row = 0; row < h; ++row) {
      const int y = down ? row : h - 1 - row;
      std::uint16_t* cur = rows.data() + (row & 1) * w * stride;
      const std::uint16_t* prev_row = rows.data() + ((row & 1) ^ 1) * w * stride;
      std::uint16_t* cur_min = mins.data() + (row & 1) * w;
      const std::uint16_t* prev_min_row = mins.data() + ((row & 1) ^ 1) * w;
      for (int i = 0; i < w; ++i) {
        const int x = dx >= 0 ? i : w - 1 - i, px = x - dx;
        const bool start = px < 0 || px >= w || (dy != 0 && row == 0);
        const std::uint16_t* prev =
            start ? zero.data()
                  : (dy == 0 ? cur : prev_row) + static_cast<std::size_t>(px) * stride;
        const int prev_min = start ? 0 : (dy == 0 ? cur_min : prev_min_row)[px];
        const int ip = left.at<std::uint8_t>(y, x);
        const int iq = start ? ip : left.at<std::uint8_t>(y - dy, px);
        const int p2 = std::max(o.p1, o.p2 / std::max(1, std::abs(ip - iq)));
        const std::size_t at = (static_cast<std::size_t>(y) * w + x) * nd;
        std::uint16_t lowest = std::numeric_limits<std::uint16_t>::max();
        for (int d = 0; d < nd; ++d) {
          const int v = std::min({static_cast<int>(prev[d + 1]),
                                  std::min(prev[d], prev[d + 2]) + o.p1, prev_min + p2});
          const auto l = static_cast<std::uint16_t>(cost[at + d] + v - prev_min);
          cur[static_cast<std::size_t>(x) * stride + d + 1] = l;
          sum[at + d] = static_cast<std::uint16_t>(sum[at + d] + l);
          lowest = std::min(lowest, l);
        }
        cur_min[x] = lowest;
      }
    }
  }
  cv::Mat dl(h, w, CV_32F), dr(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint16_t* sp = sum.data() + (static_cast<std::size_t>(y) * w + x) * nd;
      const int inside = std::min(nd, x + 1);
      int best = 0;
      for (int d = 1; d < inside; ++d)
        if (sp[d] < sp[best]) best = d;
      float v = static_cast<float>(best);
      if (best > 0 && best + 1 < inside) {
        const float a = sp[best - 1], b = sp[best], c = sp[best + 1], den = a - 2.0f * b + c;
        v += den > 0.0f ? 0.5f * (a - c) / den : 0.0f;
      }
      dl.at<float>(y, x) = v;
      int best_r = 0;
      for (int d = 1; d < nd && x + d < w; ++d)
        if (sum[(static_cast<std::size_t>(y) * w + x + d) * nd + d] <
            sum[(static_cast<std::size_t>(y) * w + x + best_r) * nd + best_r])
          best_r = d;
      dr.at<float>(y, x) = static_cast<float>(best_r);
    }
  cv::medianBlur(dl, dl, 3);
  cv::medianBlur(dr, dr, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float& d = dl.at<float>(y, x);
      const int q = x - static_cast<int>(std::lround(d));
      if (q < 0 || q >= w || std::abs(d - dr.at<float>(y, q)) > o.lr_tolerance_px)
        d = std::numeric_limits<float>::infinity();
    }
  return dl;
}

// A random textured pair: the right image is the left shifted by 0..11 px in vertical bands
// (several disparities, occlusions at the band edges), with noise, so that ties, clipped left
// borders and every path's start are exercised.
void random_pair(int w, int h, std::uint32_t seed, cv::Mat& left, cv::Mat& right) {
  std::mt19937 rng(seed);
  left.create(h, w, CV_8U);
  right.create(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      left.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng() & 255);
  cv::GaussianBlur(left, left, cv::Size(3, 3), 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int shift = (x / 23 * 5 + y / 31 * 3) % 12;
      const int v =
          x + shift < w ? left.at<std::uint8_t>(y, x + shift) : static_cast<int>(rng() & 255);
      right.at<std::uint8_t>(y, x) =
          cv::saturate_cast<std::uint8_t>(v + static_cast<int>(rng() % 5) - 2);
    }
}

// The vectorised aggregation and selection against the scalar reference, bit for bit: disparity
// counts that do and do not fill whole 8-lane vectors, the 8-path default and the one-sweep 5 and
// 4 paths, P2 at its largest.
TEST(SgmMi, VectorisedMatchesTheScalarReferenceExactly) {
  int compared = 0;
  for (const int nd : {2, 13, 16, 40})
    for (const int paths : {8, 5, 4}) {
      cv::Mat left, right;
      random_pair(97 + nd, 45, static_cast<std::uint32_t>(nd * 10 + paths), left, right);
      SgmOptions o;
      o.cost = SgmCost::kAbsoluteDifference;
      o.max_disparity = nd;
      o.paths = paths;
      o.peak_filter_px = 0;  // the reference has no post-processing
      if (nd == 13) o.p2 = 4096, o.max_cost = 4095, o.ad_scale = 40.0;
      SgmMatcher m(o);
      const cv::Mat got = m.compute(left, right).clone();
      const cv::Mat want = scalar_reference(left, right, o);
      // +inf == +inf compares equal
      EXPECT_EQ(cv::countNonZero(got != want), 0) << "nd " << nd << " paths " << paths;
      EXPECT_GT(cv::countNonZero(want < 1e9f), want.total() / 2) << "nd " << nd;  // not all holes
      // and again with the buffers of the first call (smaller, then larger images reuse them)
      cv::Mat small_l, small_r;
      random_pair(60 + nd, 30, 99, small_l, small_r);
      EXPECT_EQ(
          cv::countNonZero(m.compute(small_l, small_r) != scalar_reference(small_l, small_r, o)),
          0);
      ++compared;
    }
  EXPECT_EQ(compared, 12);
}

// Measured (build/dev/tests/vision_tests --gtest_filter='SgmMi.*', 2026-12-24), bad 1 / 2 px
// over all pixels with truth, holes bad, with the peak filter: tsukuba MI 7.51 / 6.16 %, AD 8.66
// %; venus MI 4.07 / 3.16 %, AD 4.65 % (without it MI 7.39 / 6.00 and 4.05 / 3.13 %, AD 8.45 /
// 7.05 and 4.64 / 3.61 %: its removed segments count as holes). Bounds with about 1.5 points of
// room.
TEST(SgmMi, MiddleburyPairsWithinMeasuredBounds) {
  struct Bound {
    const char* name;
    double bad1, bad2;
  };
  for (const Bound& b : {Bound{"tsukuba", 0.09, 0.075}, Bound{"venus", 0.055, 0.045}}) {
    const Pair p = load(b.name);
    ASSERT_FALSE(p.left.empty() || p.right.empty() || p.truth.empty()) << b.name;
    const DisparityErrorStats mi = score(p, p.right, SgmCost::kMutualInformation);
    std::printf("%s: bad1_all %.4f bad2_all %.4f density %.4f\n", b.name, mi.bad1_all, mi.bad2_all,
                mi.density);
    EXPECT_LT(mi.bad1_all, b.bad1) << b.name;
    EXPECT_LT(mi.bad2_all, b.bad2) << b.name;
    EXPECT_GT(mi.density, 0.9) << b.name;
  }
}

// Peak filtering (section 3.4.1): with it no segment of fewer than 20 pixels (4-neighbours within
// 1 px) is left, which a second pass of the same filter confirms by removing nothing; without it
// the same map has such segments (the control).
TEST(SgmMi, PeakFilterLeavesNoSmallSegment) {
  const Pair p = load("tsukuba");
  ASSERT_FALSE(p.left.empty() || p.right.empty());
  auto small_segment_pixels = [](const cv::Mat& d) {
    cv::Mat f(d.size(), CV_16S);
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x)
        f.at<std::int16_t>(y, x) = std::isfinite(d.at<float>(y, x))
                                       ? static_cast<std::int16_t>(std::lround(16 * d.at<float>(y, x)))
                                       : -16;
    const cv::Mat before = f.clone();
    cv::filterSpeckles(f, -16, 20, 16);
    return cv::countNonZero(f != before);
  };
  SgmOptions o;
  o.max_disparity = 16;
  o.peak_filter_px = 0;
  const cv::Mat raw = SgmMatcher(o).compute(p.left, p.right).clone();
  o.peak_filter_px = 20;
  const cv::Mat filtered = SgmMatcher(o).compute(p.left, p.right).clone();
  const int removed = small_segment_pixels(raw);
  std::printf("tsukuba: %d pixels in segments under 20 px without the peak filter\n", removed);
  EXPECT_GT(removed, 50);
  EXPECT_EQ(small_segment_pixels(filtered), 0);
  EXPECT_EQ(cv::countNonZero(filtered < 1e9f), cv::countNonZero(raw < 1e9f) - removed);
  SgmOptions bad;
  bad.peak_filter_px = -1;
  EXPECT_THROW(SgmMatcher{bad}, Error);
}

// The paper's claim for MI (Hirschmueller 2008, section 3.1.2: MI models a joint, not an
// identity, relation of the intensities): after a nonlinear tone curve on the right image MI
// matches about as well as before, while the same SGM with an absolute-difference cost (the
// control, as good as MI on the unchanged pair) falls apart. Measured: MI tsukuba 7.39 %, venus
// 4.26 % bad 1 px (unchanged pair: 7.51 / 4.07 %); AD 93.9 / 68.1 % (8.66 / 4.65 %).
TEST(SgmMi, MutualInformationSurvivesAToneCurveWhereAbsoluteDifferenceFails) {
  for (const char* name : {"tsukuba", "venus"}) {
    const Pair p = load(name);
    const cv::Mat toned = tone_curve(p.right);
    const DisparityErrorStats mi = score(p, p.right, SgmCost::kMutualInformation);
    const DisparityErrorStats mi_toned = score(p, toned, SgmCost::kMutualInformation);
    const DisparityErrorStats ad = score(p, p.right, SgmCost::kAbsoluteDifference);
    const DisparityErrorStats ad_toned = score(p, toned, SgmCost::kAbsoluteDifference);
    std::printf("%s bad1_all: MI %.4f toned %.4f, AD %.4f toned %.4f\n", name, mi.bad1_all,
                mi_toned.bad1_all, ad.bad1_all, ad_toned.bad1_all);
    EXPECT_LT(mi_toned.bad1_all, mi.bad1_all + 0.01) << name;
    EXPECT_LT(ad.bad1_all, 0.10) << name;  // the control works on the unchanged pair
    EXPECT_GT(ad_toned.bad1_all, 0.5) << name;
    EXPECT_GT(ad_toned.bad1_all, 5.0 * mi_toned.bad1_all) << name;
  }
}

// The hierarchy's random start is seeded: the same seed gives the same map, another one a map
// about as good (the coarse levels forget their start).
TEST(SgmMi, SeededAndDeterministic) {
  const Pair p = load("tsukuba");
  SgmOptions o;
  o.max_disparity = p.disparities;
  SgmMatcher a(o), b(o);
  const cv::Mat da = a.compute(p.left, p.right).clone();
  const cv::Mat db = b.compute(p.left, p.right);
  EXPECT_EQ(cv::norm(da != db, cv::NORM_L1), 0.0);
  o.seed = 7;
  SgmMatcher c(o);
  const cv::Mat dc = c.compute(p.left, p.right);
  EXPECT_LT(std::abs(evaluate_disparity(dc, p.truth, p.range, 0).bad1_all -
                     evaluate_disparity(da, p.truth, p.range, 0).bad1_all),
            0.01);
}

// StereoMatcher dispatches on DisparityOptions::cost: with the texture filter off and SGM's own
// sub-pixel fit its disparity is SgmMatcher's.
TEST(SgmMi, StereoMatcherDispatchesToSgmMi) {
  const Pair p = load("venus");
  DisparityOptions o;
  o.max_disparity = p.disparities;
  o.cost = DisparityCost::kMutualInformation;
  o.min_texture = 0.0;
  StereoMatcher stereo(o);
  const DisparityResult& r = stereo.compute(p.left, p.right);
  SgmOptions s;
  s.max_disparity = p.disparities;
  SgmMatcher sgm(s);
  const cv::Mat& d = sgm.compute(p.left, p.right);
  // +inf == +inf compares equal
  EXPECT_EQ(cv::countNonZero(r.disparity != d), 0);
  EXPECT_NEAR(r.density, static_cast<double>(cv::countNonZero(d < 1e9f)) / d.total(), 1e-12);
  // The default stays SGBM: its map differs.
  DisparityOptions sgbm;
  sgbm.max_disparity = p.disparities;
  sgbm.min_texture = 0.0;
  EXPECT_GT(cv::countNonZero(compute_disparity(p.left, p.right, sgbm).disparity != d), 1000);
}

// Our dense post-processing (right view from the left map, background-side fill) runs on the
// SGM-MI map as on SGBM's. Measured bad 1 px over all pixels: tsukuba 7.51 -> 4.72 %, venus
// 4.07 -> 3.12 %, density 0.957 / 0.979 -> 0.995 / 0.994 (before the peak filter 7.39 -> 4.89 %
// and 4.05 -> 3.22 %).
TEST(SgmMi, DenseFillOnTheMutualInformationMap) {
  for (const char* name : {"tsukuba", "venus"}) {
    const Pair p = load(name);
    DisparityOptions o;
    o.max_disparity = p.disparities;
    o.cost = DisparityCost::kMutualInformation;
    o.dense = true;
    const DisparityErrorStats dense =
        evaluate_disparity(compute_disparity(p.left, p.right, o).disparity, p.truth, p.range, 0);
    const DisparityErrorStats plain = score(p, p.right, SgmCost::kMutualInformation);
    std::printf("%s dense: bad1_all %.4f bad2_all %.4f density %.4f\n", name, dense.bad1_all,
                dense.bad2_all, dense.density);
    EXPECT_GT(dense.density, 0.985) << name;
    EXPECT_LT(dense.bad1_all, plain.bad1_all - 0.005) << name;
  }
  DisparityOptions right_pass;  // the right SGBM pass has no MI counterpart
  right_pass.cost = DisparityCost::kMutualInformation;
  right_pass.dense = true;
  right_pass.right_from_left = false;
  EXPECT_THROW(StereoMatcher{right_pass}, Error);
}

TEST(SgmMi, BadOptionsAndInputsThrow) {
  const auto bad = [](auto edit) {
    SgmOptions o;
    edit(o);
    return o;
  };
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.max_disparity = 1; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.p1 = 500, o.p2 = 400; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.p2 = 5000; })), Error);  // 16-bit sums
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.max_cost = 4096; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.coarsest_scale = 12; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.coarsest_iterations = 0; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.mi_scale = 0.0; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.parzen_sigma = -1.0; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.lr_tolerance_px = 0.0; })), Error);
  EXPECT_THROW(SgmMatcher(bad([](SgmOptions& o) { o.paths = 6; })), Error);
  EXPECT_NO_THROW(SgmMatcher(SgmOptions{}));  // the control: the defaults are valid

  DisparityOptions wls;
  wls.cost = DisparityCost::kMutualInformation;
  wls.wls_filter = true;
  EXPECT_THROW(StereoMatcher{wls}, Error);
  DisparityOptions bad_mi;
  bad_mi.cost = DisparityCost::kMutualInformation;
  bad_mi.mi.p2 = 9000;
  EXPECT_THROW(StereoMatcher{bad_mi}, Error);

  SgmOptions o;
  o.max_disparity = 16;
  SgmMatcher m(o);
  const cv::Mat grey(64, 80, CV_8U, cv::Scalar(100));
  EXPECT_THROW(m.compute(grey, cv::Mat(64, 81, CV_8U, cv::Scalar(100))), Error);  // sizes
  EXPECT_THROW(m.compute(cv::Mat(64, 80, CV_8UC3), grey), Error);                 // colour
  EXPECT_THROW(m.compute(cv::Mat(), grey), Error);                                // empty
  EXPECT_THROW(m.compute(grey(cv::Rect(0, 0, 16, 64)), grey(cv::Rect(0, 0, 16, 64))), Error);
  EXPECT_THROW(m.compute(grey(cv::Rect(0, 0, 80, 40)), grey(cv::Rect(0, 0, 80, 40))), Error);
  EXPECT_NO_THROW(m.compute(grey, grey));  // 1/16 of 80x64 is 5x4: the smallest accepted
}

}  // namespace
}  // namespace visnav::vision
