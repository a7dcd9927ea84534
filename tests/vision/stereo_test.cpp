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

// Random-dot pair: background plane at disparity 20 and a square at disparity 36 (integer and
// half-pixel shifts of a smooth random texture), with the true left disparity.
void random_dot_pair(cv::Mat& left, cv::Mat& right, cv::Mat& truth) {
  const int w = 320, h = 240;
  cv::Mat tex(h, w + 80, CV_32F);
  cv::RNG rng(7);
  rng.fill(tex, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 0.8);
  left.create(h, w, CV_8U);
  right.create(h, w, CV_8U);
  truth.create(h, w, CV_32F);
  cv::Mat right_f(h, w, CV_32F);
  // right(x) = left(x + d(x)): sample the texture at x + 40 (left) and x + 40 + d (right).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool in_square = x >= 130 && x < 230 && y >= 70 && y < 170;
      const float d = in_square ? 36.0f : 20.0f;
      truth.at<float>(y, x) = d;
      left.at<uchar>(y, x) = cv::saturate_cast<uchar>(tex.at<float>(y, x + 40));
    }
  for (int y = 0; y < h; ++y)
    for (int xr = 0; xr < w; ++xr) {
      // The right pixel xr sees the left pixel xl = xr + d; the square occludes the background.
      const int xs = xr + 36;
      const bool sq = xs >= 130 && xs < 230 && y >= 70 && y < 170;
      const int xl = sq ? xs : xr + 20;
      right.at<uchar>(y, xr) =
          xl < w ? left.at<uchar>(y, xl) : cv::saturate_cast<uchar>(tex.at<float>(y, xl + 40));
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

TEST(Stereo, BadInputs) {
  cv::Mat a(240, 320, CV_8U, cv::Scalar(0)), b(240, 300, CV_8U, cv::Scalar(0));
  EXPECT_THROW(compute_disparity(a, b), Error);
  EXPECT_THROW(compute_disparity(cv::Mat(), a), Error);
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
