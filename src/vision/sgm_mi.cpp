#include "visnav/vision/sgm_mi.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/hal/intrin.hpp>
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

// The 8 paths r (eq. 14 sums over them), named by where they come from: A the left (along the
// row rightwards), B the top left, C the top, D the top right (the forward sweep over the rows),
// E the right, F the bottom right, G the bottom, H the bottom left (the backward sweep).

// std::lround of a finite float below 2^23 in magnitude, inline (a libm call per entry showed in
// the profile): exact, as truncation and the fraction are exact in float there.
inline int round_nonnegative(float v) {
  const int i = static_cast<int>(v);
  return i + (v - static_cast<float>(i) >= 0.5f ? 1 : 0);
}
inline int round_half_away(float v) {
  return v >= 0.0f ? round_nonnegative(v) : -round_nonnegative(-v);
}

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

using cv::v_int16x8;
constexpr int kLanes = v_int16x8::nlanes;  // 8: 128-bit vectors (SSE2 on any x86-64, NEON)

// One path's input at one pixel: its L at the previous pixel of the path (padded: see Sweeps),
// that L's minimum over d, P2 here, and where its L of this pixel goes.
struct PathIn {
  const std::int16_t* prev;
  int prev_min, p2;
  std::int16_t* out;
};

// The selection's buffers (section 3.3): the masks and indices of the disparity lanes, and the
// right map's running minimum and arg-min per q (offset by ndp: q = x - d may be negative).
struct SelectIn {
  const std::int16_t *smask, *didx, *rdidx;
  std::int16_t *right_min, *right_arg;
};

// The minima over the lanes of a, b, c, d into out[0..3], in one tree: 11 vector operations
// where four v_reduce_min take 4 x 6.
inline void reduce_min4(const v_int16x8& a, const v_int16x8& b, const v_int16x8& c,
                        const v_int16x8& d, int* out) {
  v_int16x8 lo, hi;
  cv::v_zip(a, b, lo, hi);  // a0 b0 a1 b1 a2 b2 a3 b3 | a4 b4 ...
  const v_int16x8 ab = cv::v_min(lo, hi);
  cv::v_zip(c, d, lo, hi);
  const v_int16x8 cd = cv::v_min(lo, hi);
  cv::v_int32x4 lo32, hi32;
  cv::v_zip(cv::v_reinterpret_as_s32(ab), cv::v_reinterpret_as_s32(cd), lo32, hi32);
  const v_int16x8 m = cv::v_min(cv::v_reinterpret_as_s16(lo32), cv::v_reinterpret_as_s16(hi32));
  // m: a b c d a b c d, each over 4 lanes of its vector
  alignas(16) std::int16_t lanes[kLanes];
  cv::v_store_aligned(lanes, cv::v_min(m, cv::v_rotate_right<4>(m)));
  for (int i = 0; i < 4; ++i) out[i] = lanes[i];
}

