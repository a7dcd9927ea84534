#include "visnav/vision/stereo.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>
#include <vector>

#include "visnav/core/error.hpp"

namespace visnav::vision {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

void to_grey(const cv::Mat& in, cv::Mat& out, const char* which) {
  require(!in.empty(), "stereo: {} image is empty", which);
  require(in.depth() == CV_8U, "stereo: {} image must be 8-bit", which);
  if (in.channels() == 3)
    cv::cvtColor(in, out, cv::COLOR_BGR2GRAY);
  else if (in.channels() == 4)
    cv::cvtColor(in, out, cv::COLOR_BGRA2GRAY);
  else
    in.copyTo(out);
}

int num_disparities(const DisparityOptions& o) { return (o.max_disparity + 15) / 16 * 16; }

// Fixed-point CV_16S disparity (x16) -> float pixels, invalid (< 0 or the minDisparity-1 marker)
// -> +inf. Returns the number of valid pixels.
int convert_disparity(const cv::Mat& raw, cv::Mat& out) {
  out.create(raw.size(), CV_32F);
  int valid = 0;
  for (int y = 0; y < raw.rows; ++y) {
    const std::int16_t* r = raw.ptr<std::int16_t>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x) {
      if (r[x] > 0) {
        o[x] = static_cast<float>(r[x]) * (1.0f / 16.0f);
        ++valid;
      } else {
        o[x] = kInf;
      }
    }
  }
  return valid;
}

}  // namespace

void StereoGeometry::validate() const {
  require(std::isfinite(focal_px) && focal_px > 0.0, "stereo geometry: focal length must be > 0, "
          "got {}", focal_px);
  require(std::isfinite(baseline_m) && baseline_m > 0.0,
          "stereo geometry: baseline must be > 0, got {}", baseline_m);
  require(std::isfinite(cu) && std::isfinite(cv), "stereo geometry: principal point not finite");
}

void DisparityOptions::validate() const {
  require(max_disparity >= 1 && max_disparity <= 1024,
          "stereo: max disparity must be in 1..1024, got {}", max_disparity);
  require(block_size >= 1 && block_size % 2 == 1 && block_size <= 31,
          "stereo: block size must be odd in 1..31, got {}", block_size);
  require(uniqueness_ratio >= 0 && uniqueness_ratio < 100,
          "stereo: uniqueness ratio must be in 0..99, got {}", uniqueness_ratio);
  require(speckle_window >= 0 && speckle_range >= 0, "stereo: speckle parameters must be >= 0");
  require(min_texture >= 0.0 && texture_window >= 1 && texture_window % 2 == 1,
          "stereo: min texture must be >= 0 and the texture window odd, got {} and {}",
          min_texture, texture_window);
  require(p1 >= 0 && p2 >= 0 && (p1 == 0 || p2 == 0 || p2 > p1),
          "stereo: SGM penalties need 0 <= P1 < P2, got P1={} P2={}", p1, p2);
}

StereoMatcher::StereoMatcher(const DisparityOptions& options) : options_(options) {
  options_.validate();
  const int b = options_.block_size;
  const int p1 = options_.p1 > 0 ? options_.p1 : 8 * b * b;
  const int p2 = options_.p2 > 0 ? options_.p2 : 32 * b * b;
  auto sgbm = cv::StereoSGBM::create(0, num_disparities(options_), b, p1, p2,
                                     options_.lr_max_diff, options_.prefilter_cap,
                                     options_.uniqueness_ratio, options_.speckle_window,
                                     options_.speckle_range,
                                     options_.full_dp ? cv::StereoSGBM::MODE_HH
                                                      : cv::StereoSGBM::MODE_SGBM_3WAY);
  left_ = sgbm;
  if (options_.wls_filter) {
    right_ = cv::ximgproc::createRightMatcher(sgbm);
    auto wls = cv::ximgproc::createDisparityWLSFilter(sgbm);
    wls->setLambda(options_.wls_lambda);
    wls->setSigmaColor(options_.wls_sigma);
    wls_ = wls;
  }
}

