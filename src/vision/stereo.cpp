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

SgmOptions sgm_options(const DisparityOptions& o) {
  SgmOptions s = o.mi;
  s.max_disparity = num_disparities(o);
  return s;
}

// Pixel classes of the dense post-processing.
enum Label : std::uint8_t { kConsistent = 0, kOccluded = 1, kMismatch = 2, kUntextured = 4 };
// An untextured pixel is kept or filled only where enclosed: this many directions with a valid
// pixel, one of them upwards (the sky is open upwards; the ground at the image bottom downwards).
constexpr int kEnclosedDirections = 5;

// The 8 fill directions (Hirschmueller 2008, section 3.4.3).
constexpr int kDirs[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};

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

// DisparityOptions::subpixel: each finite disparity re-fitted on the grey images around its
// whole value k from the block costs at k - 1, k, k + 1 (kept when k is not their minimum).
void refit_subpixel(const cv::Mat& grey_l, const cv::Mat& grey_r, Subpixel mode, int window,
                    cv::Mat& disparity) {
  const int h = window / 2;
  const auto cost = [&](int x, int y, int k) {
    float c = 0.0f;
    for (int j = -h; j <= h; ++j) {
      const std::uint8_t* l = grey_l.ptr<std::uint8_t>(y + j) + x;
      const std::uint8_t* r = grey_r.ptr<std::uint8_t>(y + j) + x - k;
      for (int i = -h; i <= h; ++i) {
        const float e = static_cast<float>(l[i]) - static_cast<float>(r[i]);
        c += mode == Subpixel::kParabolaSsd ? e * e : std::abs(e);
      }
    }
    return c;
  };
  for (int y = h; y < disparity.rows - h; ++y) {
    float* d = disparity.ptr<float>(y);
    for (int x = h; x < disparity.cols - h; ++x) {
      if (!std::isfinite(d[x])) continue;
      const int k = static_cast<int>(std::lround(d[x]));
      if (k < 1 || x - k - 1 - h < 0) continue;
      const float cm = cost(x, y, k - 1), c0 = cost(x, y, k), cp = cost(x, y, k + 1);
      if (!(c0 < cm && c0 <= cp)) continue;
      const float delta = mode == Subpixel::kParabolaSsd
                              ? 0.5f * (cm - cp) / (cm - 2.0f * c0 + cp)
                              : 0.5f * (cm - cp) / (std::max(cm, cp) - c0);
      d[x] = static_cast<float>(k) + delta;
    }
  }
}

}  // namespace

void StereoGeometry::validate() const {
  require(std::isfinite(focal_px) && focal_px > 0.0,
          "stereo geometry: focal length must be > 0, "
          "got {}",
          focal_px);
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
          "stereo: min texture must be >= 0 and the texture window odd, got {} and {}", min_texture,
          texture_window);
  require(p1 >= 0 && p2 >= 0 && (p1 == 0 || p2 == 0 || p2 > p1),
          "stereo: SGM penalties need 0 <= P1 < P2, got P1={} P2={}", p1, p2);
  require(subpixel_window >= 3 && subpixel_window % 2 == 1 && subpixel_window <= 15,
          "stereo: subpixel window must be odd in 3..15, got {}", subpixel_window);
  require(!(dense && wls_filter),
          "stereo: dense post-processing and the WLS filter exclude "
          "each other");
  require(lr_tolerance_px > 0.0 && fill_radius >= 1 && min_fill_directions >= 1 &&
              min_fill_directions <= 8,
          "stereo: dense needs LR tolerance > 0, fill radius >= 1 and 1..8 fill directions");
  require(cost == DisparityCost::kSgbm || (!wls_filter && (!dense || right_from_left)),
          "stereo: the mutual-information matcher excludes the WLS filter and a right SGBM pass "
          "(dense takes its right view from the left map)");
  if (cost == DisparityCost::kMutualInformation) sgm_options(*this).validate();
}