// L_r(p, d) = C(p, d) + min(L_r(p - r, d), L_r(p - r, d +- 1) + P1, min_i L_r(p - r, i) + P2)
//             - min_k L_r(p - r, k)                                                   (eq. 13)
// for every path of one sweep at one pixel p, vector by vector of 8 disparities (chunks of them;
// kChunks > 0 fixes the count at compile time), their sum into S(p, d) (eq. 14) and, with
// kSelect, the selection at p. kAlong: the path along the row (its prev just stored for the
// previous pixel: whole vectors with a vector of kBig either side, d -+ 1 formed in registers,
// because loads across two stores would miss the store-to-load forwarding at every pixel).
// kRows: the 3 paths from the previous row (prev padded by one kBig each side, loaded at d -+ 1).
// `pad` is 0 for d < D and kBig beyond (those lanes become kBig: a padding that never wins).
// S is kept biased by -2^15 so that the sum of 8 paths, up to 65528, fits int16 and compares
// signed; kInit starts it, otherwise s holds the other sweep's sum. Every sum of real lanes stays
// inside int16 (L <= max_cost + P2 <= 8191), so OpenCV's saturating + and - are exact. mins gets
// each path's min_d L_r(p, d); returns the selected d (kSelect), s keeps S(p, .).
template <int kChunks, bool kAlong, bool kRows, bool kInit, bool kSelect>
inline int pixel_step(int chunks_at_run_time, const std::int16_t* __restrict c,
                      const std::int16_t* __restrict pad, int p1, const PathIn& along,
                      const PathIn* rows, int* mins, std::int16_t* __restrict s,
                      const SelectIn& sel, int x, int nd) {
  const int chunks = kChunks > 0 ? kChunks : chunks_at_run_time;
  const v_int16x8 vp1 = cv::v_setall_s16(static_cast<std::int16_t>(p1));
  const v_int16x8 big = cv::v_setall_s16(static_cast<std::int16_t>(kBig));
  constexpr std::int16_t kTop = std::numeric_limits<std::int16_t>::max();
  const v_int16x8 top = cv::v_setall_s16(kTop), bottom = cv::v_setall_s16(-32768);
  v_int16x8 a_jump, a_min, a_low = big, a_before, a_here;
  if constexpr (kAlong) {
    a_jump = cv::v_setall_s16(static_cast<std::int16_t>(along.prev_min + along.p2));
    a_min = cv::v_setall_s16(static_cast<std::int16_t>(along.prev_min));
    a_before = cv::v_load(along.prev - kLanes);
    a_here = cv::v_load(along.prev);
  }
  v_int16x8 r_jump[3], r_min[3], r_low[3] = {big, big, big};
  if constexpr (kRows)
    for (int r = 0; r < 3; ++r) {
      r_jump[r] = cv::v_setall_s16(static_cast<std::int16_t>(rows[r].prev_min + rows[r].p2));
      r_min[r] = cv::v_setall_s16(static_cast<std::int16_t>(rows[r].prev_min));
    }
  v_int16x8 best = top, best_d = cv::v_setzero_s16();
  const bool clipped = x + 1 < nd;
  const v_int16x8 limit = cv::v_setall_s16(static_cast<std::int16_t>(std::min(nd, x + 1)));
  for (int k = 0; k < chunks; ++k) {
    const int o = k * kLanes;
    const v_int16x8 cost = cv::v_load(c + o), padding = cv::v_load(pad + o);
    v_int16x8 acc = kInit ? bottom : cv::v_load(s + o);
    if constexpr (kAlong) {
      const v_int16x8 after = cv::v_load(along.prev + o + kLanes);
      const v_int16x8 side =
          cv::v_min(cv::v_extract<kLanes - 1>(a_before, a_here), cv::v_extract<1>(a_here, after)) +
          vp1;
      const v_int16x8 l =
          cv::v_max(cost + cv::v_min(cv::v_min(a_here, side), a_jump) - a_min, padding);
      cv::v_store(along.out + o, l);
      a_low = cv::v_min(a_low, l);
      acc = acc + l;
      a_before = a_here;
      a_here = after;
    }
    if constexpr (kRows)
      for (int r = 0; r < 3; ++r) {
        const std::int16_t* q = rows[r].prev + o;
        const v_int16x8 side = cv::v_min(cv::v_load(q), cv::v_load(q + 2)) + vp1;
        const v_int16x8 l = cv::v_max(
            cost + cv::v_min(cv::v_min(cv::v_load(q + 1), side), r_jump[r]) - r_min[r], padding);
        cv::v_store(rows[r].out + 1 + o, l);
        r_low[r] = cv::v_min(r_low[r], l);
        acc = acc + l;
      }
    cv::v_store(s + o, acc);
    if constexpr (kSelect) {
      // Left: arg min over d < min(D, x + 1) per lane (the first of a tie). Right: pixel x offers
      // S(x, d) to q = x - d; x runs leftwards, so each q sees its d downwards (<= keeps the
      // lowest d of a tie).
      const v_int16x8 v = cv::v_max(acc, cv::v_load(sel.smask + o));
      const v_int16x8 d = cv::v_load(sel.didx + o);
      std::int16_t* rm = sel.right_min + x - o - (kLanes - 1);
      std::int16_t* ra = sel.right_arg + x - o - (kLanes - 1);
      const v_int16x8 rv = cv::v_reverse(v), old = cv::v_load(rm);
      cv::v_store(ra, cv::v_select(rv <= old, cv::v_load(sel.rdidx + o), cv::v_load(ra)));
      cv::v_store(rm, cv::v_min(rv, old));
      const v_int16x8 vl = clipped ? cv::v_max(v, cv::v_select(d < limit, bottom, top)) : v;
      best_d = cv::v_select(vl < best, d, best_d);
      best = cv::v_min(best, vl);
    }
  }
  if constexpr (kAlong && kRows) {
    reduce_min4(a_low, r_low[0], r_low[1], r_low[2], mins);
  } else {
    if constexpr (kAlong) mins[0] = cv::v_reduce_min(a_low);
    if constexpr (kRows)
      for (int r = 0; r < 3; ++r) mins[1 + r] = cv::v_reduce_min(r_low[r]);
  }
  if constexpr (kSelect) {
    const std::int16_t lowest = cv::v_reduce_min(best);
    return cv::v_reduce_min(cv::v_select(best == cv::v_setall_s16(lowest), best_d, top));
  }
  return 0;
}