const DisparityResult& StereoMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  require(!left.empty() && !right.empty(), "stereo: empty image");
  require(left.size() == right.size(), "stereo: left image is {}x{} but right is {}x{}", left.cols,
          left.rows, right.cols, right.rows);
  require(left.cols > num_disparities(options_) + options_.block_size,
          "stereo: image width {} too small for {} disparities", left.cols,
          num_disparities(options_));
  to_grey(left, grey_l_, "left");
  to_grey(right, grey_r_, "right");
  auto sgbm = left_.dynamicCast<cv::StereoMatcher>();
  sgbm->compute(grey_l_, grey_r_, raw_);
  int valid = 0;
  if (wls_) {
    right_.dynamicCast<cv::StereoMatcher>()->compute(grey_r_, grey_l_, raw_right_);
    wls_.dynamicCast<cv::ximgproc::DisparityWLSFilter>()->filter(raw_, grey_l_, filtered_,
                                                                raw_right_);
    // The filter fills holes; keep only pixels with a usable confidence.
    const cv::Mat conf = wls_.dynamicCast<cv::ximgproc::DisparityWLSFilter>()->getConfidenceMap();
    for (int y = 0; y < filtered_.rows; ++y) {
      std::int16_t* f = filtered_.ptr<std::int16_t>(y);
      const float* c = conf.ptr<float>(y);
      for (int x = 0; x < filtered_.cols; ++x)
        if (c[x] <= 0.0f) f[x] = -16;
    }
    valid = convert_disparity(filtered_, result_.disparity);
  } else {
    valid = convert_disparity(raw_, result_.disparity);
  }
  if (options_.min_texture > 0.0) {
    cv::Sobel(grey_l_, sobel_, CV_16S, 1, 0, 3);
    sobel_ = cv::abs(sobel_);
    cv::boxFilter(sobel_, texture_, CV_32F, cv::Size(options_.texture_window, options_.texture_window));
    const float t = static_cast<float>(options_.min_texture);
    for (int y = 0; y < texture_.rows; ++y) {
      const float* tx = texture_.ptr<float>(y);
      float* d = result_.disparity.ptr<float>(y);
      for (int x = 0; x < texture_.cols; ++x)
        if (tx[x] < t && std::isfinite(d[x])) {
          d[x] = kInf;
          --valid;
        }
    }
  }
  result_.density = static_cast<double>(valid) / static_cast<double>(left.total());
  return result_;
}

DisparityResult compute_disparity(const cv::Mat& left, const cv::Mat& right,
                                  const DisparityOptions& options) {
  StereoMatcher m(options);
  return m.compute(left, right);
}

cv::Mat disparity_from_depth(const cv::Mat& depth, const StereoGeometry& g) {
  require(depth.type() == CV_32F, "disparity_from_depth: depth must be CV_32F");
  cv::Mat out(depth.size(), CV_32F);
  const float fb = static_cast<float>(g.focal_px * g.baseline_m);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x)
      d[x] = (std::isfinite(z[x]) && z[x] > 0.0f) ? fb / z[x] : kInf;
  }
  return out;
}

DisparityErrorStats evaluate_disparity(const cv::Mat& disparity, const cv::Mat& truth,
                                       int left_border, int border) {
  require(disparity.type() == CV_32F && truth.type() == CV_32F &&
              disparity.size() == truth.size(),
          "evaluate_disparity: need two CV_32F images of the same size");
  DisparityErrorStats s;
  std::vector<float> errs;
  int valid = 0, bad1 = 0, bad2 = 0;
  double sum = 0.0;
  for (int y = border; y < truth.rows - border; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* d = disparity.ptr<float>(y);
    for (int x = std::max(border, left_border); x < truth.cols - border; ++x) {
      if (!std::isfinite(t[x]) || t[x] <= 0.0f) continue;
      ++s.evaluated;
      if (!std::isfinite(d[x])) continue;
      ++valid;
      const float e = std::abs(d[x] - t[x]);
      errs.push_back(e);
      sum += e;
      if (e > 1.0f) ++bad1;
      if (e > 2.0f) ++bad2;
    }
  }
  if (s.evaluated > 0) s.density = static_cast<double>(valid) / s.evaluated;
  if (valid > 0) {
    s.bad1 = static_cast<double>(bad1) / valid;
    s.bad2 = static_cast<double>(bad2) / valid;
    s.mean_abs_px = sum / valid;
    std::nth_element(errs.begin(), errs.begin() + static_cast<long>(errs.size() / 2), errs.end());
    s.median_abs_px = errs[errs.size() / 2];
  }
  return s;
}

