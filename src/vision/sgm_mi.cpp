#include "visnav/vision/sgm_mi.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"

// Equation numbers are those of H. Hirschmueller, "Stereo Processing by Semiglobal Matching and
// Mutual Information", IEEE PAMI 30(2), 2008.

namespace visnav::vision {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Above any path cost L <= max_cost + P2 <= 8191, and kBig + P1 still fits 16 bits: the padding
// of the disparity axis (d = -1 and d = D never win).
constexpr std::uint16_t kBig = 0x3FFF;
constexpr int kMaxP2 = 4096;

// The 8 paths r (eq. 14 sums over them); the first four run downwards (or along the row
// rightwards), the last four upwards or leftwards.
constexpr int kPaths[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};

cv::Mat gaussian_kernel(double sigma) {
  const int half = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  return cv::getGaussianKernel(2 * half + 1, sigma, CV_32F);
}

// Convolution with the Gaussian along the axes of m that are longer than 1 (the Parzen window).
void smooth(cv::Mat& m, const cv::Mat& g, int border) {
  const cv::Mat one = cv::Mat::ones(1, 1, CV_32F);
  cv::sepFilter2D(m, m, CV_32F, m.cols > 1 ? g : one, m.rows > 1 ? g : one, cv::Point(-1, -1), 0.0,
                  border);
}

// h = -log(P * g) * g (eq. 8 for the joint distribution; the same for each image's own, eq. 9):
// the entropy's per-pixel term. The paper's 1/n (which makes the sum over the n pixels the
// entropy) is a common factor of every cost and is left out; the penalties are in the same units.
cv::Mat entropy_term(const cv::Mat& p, const cv::Mat& g) {
  cv::Mat h = p.clone();
  smooth(h, g, cv::BORDER_CONSTANT);
  cv::max(h, 1e-7, h);  // no correspondences with these intensities: a very unlikely pair
  cv::log(h, h);
  h = -h;
  smooth(h, g, cv::BORDER_REPLICATE);
  return h;
}

// L_r(p, d) = C(p, d) + min(L_r(p - r, d), L_r(p - r, d +- 1) + P1, min_i L_r(p - r, i) + P2)
//             - min_k L_r(p - r, k)                                                   (eq. 13)
// prev and out are padded (index 0 and D + 1 hold kBig); s accumulates S(p, d) (eq. 14). Returns
// min_d L_r(p, d). The four arrays never overlap (restrict: the loop vectorises unversioned).
inline std::uint16_t path_step(const std::uint16_t* __restrict c,
                               const std::uint16_t* __restrict prev, std::uint16_t prev_min,
                               int disparities, std::uint16_t p1, std::uint16_t p2,
                               std::uint16_t* __restrict out, std::uint16_t* __restrict s) {
  const std::uint16_t jump = static_cast<std::uint16_t>(prev_min + p2);
  std::uint16_t lowest = std::numeric_limits<std::uint16_t>::max();
  for (int d = 0; d < disparities; ++d) {
    const std::uint16_t side = static_cast<std::uint16_t>(std::min(prev[d], prev[d + 2]) + p1);
    const std::uint16_t v = std::min(std::min(prev[d + 1], side), jump);
    const std::uint16_t l = static_cast<std::uint16_t>(c[d] + v - prev_min);
    out[d + 1] = l;
    s[d] = static_cast<std::uint16_t>(s[d] + l);
    lowest = std::min(lowest, l);
  }
  return lowest;
}

// Parabola through (d - 1, a), (d, b), (d + 1, c): the offset of its vertex from d.
inline float parabola_offset(float a, float b, float c) {
  const float den = a - 2.0f * b + c;
  return den > 0.0f ? 0.5f * (a - c) / den : 0.0f;
}

}  // namespace