StereoMatcher::StereoMatcher(const DisparityOptions& options) : options_(options) {
  options_.validate();
  const int b = options_.block_size;
  const int p1 = options_.p1 > 0 ? options_.p1 : 8 * b * b;
  const int p2 = options_.p2 > 0 ? options_.p2 : 32 * b * b;
  // Dense mode does its own left-right check against an explicit right map.
  auto sgbm = cv::StereoSGBM::create(
      0, num_disparities(options_), b, p1, p2, options_.dense ? -1 : options_.lr_max_diff,
      options_.prefilter_cap, options_.uniqueness_ratio, options_.speckle_window,
      options_.speckle_range,
      options_.full_dp ? cv::StereoSGBM::MODE_HH : cv::StereoSGBM::MODE_SGBM_3WAY);
  left_ = sgbm;
  if (options_.cost == DisparityCost::kMutualInformation)
    sgm_ = std::make_unique<SgmMatcher>(sgm_options(options_));
  if (options_.dense && !options_.right_from_left)
    right_ = cv::ximgproc::createRightMatcher(sgbm);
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
  int valid = 0;
  if (sgm_) {
    sgm_->compute(grey_l_, grey_r_).copyTo(result_.disparity);
    valid = cv::countNonZero(result_.disparity < kInf);
    if (options_.subpixel != Subpixel::kSgbm)
      refit_subpixel(grey_l_, grey_r_, options_.subpixel, options_.subpixel_window,
                     result_.disparity);
  } else if (wls_) {
    left_.dynamicCast<cv::StereoMatcher>()->compute(grey_l_, grey_r_, raw_);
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
    left_.dynamicCast<cv::StereoMatcher>()->compute(grey_l_, grey_r_, raw_);
    valid = convert_disparity(raw_, result_.disparity);
    if (options_.subpixel != Subpixel::kSgbm && !options_.dense)
      refit_subpixel(grey_l_, grey_r_, options_.subpixel, options_.subpixel_window,
                     result_.disparity);
  }
  // Dense mode decides on untextured pixels itself (densify, step 3).
  if (options_.min_texture > 0.0 || options_.dense) {
    cv::Sobel(grey_l_, sobel_, CV_16S, 1, 0, 3);
    sobel_ = cv::abs(sobel_);
    cv::boxFilter(sobel_, texture_, CV_32F,
                  cv::Size(options_.texture_window, options_.texture_window));
    if (options_.dense && options_.right_from_left) {
      // Without a right SGBM pass nothing else notices a right view with no texture (a dead or
      // covered camera): its matches are flagged untextured as the left's are.
      cv::Sobel(grey_r_, sobel_, CV_16S, 1, 0, 3);
      sobel_ = cv::abs(sobel_);
      cv::boxFilter(sobel_, texture_right_, CV_32F,
                    cv::Size(options_.texture_window, options_.texture_window));
    }
    const float t = static_cast<float>(options_.min_texture);
    for (int y = 0; y < texture_.rows; ++y) {
      const float* tx = texture_.ptr<float>(y);
      float* d = result_.disparity.ptr<float>(y);
      for (int x = 0; x < texture_.cols; ++x)
        if (tx[x] < t && std::isfinite(d[x]) && !options_.dense) {
          d[x] = kInf;
          --valid;
        }
    }
  }
  result_.occluded = result_.mismatched = result_.filled = 0;
  if (options_.dense) {
    if (!options_.right_from_left)
      right_.dynamicCast<cv::StereoMatcher>()->compute(grey_r_, grey_l_, raw_right_);
    densify();
    valid = cv::countNonZero(result_.confidence > 0.0f);
  } else {
    result_.confidence.create(result_.disparity.size(), CV_32F);
    for (int y = 0; y < result_.disparity.rows; ++y) {
      const float* d = result_.disparity.ptr<float>(y);
      float* c = result_.confidence.ptr<float>(y);
      for (int x = 0; x < result_.disparity.cols; ++x) c[x] = std::isfinite(d[x]) ? 1.0f : 0.0f;
    }
  }
  result_.density = static_cast<double>(valid) / static_cast<double>(left.total());
  return result_;
}

void StereoMatcher::densify() {
  const int w = result_.disparity.cols, h = result_.disparity.rows;
  label_.create(h, w, CV_8U);
  right_disp_.create(h, w, CV_32F);
  result_.confidence.create(h, w, CV_32F);
  check_left_right();
  sweep_candidates();
  fill_holes();
  smooth_and_score();
}

