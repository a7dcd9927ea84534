// Disparity (on a synthetic random-dot pair with known disparity), PFM I/O, eq. (1) point cloud.
#include "visnav/vision/stereo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/vision/point_cloud.hpp"

namespace visnav::vision {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Random-dot pair: background plane at disparity 20 and a square at disparity 36, each surface
// with its own smooth random texture (so the pair is physical: the background the square hides in
// one view is not a copy of the square), with the true left disparity.
void random_dot_pair(cv::Mat& left, cv::Mat& right, cv::Mat& truth) {
  const int w = 320, h = 240;
  cv::Mat back(h, w + 80, CV_32F), front(h, w + 80, CV_32F);
  cv::RNG rng(7);
  rng.fill(back, cv::RNG::UNIFORM, 0.0, 255.0);
  rng.fill(front, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(back, back, cv::Size(0, 0), 0.8);
  cv::GaussianBlur(front, front, cv::Size(0, 0), 0.8);
  left.create(h, w, CV_8U);
  right.create(h, w, CV_8U);
  truth.create(h, w, CV_32F);
  auto in_square = [](int x, int y) { return x >= 130 && x < 230 && y >= 70 && y < 170; };
  // Surfaces are textured in left-image coordinates: the left pixel x sees texture column x, the
  // right pixel xr sees the surface point of left column xr + d.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool sq = in_square(x, y);
      truth.at<float>(y, x) = sq ? 36.0f : 20.0f;
      left.at<uchar>(y, x) = cv::saturate_cast<uchar>(sq ? front.at<float>(y, x)
                                                         : back.at<float>(y, x));
      const bool sq_r = in_square(x + 36, y);  // the square occludes the background
      right.at<uchar>(y, x) = cv::saturate_cast<uchar>(sq_r ? front.at<float>(y, x + 36)
                                                            : back.at<float>(y, x + 20));
    }
}

TEST(Stereo, RandomDotDisparityIsAccurate) {
  cv::Mat l, r, truth;
  random_dot_pair(l, r, truth);
  DisparityOptions o;
  o.max_disparity = 48;
  o.min_texture = 0.0;
  const DisparityResult d = compute_disparity(l, r, o);
  ASSERT_EQ(d.disparity.type(), CV_32F);
  const DisparityErrorStats s = evaluate_disparity(d.disparity, truth, 48, 4);
  EXPECT_GT(s.density, 0.9);
  EXPECT_LT(s.bad1, 0.03);
  EXPECT_LT(s.median_abs_px, 0.25);
  // Invalid pixels (left band without a partner) are +inf.
  EXPECT_TRUE(std::isinf(d.disparity.at<float>(100, 2)));
}

// A plane at a fractional disparity: the right image samples the left's smooth texture
// `disparity` px further along (linear interpolation between texels of a texture smoothed
// enough for it to be exact to a fraction of a grey level).
void fractional_pair(double disparity, cv::Mat& left, cv::Mat& right) {
  const int w = 320, h = 120;
  cv::Mat tex(h, w + 80, CV_32F);
  cv::RNG rng(11);
  rng.fill(tex, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.5);
  cv::normalize(tex, tex, 0.0, 255.0, cv::NORM_MINMAX);
  left.create(h, w, CV_8U);
  right.create(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      left.at<uchar>(y, x) = cv::saturate_cast<uchar>(tex.at<float>(y, x));
      const double u = x + disparity;
      const int u0 = static_cast<int>(std::floor(u));
      const double a = u - u0;
      right.at<uchar>(y, x) = cv::saturate_cast<uchar>((1 - a) * tex.at<float>(y, u0) +
                                                       a * tex.at<float>(y, u0 + 1));
    }
}

// Mean |error| of the valid disparities right of the search band (the plane is everywhere).
double mean_abs_error(const cv::Mat& d, double truth, int band) {
  double sum = 0.0;
  int n = 0;
  for (int y = 8; y < d.rows - 8; ++y)
    for (int x = band + 8; x < d.cols - 8; ++x)
      if (std::isfinite(d.at<float>(y, x))) sum += std::abs(d.at<float>(y, x) - truth), ++n;
  return n ? sum / n : 1e9;
}

TEST(Stereo, SubpixelRefitRemovesSgbmPixelLocking) {
  DisparityOptions o;
  o.max_disparity = 32;
  o.min_texture = 0.0;
  for (const double fraction : {0.25, 0.5}) {
    SCOPED_TRACE(fraction);
    cv::Mat l, r;
    fractional_pair(20.0 + fraction, l, r);
    DisparityOptions sad = o, ssd = o;
    sad.subpixel = Subpixel::kEquiangularSad;
    sad.subpixel_window = 11;
    ssd.subpixel = Subpixel::kParabolaSsd;
    ssd.subpixel_window = 11;
    const double e_sgbm = mean_abs_error(compute_disparity(l, r, o).disparity, 20 + fraction, 32);
    const double e_sad = mean_abs_error(compute_disparity(l, r, sad).disparity, 20 + fraction, 32);
    const double e_ssd = mean_abs_error(compute_disparity(l, r, ssd).disparity, 20 + fraction, 32);
    std::printf("fraction %.2f: mean |error| SGBM %.3f, SAD equiangular %.3f, SSD parabola %.3f\n",
                fraction, e_sgbm, e_sad, e_ssd);
    // Measured: 0.143 / 0.023 / 0.026 px at 0.25, 0.172 / 0.086 / 0.087 px at 0.5 (where the
    // interpolated right image is smoothest, so its residual cost is least symmetric).
    EXPECT_LT(e_sad, 0.6 * e_sgbm);
    EXPECT_LT(e_ssd, 0.6 * e_sgbm);
  }
  DisparityOptions bad = o;
  bad.subpixel_window = 4;
  EXPECT_THROW(bad.validate(), visnav::Error);
}

TEST(Stereo, TextureFilterRemovesFlatRegions) {
  cv::Mat l, r, truth;
  random_dot_pair(l, r, truth);
  l(cv::Rect(60, 10, 60, 40)).setTo(128);
  r(cv::Rect(40, 10, 60, 40)).setTo(128);
  auto valid_in_flat_region = [&](double min_texture) {
    DisparityOptions o;
    o.max_disparity = 48;
    o.min_texture = min_texture;
    const DisparityResult d = compute_disparity(l, r, o);
    int valid = 0;
    for (int y = 20; y < 40; ++y)
      for (int x = 75; x < 105; ++x) valid += std::isfinite(d.disparity.at<float>(y, x));
    return valid;
  };
  EXPECT_EQ(valid_in_flat_region(DisparityOptions{}.min_texture), 0);
  // Control: without the filter the matcher does report (arbitrary) disparities there, so the
  // zero above is the filter's doing. Measured: all 600 pixels valid.
  EXPECT_GT(valid_in_flat_region(0.0), 540);
}

// Hirschmueller's post-processing on the random-dot pair, whose truth includes the occlusion: the
// 16 px band left of the square (disparity 36 over 20) is background the right camera cannot see.
TEST(Stereo, DenseFillsOcclusionsFromTheBackground) {
  cv::Mat l, r, truth;
  random_dot_pair(l, r, truth);
  DisparityOptions o;
  o.max_disparity = 48;
  const DisparityResult plain = compute_disparity(l, r, o);
  o.dense = true;
  const DisparityResult dense = compute_disparity(l, r, o);
  ASSERT_EQ(dense.confidence.type(), CV_32F);
  EXPECT_GT(dense.occluded, 16 * 80);  // the band, ~16 x 100 pixels
  auto band = [&](const cv::Mat& d, int& valid, int& background) {
    valid = background = 0;
    for (int y = 75; y < 165; ++y)
      for (int x = 115; x < 129; ++x) {
        const float v = d.at<float>(y, x);
        valid += std::isfinite(v);
        background += std::isfinite(v) && std::abs(v - 20.0f) <= 1.0f;
      }
  };
  int pv = 0, pb = 0, dv = 0, db = 0;
  band(plain.disparity, pv, pb);
  band(dense.disparity, dv, db);
  const int n = 90 * 14;
  std::printf("occluded band (%d px): plain valid %d background %d; dense valid %d background %d\n",
              n, pv, pb, dv, db);
  EXPECT_LT(pv, n / 2);       // control: the plain pipeline leaves the band mostly empty
  EXPECT_GT(dv, n * 98 / 100);  // dense fills it ...
  EXPECT_GT(db, n * 95 / 100);  // ... from the background side, not with the square's 36
  const DisparityErrorStats sp = evaluate_disparity(plain.disparity, truth, 48, 4);
  const DisparityErrorStats sd = evaluate_disparity(dense.disparity, truth, 48, 4);
  std::printf("random dot: plain density %.3f bad2 %.4f bad2(invalid=bad) %.4f; dense density "
              "%.3f bad2 %.4f bad2(invalid=bad) %.4f\n",
              sp.density, sp.bad2, sp.bad2_all, sd.density, sd.bad2, sd.bad2_all);
  // Measured: plain density 0.976, bad2 0.0264 with holes counted bad; dense 0.994 and 0.0090.
  EXPECT_GT(sd.density, 0.99);
  EXPECT_LT(sd.bad2_all, 0.012);
  EXPECT_GT(sp.bad2_all, 0.02);  // control: the old pipeline fails that bound
}

TEST(Stereo, BadInputs) {
  cv::Mat a(240, 320, CV_8U, cv::Scalar(0)), b(240, 300, CV_8U, cv::Scalar(0));
  EXPECT_THROW(compute_disparity(a, b), Error);
  EXPECT_THROW(compute_disparity(cv::Mat(), a), Error);
  // All black (a camera in the dark): no answer anywhere, not an error (a robot keeps going; the
  // CLI rejects such a pair itself). Dense mode must not invent disparities there either.
  DisparityOptions dense;
  dense.dense = true;
  EXPECT_EQ(compute_disparity(a, a, dense).density, 0.0);
  cv::Mat l, r, truth;
  random_dot_pair(l, r, truth);
  EXPECT_LT(compute_disparity(l, cv::Mat(l.size(), CV_8U, cv::Scalar(0)), dense).density, 0.05);
  DisparityOptions o;
  o.block_size = 4;
  EXPECT_THROW(StereoMatcher{o}, Error);
  StereoGeometry g;
  g.baseline_m = 0.0;
  EXPECT_THROW(g.validate(), Error);
}

TEST(Stereo, PfmRoundTripKeepsInfinity) {
  cv::Mat d(5, 7, CV_32F);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) d.at<float>(y, x) = 10.0f * y + x + 0.25f;
  d.at<float>(2, 3) = kInf;
  const std::string p = ::testing::TempDir() + "/d.pfm";
  write_pfm(p, d);
  const cv::Mat back = read_pfm(p);
  ASSERT_EQ(back.size(), d.size());
  EXPECT_TRUE(std::isinf(back.at<float>(2, 3)));
  EXPECT_FLOAT_EQ(back.at<float>(4, 6), 46.25f);
  EXPECT_FLOAT_EQ(back.at<float>(0, 0), 0.25f);
  EXPECT_THROW(read_pfm(::testing::TempDir() + "/missing.pfm"), Error);
}