void SgmOptions::validate() const {
  require(max_disparity >= 2 && max_disparity <= 1024,
          "sgm: max disparity must be in 2..1024, got {}", max_disparity);
  require(std::isfinite(mi_scale) && mi_scale > 0.0 && std::isfinite(ad_scale) && ad_scale > 0.0,
          "sgm: the cost scales must be > 0, got {} and {}", mi_scale, ad_scale);
  require(max_cost >= 1 && max_cost <= 4095, "sgm: max cost must be in 1..4095, got {}", max_cost);
  require(p1 >= 0 && p2 >= p1 && p2 <= kMaxP2,
          "sgm: the penalties need 0 <= P1 <= P2 <= {}, got P1={} P2={}", kMaxP2, p1, p2);
  require(std::isfinite(parzen_sigma) && parzen_sigma > 0.0 && parzen_sigma <= 16.0,
          "sgm: the Parzen sigma must be in (0, 16] bins, got {}", parzen_sigma);
  require(
      coarsest_scale >= 1 && coarsest_scale <= 64 && (coarsest_scale & (coarsest_scale - 1)) == 0,
      "sgm: the coarsest scale must be a power of 2 in 1..64, got {}", coarsest_scale);
  require(coarsest_iterations >= 1 && coarsest_iterations <= 10,
          "sgm: coarsest iterations must be in 1..10, got {}", coarsest_iterations);
  require(std::isfinite(lr_tolerance_px) && lr_tolerance_px > 0.0,
          "sgm: the left-right tolerance must be > 0, got {}", lr_tolerance_px);
}

SgmMatcher::SgmMatcher(const SgmOptions& options) : options_(options) {
  options_.validate();
  table_.create(256, 256, CV_16U);
}

// The pixelwise MI cost (section 3.1.2): the joint distribution P12 of corresponding intensities
// under `disparity` (eq. 7: pixels without a disparity, i.e. occluded or mismatched, left out),
// the entropy terms h12 (eq. 8) and h1, h2 of the marginals (eq. 9), mi = h1 + h2 - h12 (eq. 10)
// and C_MI(p, d) = -mi(I1(p), I2(p - d)) (eq. 11), scaled to integers. Each row i is shifted so
// that its best k costs 0: every cost of a left pixel shares its i, and SGM's minimum (eq. 13
// subtracts min_k L) is unchanged by a constant per pixel, but the clamp to max_cost then cuts
// every intensity at the same distance from its best match.
void SgmMatcher::mi_table(const cv::Mat& left, const cv::Mat& right, const cv::Mat& disparity) {
  cv::Mat p = cv::Mat::zeros(256, 256, CV_32F);
  int n = 0;
  for (int y = 0; y < left.rows; ++y) {
    const std::uint8_t* l = left.ptr<std::uint8_t>(y);
    const std::uint8_t* r = right.ptr<std::uint8_t>(y);
    const float* d = disparity.ptr<float>(y);
    for (int x = 0; x < left.cols; ++x) {
      if (!std::isfinite(d[x])) continue;
      const int q = x - static_cast<int>(std::lround(d[x]));
      if (q < 0 || q >= left.cols) continue;
      p.at<float>(l[x], r[q]) += 1.0f;
      ++n;
    }
  }
  if (n == 0) {  // nothing matched: no information, every pairing equally likely
    table_.setTo(0);
    return;
  }
  p *= 1.0 / n;
  cv::Mat p1, p2;
  cv::reduce(p, p1, 1, cv::REDUCE_SUM, CV_32F);  // 256 x 1: P_I1(i) = sum_k P12(i, k)
  cv::reduce(p, p2, 0, cv::REDUCE_SUM, CV_32F);  // 1 x 256
  const cv::Mat g = gaussian_kernel(options_.parzen_sigma);
  const cv::Mat h12 = entropy_term(p, g), h1 = entropy_term(p1, g), h2 = entropy_term(p2, g);
  const float scale = static_cast<float>(options_.mi_scale);
  const float cap = static_cast<float>(options_.max_cost);
  float mi[256];
  for (int i = 0; i < 256; ++i) {
    const float* hij = h12.ptr<float>(i);
    const float* h2k = h2.ptr<float>(0);
    const float hi = h1.at<float>(i);
    float best = -std::numeric_limits<float>::infinity();
    for (int k = 0; k < 256; ++k) {
      mi[k] = hi + h2k[k] - hij[k];
      best = std::max(best, mi[k]);
    }
    std::uint16_t* t = table_.ptr<std::uint16_t>(i);
    for (int k = 0; k < 256; ++k)
      t[k] = static_cast<std::uint16_t>(std::lround(std::min(cap, scale * (best - mi[k]))));
  }
}

void SgmMatcher::ad_table() {
  for (int i = 0; i < 256; ++i) {
    std::uint16_t* t = table_.ptr<std::uint16_t>(i);
    for (int k = 0; k < 256; ++k)
      t[k] = static_cast<std::uint16_t>(
          std::min<long>(options_.max_cost, std::lround(options_.ad_scale * std::abs(i - k))));
  }
}