// The buffers of one path that runs from the previous row: its L of the previous and of the
// current row, w + 2 slots of `stride` (slot x + 1 holds pixel x; slots 0 and w + 1 are the
// border's start, L = 0 with min 0, so a path entering the image there has L = C), and its
// minima.
struct RowPath {
  std::int16_t *prev, *cur;
  std::int16_t *prev_min, *cur_min;
  void swap() {
    std::swap(prev, cur);
    std::swap(prev_min, cur_min);
  }
};

// Parabola through (d - 1, a), (d, b), (d + 1, c): the offset of its vertex from d.
inline float parabola_offset(float a, float b, float c) {
  const float den = a - 2.0f * b + c;
  return den > 0.0f ? 0.5f * (a - c) / den : 0.0f;
}

// The aggregation (eqs. 13, 14) and selection of one level, in sweeps over the rows: the paths
// A (from the left: along the row rightwards), B (top left), C (top), D (top right) forward, row
// by row downwards; E (from the right), F (bottom right), G (bottom), H (bottom left) backward.
struct Sweeps {
  const cv::Mat &left, &right, &table;
  int w, h, nd, chunks, ndp, stride, p1;
  const int* p2_of_gradient;
  std::int16_t cap;
  const std::int16_t* pad;
  SelectIn sel;
  RowPath* row_paths;  // 3
  std::int16_t *horizontal[2], *row_start;
  cv::Mat &disparity, &right_disp;

  // The forward sweep over row y: the costs C(p, d) from the table (disparities that leave the
  // right image cost max_cost), then A, B, C, D; s_row gets their sum.
  template <int kChunks>
  void forward_row(int y, std::int16_t* c_row, std::int16_t* s_row) {
    const std::uint8_t* l = left.ptr<std::uint8_t>(y);
    const std::uint8_t* r = right.ptr<std::uint8_t>(y);
    const std::uint8_t* above = y > 0 ? left.ptr<std::uint8_t>(y - 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      std::int16_t* c = c_row + static_cast<std::size_t>(x) * ndp;
      const std::uint16_t* t = table.ptr<std::uint16_t>(l[x]);
      const int inside = std::min(nd, x + 1);
      for (int d = 0; d < inside; ++d) c[d] = static_cast<std::int16_t>(t[r[x - d]]);
      for (int d = inside; d < ndp; ++d) c[d] = cap;
    }
    int mins[4] = {0, 0, 0, 0};
    for (int x = 0; x < w; ++x) {
      const int ip = l[x];
      const PathIn along{x > 0 ? horizontal[(x & 1) ^ 1] : row_start, x > 0 ? mins[0] : 0,
                         p2_of_gradient[x > 0 ? std::abs(ip - l[x - 1]) : 0], horizontal[x & 1]};
      PathIn rows[3];
      for (int k = 0; k < 3; ++k) {
        const RowPath& rp = row_paths[k];
        const int px = x + k - 1;  // B: x - 1, C: x, D: x + 1 on the row above
        const bool starts = above == nullptr || px < 0 || px >= w;
        rows[k] = {rp.prev + static_cast<std::size_t>(px + 1) * stride, rp.prev_min[px + 1],
                   p2_of_gradient[starts ? 0 : std::abs(ip - above[px])],
                   rp.cur + static_cast<std::size_t>(x + 1) * stride};
      }
      pixel_step<kChunks, true, true, true, false>(
          chunks, c_row + static_cast<std::size_t>(x) * ndp, pad, p1, along, rows, mins,
          s_row + static_cast<std::size_t>(x) * ndp, sel, x, nd);
      for (int k = 0; k < 3; ++k)
        row_paths[k].cur_min[x + 1] = static_cast<std::int16_t>(mins[1 + k]);
    }
    for (int k = 0; k < 3; ++k) row_paths[k].swap();
  }