// Headers that promise more pixels than the file holds (read_pfm trusted them and allocated and
// read w x h floats), absurd sizes and truncated files are Errors, not allocations.
TEST(Stereo, PfmRejectsLyingHeadersAndTruncatedFiles) {
  const std::string p = ::testing::TempDir() + "/bad.pfm";
  auto read_bytes = [&](const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
    return read_pfm(p);
  };
  const std::string four_pixels(16, '\0');
  EXPECT_EQ(read_bytes("Pf\n2 2\n-1\n" + four_pixels).size(), cv::Size(2, 2));  // control
  EXPECT_THROW(read_bytes("Pf\n2 3\n-1\n" + four_pixels), Error);               // 6 promised
  EXPECT_THROW(read_bytes("Pf\n2 2\n-1\n" + four_pixels.substr(0, 15)), Error);  // cut short
  EXPECT_THROW(read_bytes("Pf\n100000 100000\n-1\n" + four_pixels), Error);
  EXPECT_THROW(read_bytes("Pf\n2147483647 2147483647\n-1\n"), Error);
  EXPECT_THROW(read_bytes("Pf\n-2 2\n-1\n" + four_pixels), Error);
  EXPECT_THROW(read_bytes("Pf\n2 2\nnan\n" + four_pixels), Error);
  EXPECT_THROW(read_bytes("Pf\n2 2\n-1"), Error);  // nothing after the scale
  EXPECT_THROW(read_bytes("PF\n2 2\n-1\n" + four_pixels), Error);  // colour PFM
}

TEST(PointCloud, Equation1) {
  const StereoGeometry g{400.0, 0.12, 319.5, 239.5};
  cv::Mat d(480, 640, CV_32F, cv::Scalar(kInf));
  d.at<float>(100, 500) = 24.0f;  // Z = 400 * 0.12 / 24 = 2 m
  d.at<float>(10, 10) = 0.5f;     // 96 m: beyond max depth
  const PointCloud c = disparity_to_cloud(d, g);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c.points[0].z(), 2.0, 1e-6);
  EXPECT_NEAR(c.points[0].x(), 2.0 * (500 - 319.5) / 400.0, 1e-5);
  EXPECT_NEAR(c.points[0].y(), 2.0 * (100 - 239.5) / 400.0, 1e-5);
  EXPECT_NEAR(g.depth(g.disparity(3.7)), 3.7, 1e-12);
}

}  // namespace
}  // namespace visnav::vision