void StereoMatcher::check_left_right() {
  cv::Mat& disp = result_.disparity;
  cv::Mat& conf = result_.confidence;
  const int w = disp.cols, h = disp.rows;
  const float tol = static_cast<float>(options_.lr_tolerance_px);
  const std::int16_t right_invalid = static_cast<std::int16_t>(-16 * num_disparities(options_));
  std::vector<std::uint8_t> hit(static_cast<std::size_t>(w));
  // 1. Left-right check. A left pixel that fails it is occluded when no right pixel maps back
  //    onto it (its scene point is hidden in the right view), otherwise a mismatch.
  for (int y = 0; y < h; ++y) {
    float* dr = right_disp_.ptr<float>(y);
    if (options_.right_from_left) {
      // The z-buffer: each right pixel keeps the largest (nearest) left disparity mapped onto it.
      std::fill(dr, dr + w, kInf);
      const float* d = disp.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        if (!std::isfinite(d[x])) continue;
        const int q = static_cast<int>(std::lround(static_cast<float>(x) - d[x]));
        if (q >= 0 && q < w && (!std::isfinite(dr[q]) || d[x] > dr[q])) dr[q] = d[x];
      }
    } else {
      const std::int16_t* rr = raw_right_.ptr<std::int16_t>(y);
      for (int q = 0; q < w; ++q)
        dr[q] = rr[q] > right_invalid ? -static_cast<float>(rr[q]) * (1.0f / 16.0f) : kInf;
    }
    std::fill(hit.begin(), hit.end(), 0);
    for (int q = 0; q < w; ++q) {
      if (!std::isfinite(dr[q])) continue;
      const float xl = static_cast<float>(q) + dr[q];
      for (int x = std::max(0, static_cast<int>(std::ceil(xl - tol)));
           x <= std::min(w - 1, static_cast<int>(std::floor(xl + tol))); ++x)
        hit[static_cast<std::size_t>(x)] = 1;
    }
    float* d = disp.ptr<float>(y);
    float* c = conf.ptr<float>(y);
    std::uint8_t* lab = label_.ptr<std::uint8_t>(y);
    const float* tx = texture_.ptr<float>(y);
    const float* txr = options_.right_from_left && options_.min_texture > 0.0
                           ? texture_right_.ptr<float>(y)
                           : nullptr;
    for (int x = 0; x < w; ++x) {
      c[x] = 0.0f;
      // Untextured pixels (flag bit): SGM may have propagated a right value into them (a plain
      // road) or matched noise (the sky); step 3 keeps or fills them only where enclosed.
      std::uint8_t flag =
          options_.min_texture > 0.0 && tx[x] < options_.min_texture ? kUntextured : 0;
      if (std::isfinite(d[x])) {
        const int q = static_cast<int>(std::lround(static_cast<float>(x) - d[x]));
        if (txr && q >= 0 && q < w && txr[q] < options_.min_texture) flag = kUntextured;
        const float diff = q >= 0 && q < w ? std::abs(d[x] - dr[q]) : kInf;
        if (diff <= tol) {
          lab[x] = kConsistent | flag;
          c[x] = 1.0f - 0.5f * diff / tol;  // refined below; > 0 marks "consistent"
          continue;
        }
      }
      lab[x] = (hit[static_cast<std::size_t>(x)] ? kMismatch : kOccluded) | flag;
      d[x] = kInf;
    }
  }
}

void StereoMatcher::sweep_candidates() {
  const cv::Mat& disp = result_.disparity;
  const int w = disp.cols, h = disp.rows;
  // 2. Nearest consistent textured disparity along each of 8 directions, within fill_radius: one
  //    sweep per direction (the neighbour in that direction is always swept first).
  candidates_.resize(8);
  cv::Mat dist(h, w, CV_16S);
  const int radius = options_.fill_radius;
  for (int k = 0; k < 8; ++k) {
    const int sx = kDirs[k][0], sy = kDirs[k][1];
    cv::Mat& cand = candidates_[static_cast<std::size_t>(k)];
    cand.create(h, w, CV_32F);
    for (int i = 0; i < h; ++i) {
      const int y = sy > 0 ? h - 1 - i : i;
      const int yn = y + sy;
      for (int j = 0; j < w; ++j) {
        const int x = sx > 0 ? w - 1 - j : j;
        const int xn = x + sx;
        float v = kInf;
        std::int16_t n = 0;
        if (xn >= 0 && xn < w && yn >= 0 && yn < h) {
          if (label_.at<std::uint8_t>(yn, xn) == kConsistent) {
            v = disp.at<float>(yn, xn);
            n = 1;
          } else if (dist.at<std::int16_t>(yn, xn) > 0 && dist.at<std::int16_t>(yn, xn) < radius) {
            v = cand.at<float>(yn, xn);
            n = static_cast<std::int16_t>(dist.at<std::int16_t>(yn, xn) + 1);
          }
        }
        cand.at<float>(y, x) = v;
        dist.at<std::int16_t>(y, x) = n;
      }
    }
  }
}