  // The backward sweep over row y, leftwards: E (5 and 8 paths) and, with below_paths, F, G, H;
  // S(p, .) is then complete and the selection (section 3.3) runs: the left disparity with the
  // sub-pixel vertex of a parabola through S at d - 1, d, d + 1, the right one from the same S
  // along the diagonal (q + d, d).
  template <int kChunks, bool kLeftwards, bool kBelow>
  void backward_row(int y, const std::int16_t* c_row, std::int16_t* s_row) {
    const std::uint8_t* l = left.ptr<std::uint8_t>(y);
    const std::uint8_t* below = kBelow && y + 1 < h ? left.ptr<std::uint8_t>(y + 1) : nullptr;
    float* dl = disparity.ptr<float>(y);
    // The right map holds whole disparities: 8 bits when they fit (its 3x3 median is then
    // OpenCV's fast 8-bit one, the same medians).
    float* dr = right_disp.depth() == CV_32F ? right_disp.ptr<float>(y) : nullptr;
    std::uint8_t* dr8 = dr ? nullptr : right_disp.ptr<std::uint8_t>(y);
    std::fill(sel.right_min - ndp, sel.right_min + w, std::numeric_limits<std::int16_t>::max());
    int mins[4] = {0, 0, 0, 0};
    for (int x = w - 1; x >= 0; --x) {
      const int ip = l[x];
      const bool first = x == w - 1;
      PathIn along{}, rows[3];
      if constexpr (kLeftwards)
        along = {first ? row_start : horizontal[(x & 1) ^ 1], first ? 0 : mins[0],
                 p2_of_gradient[first ? 0 : std::abs(ip - l[x + 1])], horizontal[x & 1]};
      if constexpr (kBelow)
        for (int k = 0; k < 3; ++k) {
          const RowPath& rp = row_paths[k];
          const int px = x + 1 - k;  // F: x + 1, G: x, H: x - 1 on the row below
          const bool starts = below == nullptr || px < 0 || px >= w;
          rows[k] = {rp.prev + static_cast<std::size_t>(px + 1) * stride, rp.prev_min[px + 1],
                     p2_of_gradient[starts ? 0 : std::abs(ip - below[px])],
                     rp.cur + static_cast<std::size_t>(x + 1) * stride};
        }
      std::int16_t* s = s_row + static_cast<std::size_t>(x) * ndp;
      const int b = pixel_step<kChunks, kLeftwards, kBelow, false, true>(
          chunks, c_row + static_cast<std::size_t>(x) * ndp, pad, p1, along, rows, mins, s, sel, x,
          nd);
      if constexpr (kBelow)
        for (int k = 0; k < 3; ++k)
          row_paths[k].cur_min[x + 1] = static_cast<std::int16_t>(mins[1 + k]);
      dl[x] = static_cast<float>(b);
      if (b > 0 && b + 1 < std::min(nd, x + 1)) {
        const auto unbiased = [&](int d) { return static_cast<float>(s[d] + 32768); };
        dl[x] += parabola_offset(unbiased(b - 1), unbiased(b), unbiased(b + 1));
      }
    }
    if constexpr (kBelow)
      for (int k = 0; k < 3; ++k) row_paths[k].swap();
    if (dr)
      for (int q = 0; q < w; ++q) dr[q] = static_cast<float>(sel.right_arg[q]);
    else
      for (int q = 0; q < w; ++q) dr8[q] = static_cast<std::uint8_t>(sel.right_arg[q]);
  }