void SgmMatcher::match(const cv::Mat& left, const cv::Mat& right, int disparities,
                       cv::Mat& disparity) {
  const int w = left.cols, h = left.rows, nd = disparities;
  const std::size_t volume = static_cast<std::size_t>(w) * h * nd;
  cost_.resize(volume);
  sum_.assign(volume, 0);
  // Costs C(p, d) from the table; disparities that leave the right image cost max_cost.
  const std::uint16_t cap = static_cast<std::uint16_t>(options_.max_cost);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* l = left.ptr<std::uint8_t>(y);
    const std::uint8_t* r = right.ptr<std::uint8_t>(y);
    std::uint16_t* c = cost_.data() + static_cast<std::size_t>(y) * w * nd;
    for (int x = 0; x < w; ++x, c += nd) {
      const std::uint16_t* t = table_.ptr<std::uint16_t>(l[x]);
      const int inside = std::min(nd, x + 1);
      for (int d = 0; d < inside; ++d) c[d] = t[r[x - d]];
      for (int d = inside; d < nd; ++d) c[d] = cap;
    }
  }
  // Aggregation (eqs. 13, 14) path by path. Each keeps its L of the previous row (or pixel, along
  // the row) in `rows`, padded by kBig at d = -1 and d = D; a zero row starts a path at the border
  // (L = C there).
  const int stride = nd + 2;
  path_.assign(static_cast<std::size_t>(3) * w * stride, kBig);
  std::uint16_t* rows[2] = {path_.data(), path_.data() + static_cast<std::size_t>(w) * stride};
  std::uint16_t* zero = path_.data() + static_cast<std::size_t>(2) * w * stride;
  std::fill(zero + 1, zero + 1 + nd, std::uint16_t{0});
  std::vector<std::uint16_t> mins(static_cast<std::size_t>(2) * w, 0);
  const std::uint16_t p1 = static_cast<std::uint16_t>(options_.p1);
  std::uint16_t p2_of_gradient[256];  // P2 = P2' / |I_p - I_{p-r}|, never below P1
  for (int g = 0; g < 256; ++g)
    p2_of_gradient[g] =
        static_cast<std::uint16_t>(std::max(options_.p1, options_.p2 / std::max(1, g)));
  for (const auto& [dx, dy] : kPaths) {
    const bool down = dy > 0 || (dy == 0 && dx > 0);
    for (int row = 0; row < h; ++row) {
      const int y = down ? row : h - 1 - row;
      std::uint16_t* cur = rows[row & 1];
      std::uint16_t* prev_row = rows[(row & 1) ^ 1];
      std::uint16_t* cur_min = mins.data() + (row & 1) * w;
      const std::uint16_t* prev_min_row = mins.data() + ((row & 1) ^ 1) * w;
      const std::uint8_t* l = left.ptr<std::uint8_t>(y);
      const std::uint8_t* l_prev = dy != 0 && row > 0 ? left.ptr<std::uint8_t>(y - dy) : l;
      for (int i = 0; i < w; ++i) {
        const int x = dx >= 0 ? i : w - 1 - i;
        const int px = x - dx;
        const bool start = px < 0 || px >= w || (dy != 0 && row == 0);
        const std::uint16_t* prev =
            start ? zero : (dy == 0 ? cur : prev_row) + static_cast<std::size_t>(px) * stride;
        const std::uint16_t prev_min = start ? 0 : (dy == 0 ? cur_min : prev_min_row)[px];
        const std::uint8_t ip = l[x], iq = start ? ip : (dy == 0 ? l : l_prev)[px];
        const std::size_t at = (static_cast<std::size_t>(y) * w + x) * nd;
        cur_min[x] =
            path_step(cost_.data() + at, prev, prev_min, nd, p1, p2_of_gradient[std::abs(ip - iq)],
                      cur + static_cast<std::size_t>(x) * stride, sum_.data() + at);
      }
    }
  }
  // Selection (section 3.3): the left disparity with the sub-pixel vertex of a parabola through
  // S at d - 1, d, d + 1; the right one from the same S along the diagonal (q + d, d).
  disparity.create(h, w, CV_32F);
  right_disp_.create(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const std::uint16_t* s = sum_.data() + static_cast<std::size_t>(y) * w * nd;
    float* dl = disparity.ptr<float>(y);
    float* dr = right_disp_.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const std::uint16_t* sp = s + static_cast<std::size_t>(x) * nd;
      const int inside = std::min(nd, x + 1);
      int best = 0;
      for (int d = 1; d < inside; ++d)
        if (sp[d] < sp[best]) best = d;
      dl[x] = static_cast<float>(best);
      if (best > 0 && best + 1 < inside)
        dl[x] += parabola_offset(sp[best - 1], sp[best], sp[best + 1]);
      int best_r = 0;
      std::uint16_t lowest = sp[0];
      for (int d = 1; d < nd && x + d < w; ++d) {
        const std::uint16_t v = s[static_cast<std::size_t>(x + d) * nd + d];
        if (v < lowest) {
          lowest = v;
          best_r = d;
        }
      }
      dr[x] = static_cast<float>(best_r);
    }
  }
  // 3x3 median on both, then the left-right check: D_b(p) is kept where the right disparity at
  // q = p - D_b(p) agrees within the tolerance; +inf elsewhere (occluded or mismatched).
  cv::medianBlur(disparity, disparity, 3);
  cv::medianBlur(right_disp_, right_disp_, 3);
  const float tol = static_cast<float>(options_.lr_tolerance_px);
  for (int y = 0; y < h; ++y) {
    float* dl = disparity.ptr<float>(y);
    const float* dr = right_disp_.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int q = x - static_cast<int>(std::lround(dl[x]));
      if (q < 0 || q >= w || std::abs(dl[x] - dr[q]) > tol) dl[x] = kInf;
    }
  }
}