void StereoMatcher::fill_holes() {
  cv::Mat& disp = result_.disparity;
  cv::Mat& conf = result_.confidence;
  const int w = disp.cols, h = disp.rows;
  // 3. Fill: occlusions from the background (second-lowest candidate: the lowest may be noise),
  //    mismatches from the neighbourhood (median). Confidence falls with the candidates' spread.
  float vals[8];
  for (int y = 0; y < h; ++y) {
    std::uint8_t* lab = label_.ptr<std::uint8_t>(y);
    float* d = disp.ptr<float>(y);
    float* c = conf.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (lab[x] == kConsistent) continue;
      int n = 0;
      bool up = false;
      for (int k = 0; k < 8; ++k) {
        const float v = candidates_[static_cast<std::size_t>(k)].at<float>(y, x);
        if (!std::isfinite(v)) continue;
        vals[n++] = v;
        up = up || kDirs[k][1] < 0;
      }
      if (lab[x] & kUntextured) {
        if (n < kEnclosedDirections || !up) {
          lab[x] = kUntextured;
          c[x] = 0.0f;
          continue;
        }
        lab[x] = static_cast<std::uint8_t>(lab[x] & ~kUntextured);
        if (lab[x] == kConsistent) continue;
      }
      (lab[x] == kOccluded ? result_.occluded : result_.mismatched)++;
      if (n < options_.min_fill_directions) continue;
      // Insertion sort: at most 8 values (std::sort trips GCC 12's array-bounds warning here).
      for (int i = 1; i < n; ++i)
        for (int j = i; j > 0 && vals[j - 1] > vals[j]; --j) std::swap(vals[j - 1], vals[j]);
      const float chosen = lab[x] == kOccluded ? vals[n >= 2 ? 1 : 0] : vals[n / 2];
      const float spread = vals[(3 * n) / 4 < n ? (3 * n) / 4 : n - 1] - vals[n / 4];
      d[x] = chosen;
      c[x] = (lab[x] == kOccluded ? 0.35f : 0.3f) / (1.0f + spread);
      ++result_.filled;
    }
  }
}