  // 8 paths: the forward sweep keeps C and the partial S of the whole volume for the backward
  // one; 5 or 4 paths are one sweep, each row forward then back (E only, or none).
  template <int kChunks>
  void run(int paths, std::int16_t* cost, std::int16_t* sum, const std::function<void()>& reset) {
    const std::size_t row_size = static_cast<std::size_t>(w) * ndp;
    reset();
    if (paths == 8) {
      for (int y = 0; y < h; ++y) forward_row<kChunks>(y, cost + row_size * y, sum + row_size * y);
      reset();
      for (int y = h - 1; y >= 0; --y)
        backward_row<kChunks, true, true>(y, cost + row_size * y, sum + row_size * y);
      return;
    }
    for (int y = 0; y < h; ++y) {
      forward_row<kChunks>(y, cost, sum);
      if (paths == 5)
        backward_row<kChunks, true, false>(y, cost, sum);
      else
        backward_row<kChunks, false, false>(y, cost, sum);
    }
  }
};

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
  require(paths == 8 || paths == 5 || paths == 4, "sgm: paths must be 8, 5 or 4, got {}", paths);
  require(peak_filter_px >= 0 && peak_filter_px <= 1000000,
          "sgm: the peak filter size must be in 0..1000000 pixels, got {}", peak_filter_px);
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
      const int q = x - round_half_away(d[x]);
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
      t[k] = static_cast<std::uint16_t>(round_nonnegative(std::min(cap, scale * (best - mi[k]))));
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
  // The disparity axis padded to whole vectors; a slot of a path's L adds d = -1 and d = ndp.
  const int chunks = (nd + kLanes - 1) / kLanes, ndp = chunks * kLanes, stride = ndp + 2;
  const int paths = options_.paths;
  const std::size_t row_size = static_cast<std::size_t>(w) * ndp;
  // 8 paths: a forward sweep over the rows (4 paths) keeps C and the partial S of the whole
  // volume for the backward sweep (the other 4); 4 or 5 paths need one row of each.
  const std::size_t volume = paths == 8 ? row_size * h : row_size;
  const auto grow = [](std::vector<std::int16_t>& v, std::size_t n) {
    if (v.size() < n) v.resize(n);  // never shrinks: the levels and frames reuse it
  };
  grow(cost_, volume);
  grow(sum_, volume);
  const std::size_t slots = static_cast<std::size_t>(w + 2) * stride;
  const int row_slot = ndp + 2 * kLanes;  // a slot of A or E: whole vectors, kBig either side
  grow(path_, 6 * slots + static_cast<std::size_t>(stride) + 3 * row_slot);
  grow(mins_, static_cast<std::size_t>(6) * (w + 2));
  grow(aux_, static_cast<std::size_t>(4) * ndp + 2 * (static_cast<std::size_t>(w) + ndp));
  // aux_: pad (0 for d < D, kBig beyond), the selection's mask (-2^15 for d < D, the int16
  // maximum beyond), d, and d reversed within each vector; the right map's running minimum and
  // arg-min per q (from q = -ndp).
  std::int16_t* pad = aux_.data();
  std::int16_t* smask = pad + ndp;
  std::int16_t* didx = smask + ndp;
  std::int16_t* rdidx = didx + ndp;
  std::int16_t* right_min = rdidx + ndp;
  std::int16_t* right_arg = right_min + w + ndp;
  for (int d = 0; d < ndp; ++d) {
    pad[d] = d < nd ? 0 : static_cast<std::int16_t>(kBig);
    smask[d] = d < nd ? std::numeric_limits<std::int16_t>::min()
                      : std::numeric_limits<std::int16_t>::max();
    didx[d] = static_cast<std::int16_t>(d);
    rdidx[d] = static_cast<std::int16_t>(d / kLanes * kLanes + kLanes - 1 - d % kLanes);
  }
  // The path buffers: B, C, D of the forward sweep (F, G, H of the backward one) from the
  // previous row, the start slot (L = 0, min 0) of those, the start and the two slots of the
  // paths along the row.
  RowPath row_paths[3];
  for (int k = 0; k < 3; ++k)
    row_paths[k] = {path_.data() + 2 * k * slots, path_.data() + (2 * k + 1) * slots,
                    mins_.data() + 2 * k * (w + 2), mins_.data() + (2 * k + 1) * (w + 2)};
  std::int16_t* start = path_.data() + 6 * slots;
  std::int16_t* row_start = start + stride + kLanes;
  const auto start_slot = [&](std::int16_t* slot) {
    slot[0] = kBig;
    for (int d = 0; d < ndp; ++d) slot[d + 1] = pad[d];
    slot[ndp + 1] = kBig;
  };
  start_slot(start);
  for (std::int16_t* slot : {row_start, row_start + row_slot, row_start + 2 * row_slot}) {
    std::fill(slot - kLanes, slot, static_cast<std::int16_t>(kBig));
    std::copy(pad, pad + ndp, slot);
    std::fill(slot + ndp, slot + ndp + kLanes, static_cast<std::int16_t>(kBig));
  }
  const auto reset_row_paths = [&] {
    for (int i = 0; i < 2 * (w + 2); ++i)
      std::copy(start, start + stride, path_.data() + static_cast<std::size_t>(i) * stride);
    std::copy(path_.data(), path_.data() + 2 * slots, path_.data() + 2 * slots);
    std::copy(path_.data(), path_.data() + 2 * slots, path_.data() + 4 * slots);
    std::fill(mins_.begin(), mins_.begin() + 6 * (w + 2), std::int16_t{0});
  };
  int p2_of_gradient[256];  // P2 = P2' / |I_p - I_{p-r}|, never below P1
  for (int g = 0; g < 256; ++g)
    p2_of_gradient[g] = std::max(options_.p1, options_.p2 / std::max(1, g));
  disparity.create(h, w, CV_32F);
  right_disp_.create(h, w, nd <= 256 ? CV_8U : CV_32F);
  Sweeps sweeps{left,
                right,
                table_,
                w,
                h,
                nd,
                chunks,
                ndp,
                stride,
                options_.p1,
                p2_of_gradient,
                static_cast<std::int16_t>(options_.max_cost),
                pad,
                {smask, didx, rdidx, right_min + ndp, right_arg + ndp},
                row_paths,
                {row_start + row_slot, row_start + 2 * row_slot},
                row_start,
                disparity,
                right_disp_};
  // Fixed vector counts for the usual disparity ranges (16, 32, 64 and the hierarchy's levels).
  switch (chunks) {
    case 1:
      sweeps.run<1>(paths, cost_.data(), sum_.data(), reset_row_paths);
      break;
    case 2:
      sweeps.run<2>(paths, cost_.data(), sum_.data(), reset_row_paths);
      break;
    case 4:
      sweeps.run<4>(paths, cost_.data(), sum_.data(), reset_row_paths);
      break;
    case 8:
      sweeps.run<8>(paths, cost_.data(), sum_.data(), reset_row_paths);
      break;
    default:
      sweeps.run<0>(paths, cost_.data(), sum_.data(), reset_row_paths);
  }
  // 3x3 median on both, then the left-right check: D_b(p) is kept where the right disparity at
  // q = p - D_b(p) agrees within the tolerance; +inf elsewhere (occluded or mismatched).
  cv::medianBlur(disparity, disparity, 3);
  cv::medianBlur(right_disp_, right_disp_, 3);
  const float tol = static_cast<float>(options_.lr_tolerance_px);
  for (int y = 0; y < h; ++y) {
    float* dl = disparity.ptr<float>(y);
    const float* dr = right_disp_.depth() == CV_32F ? right_disp_.ptr<float>(y) : nullptr;
    const std::uint8_t* dr8 = right_disp_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int q = x - round_half_away(dl[x]);
      if (q < 0 || q >= w || std::abs(dl[x] - (dr ? dr[q] : static_cast<float>(dr8[q]))) > tol)
        dl[x] = kInf;
    }
  }
}

void SgmMatcher::peak_filter(int max_size, cv::Mat& disparity) {
  if (max_size <= 0) return;
  // OpenCV's speckle filter on fixed point (1/16 px; -16 marks invalid pixels and removed
  // segments), then the removed pixels invalidated in the float map.
  fixed_.create(disparity.size(), CV_16S);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    std::int16_t* f = fixed_.ptr<std::int16_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      f[x] = std::isfinite(d[x]) ? static_cast<std::int16_t>(std::lround(16.0f * d[x])) : -16;
  }
  cv::filterSpeckles(fixed_, -16, max_size, 16, speckle_buffer_);
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    const std::int16_t* f = fixed_.ptr<std::int16_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      if (f[x] == -16) d[x] = std::numeric_limits<float>::infinity();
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
    peak_filter(options_.peak_filter_px, result_);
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
  peak_filter(options_.peak_filter_px, result_);
  return result_;
}

}  // namespace visnav::vision