const cv::Mat& SgmMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  require(!left.empty() && !right.empty(), "sgm: empty image");
  require(left.type() == CV_8UC1 && right.type() == CV_8UC1, "sgm: images must be 8-bit grey");
  require(left.size() == right.size(), "sgm: left image is {}x{} but right is {}x{}", left.cols,
          left.rows, right.cols, right.rows);
  require(left.cols > options_.max_disparity, "sgm: image width {} too small for {} disparities",
          left.cols, options_.max_disparity);
  const int coarsest = options_.cost == SgmCost::kMutualInformation ? options_.coarsest_scale : 1;
  require(left.cols >= 4 * coarsest && left.rows >= 4 * coarsest,
          "sgm: a {}x{} image is too small for a coarsest level of 1/{}", left.cols, left.rows,
          coarsest);
  if (options_.cost == SgmCost::kAbsoluteDifference) {
    ad_table();
    match(left, right, options_.max_disparity, result_);
    return result_;
  }
  // Hierarchical MI (section 3.1.3): a random disparity at the coarsest level, iterated there,
  // then each level (twice the size) starts from the level below's disparity, doubled.
  cv::Mat disparity, small_l, small_r;
  for (int scale = coarsest; scale >= 1; scale /= 2) {
    const cv::Size size((left.cols + scale - 1) / scale, (left.rows + scale - 1) / scale);
    const int disparities = std::max(2, (options_.max_disparity + scale - 1) / scale);
    const cv::Mat* l = &left;
    const cv::Mat* r = &right;
    if (scale > 1) {
      cv::resize(left, small_l, size, 0.0, 0.0, cv::INTER_AREA);
      cv::resize(right, small_r, size, 0.0, 0.0, cv::INTER_AREA);
      l = &small_l;
      r = &small_r;
    }
    if (scale == coarsest) {
      disparity.create(size, CV_32F);
      Rng rng(options_.seed);
      for (int y = 0; y < size.height; ++y) {
        float* d = disparity.ptr<float>(y);
        for (int x = 0; x < size.width; ++x)
          d[x] = static_cast<float>(std::floor(rng.uniform(0.0, disparities)));
      }
    } else {
      cv::resize(disparity, disparity, size, 0.0, 0.0, cv::INTER_NEAREST);
      disparity *= 2.0;  // +inf stays +inf
    }
    const int runs = scale == coarsest ? options_.coarsest_iterations : 1;
    for (int run = 0; run < runs; ++run) {
      mi_table(*l, *r, disparity);
      match(*l, *r, disparities, disparity);
    }
  }
  result_ = disparity;
  return result_;
}

}  // namespace visnav::vision