void StereoMatcher::smooth_and_score() {
  cv::Mat& disp = result_.disparity;
  cv::Mat& conf = result_.confidence;
  const int w = disp.cols, h = disp.rows;
  const float tex_full = static_cast<float>(4.0 * options_.min_texture);
  // 4. 3x3 median (values only where there are some; untextured pixels stay holes), then the
  //    confidence of consistent pixels: LR agreement x smoothness x texture, mapped to 0.5..1.
  cv::medianBlur(disp, filtered_, 3);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* lab = label_.ptr<std::uint8_t>(y);
    const float* m = filtered_.ptr<float>(y);
    float* d = disp.ptr<float>(y);
    float* c = conf.ptr<float>(y);
    const float* tx = texture_.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (c[x] <= 0.0f) {
        d[x] = kInf;
        continue;
      }
      if (std::isfinite(m[x])) d[x] = m[x];
      if (lab[x] != kConsistent) continue;
      float lo = d[x], hi = d[x];
      for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy)
        for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
          const float v = filtered_.at<float>(yy, xx);
          if (!std::isfinite(v)) continue;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      const float smooth = 1.0f / (1.0f + std::max(0.0f, hi - lo - 1.0f));
      const float tex = tex_full > 0.0f ? std::min(1.0f, tx[x] / tex_full) : 1.0f;
      c[x] = 0.5f + 0.5f * ((2.0f * c[x] - 1.0f) * smooth * tex);
    }
  }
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
  require(disparity.type() == CV_32F && truth.type() == CV_32F && disparity.size() == truth.size(),
          "evaluate_disparity: need two CV_32F images of the same size");
  DisparityErrorStats s;
  std::vector<float> errs;
  int valid = 0, bad1 = 0, bad2 = 0, bad1_all = 0, bad2_all = 0;
  double sum = 0.0;
  for (int y = border; y < truth.rows - border; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* d = disparity.ptr<float>(y);
    for (int x = std::max(border, left_border); x < truth.cols - border; ++x) {
      if (!std::isfinite(t[x]) || t[x] <= 0.0f) continue;
      ++s.evaluated;
      if (!std::isfinite(d[x])) {
        ++bad1_all;
        ++bad2_all;
        continue;
      }
      ++valid;
      const float e = std::abs(d[x] - t[x]);
      errs.push_back(e);
      sum += e;
      if (e > 1.0f) {
        ++bad1;
        ++bad1_all;
      }
      if (e > 2.0f) {
        ++bad2;
        ++bad2_all;
      }
    }
  }
  if (s.evaluated > 0) {
    s.density = static_cast<double>(valid) / s.evaluated;
    s.bad1_all = static_cast<double>(bad1_all) / s.evaluated;
    s.bad2_all = static_cast<double>(bad2_all) / s.evaluated;
  }
  if (valid > 0) {
    s.bad1 = static_cast<double>(bad1) / valid;
    s.bad2 = static_cast<double>(bad2) / valid;
    s.mean_abs_px = sum / valid;
    std::nth_element(errs.begin(), errs.begin() + static_cast<long>(errs.size() / 2), errs.end());
    s.median_abs_px = errs[errs.size() / 2];
  }
  return s;
}

double confidence_auc(const cv::Mat& disparity, const cv::Mat& confidence, const cv::Mat& truth,
                      double bad_px, int left_border, int border) {
  require(disparity.type() == CV_32F && confidence.type() == CV_32F && truth.type() == CV_32F &&
              disparity.size() == truth.size() && confidence.size() == truth.size(),
          "confidence_auc: need three CV_32F images of the same size");
  std::vector<std::pair<float, bool>> scored;  // (confidence, good)
  for (int y = border; y < truth.rows - border; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* d = disparity.ptr<float>(y);
    const float* c = confidence.ptr<float>(y);
    for (int x = std::max(border, left_border); x < truth.cols - border; ++x)
      if (std::isfinite(t[x]) && t[x] > 0.0f && std::isfinite(d[x]))
        scored.emplace_back(c[x], std::abs(d[x] - t[x]) <= bad_px);
  }
  // Mann-Whitney U with ties counted half: sort by confidence, sum the ranks of the good pixels.
  std::sort(scored.begin(), scored.end());
  double rank_sum = 0.0;
  long long good = 0;
  for (std::size_t i = 0; i < scored.size();) {
    std::size_t j = i;
    long long good_here = 0;
    while (j < scored.size() && scored[j].first == scored[i].first) good_here += scored[j++].second;
    rank_sum += static_cast<double>(good_here) * (0.5 * static_cast<double>(i + j - 1) + 1.0);
    good += good_here;
    i = j;
  }
  const long long bad = static_cast<long long>(scored.size()) - good;
  if (good == 0 || bad == 0) return 0.5;
  const double g = static_cast<double>(good);
  return (rank_sum - g * (g + 1.0) / 2.0) / (g * static_cast<double>(bad));
}

void write_pfm(const std::string& path, const cv::Mat& disparity) {
  require(disparity.type() == CV_32F, "write_pfm: need a CV_32F image");
  std::ofstream out(path, std::ios::binary);
  require(static_cast<bool>(out), "{}: cannot write", path);
  out << "Pf\n" << disparity.cols << " " << disparity.rows << "\n-1\n";  // -1: little endian
  static_assert(std::endian::native == std::endian::little, "PFM writer assumes little endian");
  for (int y = disparity.rows - 1; y >= 0; --y)
    out.write(
        reinterpret_cast<const char*>(disparity.ptr<float>(y)),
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
  require(available >= needed, "{}: truncated PFM data ({} bytes for {}x{}, need {})", path,
          available, w, h, needed);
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