void write_pfm(const std::string& path, const cv::Mat& disparity) {
  require(disparity.type() == CV_32F, "write_pfm: need a CV_32F image");
  std::ofstream out(path, std::ios::binary);
  require(static_cast<bool>(out), "{}: cannot write", path);
  out << "Pf\n" << disparity.cols << " " << disparity.rows << "\n-1\n";  // -1: little endian
  static_assert(std::endian::native == std::endian::little, "PFM writer assumes little endian");
  for (int y = disparity.rows - 1; y >= 0; --y)
    out.write(reinterpret_cast<const char*>(disparity.ptr<float>(y)),
              static_cast<std::streamsize>(sizeof(float) * static_cast<std::size_t>(disparity.cols)));
  require(static_cast<bool>(out), "{}: write failed", path);
}

cv::Mat read_pfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  require(static_cast<bool>(in), "{}: cannot read", path);
  std::string magic;
  long long w = 0, h = 0;
  double scale = 0.0;
  in >> magic >> w >> h >> scale;
  require(in && magic == "Pf", "{}: not a grey PFM file (Pf header)", path);
  // Bounded before anything is allocated: the header must not make us reserve memory the file
  // cannot fill (w and h each within 2^16 keeps w * h * 4 far from overflow).
  constexpr long long kMaxSide = 1 << 16;
  require(w > 0 && h > 0 && w <= kMaxSide && h <= kMaxSide,
          "{}: PFM size {}x{} out of range (1..{} per side)", path, w, h, kMaxSide);
  require(std::isfinite(scale) && scale != 0.0, "{}: PFM scale {} must be finite and non-zero",
          path, scale);
  require(scale < 0.0, "{}: big-endian PFM not supported", path);
  in.get();  // the single whitespace after the scale
  require(static_cast<bool>(in), "{}: truncated PFM data (no pixels)", path);
  const std::streampos data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const long long available = static_cast<long long>(in.tellg() - data_start);
  const long long needed = w * h * static_cast<long long>(sizeof(float));
  require(available >= needed,
          "{}: truncated PFM data ({} bytes for {}x{}, need {})", path, available, w, h, needed);
  in.seekg(data_start);
  cv::Mat m(static_cast<int>(h), static_cast<int>(w), CV_32F);
  for (int y = m.rows - 1; y >= 0; --y)
    in.read(reinterpret_cast<char*>(m.ptr<float>(y)),
            static_cast<std::streamsize>(sizeof(float) * static_cast<std::size_t>(m.cols)));
  require(static_cast<bool>(in), "{}: truncated PFM data", path);
  return m;
}

cv::Mat colourise_disparity(const cv::Mat& disparity, double max_disparity) {
  require(disparity.type() == CV_32F, "colourise_disparity: need a CV_32F image");
  cv::Mat u8(disparity.size(), CV_8U), colour;
  const float k = static_cast<float>(255.0 / std::max(max_disparity, 1e-6));
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    std::uint8_t* o = u8.ptr<std::uint8_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      o[x] = std::isfinite(d[x]) ? cv::saturate_cast<std::uint8_t>(d[x] * k) : 0;
  }
  cv::applyColorMap(u8, colour, cv::COLORMAP_TURBO);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    cv::Vec3b* c = colour.ptr<cv::Vec3b>(y);
    for (int x = 0; x < disparity.cols; ++x)
      if (!std::isfinite(d[x])) c[x] = cv::Vec3b(0, 0, 0);
  }
  return colour;
}

}  // namespace visnav::vision
