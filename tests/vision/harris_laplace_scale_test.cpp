// Harris-Laplace scale selection and descriptors at the characteristic scale, on a real image
// rescaled by a known factor (a pure-scale homography), with SIFT measured beside it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "visnav/vision/harris_laplace.hpp"
#include "visnav/vision/matching.hpp"

namespace visnav::vision {
namespace {

const std::string kData = std::string(VISNAV_SOURCE_DIR) + "/data/";
constexpr double kPixelTol = 1.5;  // in the smaller image
// One Harris-Laplace scale step (xi = 1.4): selected scales are quantised to it.
const double kScaleTol = std::log(1.4);

// cv::resize maps pixel centres as x' = (x + 0.5) / s - 0.5.
cv::Point2f rescaled(const cv::Point2f& p, double s) {
  return {static_cast<float>((p.x + 0.5) / s - 0.5), static_cast<float>((p.y + 0.5) / s - 0.5)};
}

struct Scores {
  double repeatability = 0;  // re-detected within kPixelTol at a consistent scale / min(n1, n2)
  double median_ratio = 0;   // median size1 / size2 over position-only re-detections
  double matching = 0;       // correct mutual-nearest descriptor matches / min(n1, n2)
  int correct = 0, correct_ratio = 0;  // correct matches without / with Lowe's ratio test 0.8
};

Scores score(const std::vector<cv::KeyPoint>& k1, const std::vector<cv::KeyPoint>& k2,
             const cv::Mat& d1, const cv::Mat& d2, double s) {
  Scores out;
  const double denom = static_cast<double>(std::min(k1.size(), k2.size()));
  if (denom == 0) return out;
  std::vector<double> ratios;
  int repeated = 0;
  for (const cv::KeyPoint& a : k1) {
    const cv::Point2f p = rescaled(a.pt, s);
    bool consistent = false;
    double nearest = kPixelTol, ratio = 0;
    for (const cv::KeyPoint& b : k2) {
      const double d = cv::norm(p - b.pt);
      if (d > kPixelTol) continue;
      const double r = a.size / b.size;
      if (std::abs(std::log(r / s)) <= kScaleTol) consistent = true;
      if (d <= nearest) nearest = d, ratio = r;
    }
    if (ratio > 0) ratios.push_back(ratio);
    repeated += consistent;
  }
  out.repeatability = repeated / denom;
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    out.median_ratio = ratios[ratios.size() / 2];
  }
  auto count_correct = [&](const MatchOptions& mo) {
    int correct = 0;
    for (const Match& m : match_descriptors(d1, d2, mo))
      correct += cv::norm(rescaled(k1[m.index1].pt, s) - k2[m.index2].pt) <= kPixelTol;
    return correct;
  };
  out.correct = count_correct({});
  MatchOptions ratio;
  ratio.ratio = 0.8;
  out.correct_ratio = count_correct(ratio);
  out.matching = out.correct / denom;
  return out;
}

TEST(HarrisLaplaceScale, SiftOctavePacking) {
  // Level k = 3 log2(size / 3.2): octave k / 3, layer k % 3 (SIFT's octave | layer << 8).
  cv::KeyPoint kp(10, 10, 3.2f);
  set_sift_octave(kp);
  EXPECT_EQ(kp.octave, 0);
  kp.size = 6.4f;  // one octave up
  set_sift_octave(kp);
  EXPECT_EQ(kp.octave, 1);
  kp.size = static_cast<float>(3.2 * std::pow(2.0, 2 + 2.0 / 3));
  set_sift_octave(kp);
  EXPECT_EQ(kp.octave & 255, 2);
  EXPECT_EQ((kp.octave >> 8) & 255, 2);
  kp.size = 1.0f;  // finer than SIFT's base blur: level 0, never an upsampled octave
  set_sift_octave(kp);
  EXPECT_EQ(kp.octave, 0);
}

// Real images rescaled by 1/1.5 and 1/2 (cv::resize, INTER_AREA): Harris-Laplace scales must
// follow the rescale, and describing each keypoint from the SIFT pyramid level of its scale
// ("own scale") is compared with describing all from the finest image ("octave 0", the old
// behaviour). Measured: with mutual nearest neighbours the two give the same correct matches in
// total (SIFT's 4x4 cells, each 3 sigma wide, already average the finest image's gradients);
// with Lowe's ratio test own-scale gives a few % more. Table in docs/two-view.md.
TEST(HarrisLaplaceScale, RescaledPairRepeatabilityAndMatching) {
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::printf(
      "| image | scale | detector | keypoints (orig / rescaled) | repeatability | median "
      "scale ratio | matching score, octave 0 | matching score, own scale | correct with ratio "
      "test "
      "0.8, octave 0 / own scale |\n");
  int total_before = 0, total_after = 0, ratio_before = 0, ratio_after = 0;
  for (const char* name : {"box_in_scene.png", "box.png", "chessboard/left01.jpg", "aloeL.jpg"}) {
    const cv::Mat a = cv::imread(kData + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(a.empty()) << name;
    for (double s : {1.5, 2.0}) {
      cv::Mat b;
      cv::resize(a, b, cv::Size(), 1 / s, 1 / s, cv::INTER_AREA);

      std::vector<cv::KeyPoint> h1 = detect_harris_laplace(a), h2 = detect_harris_laplace(b);
      ASSERT_GT(h2.size(), 50u) << name;
      cv::Mat d1, d2, d1_before, d2_before;
      sift->compute(a, h1, d1);
      sift->compute(b, h2, d2);
      std::vector<cv::KeyPoint> f1 = h1, f2 = h2;  // the old behaviour: all at octave 0
      for (auto* v : {&f1, &f2})
        for (cv::KeyPoint& k : *v) k.octave = 0;
      sift->compute(a, f1, d1_before);
      sift->compute(b, f2, d2_before);
      ASSERT_EQ(f1.size(), h1.size());  // compute() must not drop or reorder keypoints
      // Control: compute() does read the encoded level (otherwise the comparison is void).
      EXPECT_GT(cv::norm(d1 - d1_before), 100.0) << name;
      const Scores after = score(h1, h2, d1, d2, s);
      const Scores before = score(f1, f2, d1_before, d2_before, s);
      total_after += after.correct;
      total_before += before.correct;
      ratio_after += after.correct_ratio;
      ratio_before += before.correct_ratio;

      std::printf(
          "| %s | %.1f | Harris-Laplace | %zu / %zu | %.3f | %.2f | %.3f | %.3f | %d / %d |\n",
          name, s, h1.size(), h2.size(), after.repeatability, after.median_ratio, before.matching,
          after.matching, before.correct_ratio, after.correct_ratio);
      EXPECT_NEAR(after.median_ratio, s, 0.2 * s) << name;  // scale selection follows the rescale
      EXPECT_GT(after.repeatability, 0.4) << name;
      // SIFT beside it (control), except on aloeL.jpg (1282x1110: 23000 SIFT keypoints, over a
      // minute of this O(n^2) scoring and matching).
      if (a.cols > 1000) continue;
      std::vector<cv::KeyPoint> s1, s2;
      cv::Mat e1, e2;
      sift->detectAndCompute(a, cv::noArray(), s1, e1);
      sift->detectAndCompute(b, cv::noArray(), s2, e2);
      const Scores ref = score(s1, s2, e1, e2, s);

      std::printf("| %s | %.1f | SIFT | %zu / %zu | %.3f | %.2f | — | %.3f | — / %d |\n", name, s,
                  s1.size(), s2.size(), ref.repeatability, ref.median_ratio, ref.matching,
                  ref.correct_ratio);
      EXPECT_NEAR(ref.median_ratio, s, 0.2 * s) << name;
    }
  }
  std::printf(
      "correct Harris-Laplace matches in total: octave 0 %d, own scale %d; with the "
      "ratio test: %d, %d\n",
      total_before, total_after, ratio_before, ratio_after);
  // Mutual nearest neighbours: no regression (measured equal, 497 / 497); at most 5 % fewer.
  EXPECT_GE(total_after, 0.95 * total_before);
  // With the ratio test the own-scale descriptors are more distinctive: measured 479 vs 455
  // (+5 %, most of it aloeL.jpg at 2x); asserted: at least 2 % more correct matches.
  EXPECT_GT(ratio_after, 1.02 * ratio_before);
}

}  // namespace
}  // namespace visnav::vision
