#pragma once
// Textures for the software renderer: a BGR image with its mipmap pyramid and fast fixed-point
// bilinear / trilinear sampling, plus deterministic procedural texture makers.
//
// Texture coordinates: u runs along image columns (right), v along rows (down); uv (0, 0) is the
// top-left corner of the top-left texel and (1, 1) the bottom-right corner of the bottom-right
// texel, so texel (i, j) has its centre at ((i + 0.5) / W, (j + 0.5) / H).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace visnav::sim {

/// What happens outside uv [0, 1]: tile the texture, or repeat the edge texels.
enum class Wrap { kRepeat, kClamp };

struct Texture {
  /// levels[0] is the full-resolution BGR CV_8UC3 image (continuous); levels[l] halves l times
  /// down to 1x1 (box filtered).
  std::vector<cv::Mat> levels;
  Wrap wrap = Wrap::kRepeat;

  /// Wraps a BGR (or grey, or BGRA) 8-bit image; builds the mipmap pyramid once.
  static Texture from_image(const cv::Mat& image, Wrap wrap = Wrap::kRepeat);

  int width(int level = 0) const { return levels.at(level).cols; }
  int height(int level = 0) const { return levels.at(level).rows; }
  int level_count() const { return static_cast<int>(levels.size()); }

  /// Bilinear sample at (u, v) of one mipmap level (level clamped to the pyramid); returns BGR in
  /// [0, 255]. The renderer uses the same arithmetic in its inner loop.
  cv::Vec3f sample(double u, double v, int level = 0) const;
  /// Mean colour of the full-resolution image.
  cv::Vec3d mean() const;
};

/// A flat colour (small image; every sample returns the colour exactly).
Texture make_solid_texture(const cv::Vec3b& bgr);

/// Checkerboard of squares_x x squares_y squares of square_px texels, starting with colour `a` at
/// the top-left square, with an optional border (border_px texels of colour `border`) all round.
/// It has (squares_x - 1) x (squares_y - 1) inner corners; inner corner (i, j) (0-based, i along
/// u) sits at texel coordinate (border_px + (i + 1) square_px, border_px + (j + 1) square_px).
/// Clamped (not tiled) so that the board's edge does not bleed into the opposite edge.
Texture make_checkerboard_texture(int squares_x, int squares_y, int square_px = 32,
                                  int border_px = 0, const cv::Vec3b& a = {0, 0, 0},
                                  const cv::Vec3b& b = {255, 255, 255},
                                  const cv::Vec3b& border = {255, 255, 255},
                                  Wrap wrap = Wrap::kClamp);

/// Random "feature-rich" texture: rectangles, blobs, lines and noise at several scales with strong
/// corners and no repetition, so SIFT / ORB find many distinctive features. Tileable is not
/// guaranteed (seams are just more features). size_px must be >= 16.
Texture make_feature_texture(std::uint64_t seed, int size_px = 512);

/// Brick wall: running-bond bricks with mortar lines and per-brick colour variation (tileable).
Texture make_brick_texture(std::uint64_t seed, int size_px = 256);

/// Grass / ground-like multi-scale green-brown noise (tileable).
Texture make_grass_texture(std::uint64_t seed, int size_px = 256);

/// Poster: a square of `colour` of square_px texels on a white border of border_px texels
/// (the colour target of the IBVS set-point paper). Clamped.
Texture make_poster_texture(const cv::Vec3b& colour, int square_px = 128, int border_px = 16);

/// Loads an image file (anything cv::imread reads). Throws visnav::Error if it cannot be read.
Texture load_texture(const std::string& path, Wrap wrap = Wrap::kRepeat);

namespace detail {

/// Raw view of one mipmap level for the renderer's inner loop.
struct LevelView {
  const std::uint8_t* data = nullptr;
  int w = 0, h = 0;
  int wmask = -1, hmask = -1;  // w - 1 / h - 1 for powers of two (fast wrapping), else -1
  std::size_t step = 0;        // bytes per row
};

inline LevelView level_view(const Texture& t, int level) {
  const cv::Mat& m = t.levels[level];
  const auto pow2 = [](int n) { return (n & (n - 1)) == 0 ? n - 1 : -1; };
  return {m.data, m.cols, m.rows, pow2(m.cols), pow2(m.rows), m.step[0]};
}

/// Fixed-point texel coordinate (16 fractional bits) of texture coordinate u on n texels, with
/// texel centres at i + 0.5. Truncation instead of floor costs at most 1/65536 texel.
inline std::int64_t to_fixed(double u, int n) {
  return static_cast<std::int64_t>(u * (n * 65536.0)) - 32768;
}

/// Texel indices i0, i0 + 1 (wrapped or clamped) of a fixed-point coordinate. kPow2 (with
/// kRepeat): the caller knows that n is a power of two (mask = n - 1), so there is no test.
template <bool kRepeat, bool kPow2 = false>
inline void texel_pair(std::int64_t X, int n, int mask, int& i0, int& i1) {
  const std::int64_t xi = X >> 16;
  if constexpr (kRepeat) {
    if (kPow2 || mask >= 0) {
      i0 = static_cast<int>(xi & mask);
      i1 = static_cast<int>((xi + 1) & mask);
    } else {
      i0 = static_cast<int>(((xi % n) + n) % n);
      i1 = i0 + 1 == n ? 0 : i0 + 1;
    }
  } else {
    i0 = static_cast<int>(xi < 0 ? 0 : (xi >= n ? n - 1 : xi));
    i1 = static_cast<int>(xi + 1 < 0 ? 0 : (xi + 1 >= n ? n - 1 : xi + 1));
  }
}

/// The four texels around fixed-point texel coordinates (U, V) and the 8-bit weights fx, fy.
struct BilinearTaps {
  const std::uint8_t *p00, *p10, *p01, *p11;
  int fx, fy;
};

template <bool kRepeat, bool kPow2 = false>
inline BilinearTaps bilinear_taps(const LevelView& L, std::int64_t U, std::int64_t V) {
  int x0, x1, y0, y1;
  texel_pair<kRepeat, kPow2>(U, L.w, L.wmask, x0, x1);
  texel_pair<kRepeat, kPow2>(V, L.h, L.hmask, y0, y1);
  const std::uint8_t* r0 = L.data + static_cast<std::size_t>(y0) * L.step;
  const std::uint8_t* r1 = L.data + static_cast<std::size_t>(y1) * L.step;
  return {r0 + 3 * x0, r0 + 3 * x1, r1 + 3 * x0, r1 + 3 * x1, static_cast<int>((U >> 8) & 255),
          static_cast<int>((V >> 8) & 255)};
}

/// Bilinear sample at fixed-point texel coordinates (U, V); out = BGR * 256.
template <bool kRepeat, bool kPow2 = false>
inline void fetch_bilinear(const LevelView& L, std::int64_t U, std::int64_t V, int out[3]) {
  const BilinearTaps t = bilinear_taps<kRepeat, kPow2>(L, U, V);
  const int w00 = (256 - t.fx) * (256 - t.fy), w10 = t.fx * (256 - t.fy),
            w01 = (256 - t.fx) * t.fy, w11 = t.fx * t.fy;
  for (int c = 0; c < 3; ++c)
    out[c] = (t.p00[c] * w00 + t.p10[c] * w10 + t.p01[c] * w01 + t.p11[c] * w11 + 128) >> 8;
}

#if defined(__SSE2__)
/// Per 8-bit weight f: f in eight 16-bit lanes, and (256 - f, f) in four pairs (for pmaddwd).
struct alignas(16) BilinearWeightTable {
  std::int16_t fx[256][8];
  std::int16_t fy[256][8];
};

constexpr BilinearWeightTable make_bilinear_weight_table() {
  BilinearWeightTable t{};
  for (int f = 0; f < 256; ++f)
    for (int i = 0; i < 8; ++i) {
      t.fx[f][i] = static_cast<std::int16_t>(f);
      t.fy[f][i] = static_cast<std::int16_t>(i % 2 ? f : 256 - f);
    }
  return t;
}

inline constexpr BilinearWeightTable kBilinearWeights = make_bilinear_weight_table();
#endif

/// fetch_bilinear rounded to bytes exactly as ((out + 128) >> 8) per channel, written to px[0..2].
/// With S the 16-bit-weighted sum (out = (S + 128) >> 8), that is (S + 32896) >> 16 (nested
/// floor divisions); S = (256 - fy) A + fy B with the row interpolations A, B < 65536, which
/// SSE2 computes for all channels at once in 16-bit lanes (A, B exact modulo 2^16), then
/// pmaddwd on A - 32768, B - 32768 (signed 16-bit) for S - 2^23. Bit-identical to the scalar
/// form (the renderer's identity test checks that on every option set).
template <bool kRepeat, bool kPow2 = false>
inline void fetch_bilinear_bgr(const LevelView& L, std::int64_t U, std::int64_t V,
                               std::uint8_t* px) {
  const auto [p00, p10, p01, p11, fx, fy] = bilinear_taps<kRepeat, kPow2>(L, U, V);
#if defined(__SSE2__)
  // Each texel as the two overlapping words (c0 c1), (c1 c2): no read beyond its 3 bytes; in
  // 16-bit lanes that is (c0, c1, c1, c2), lanes 0, 1 and 3 being the channels.
  auto word = [](const std::uint8_t* p) {
    std::uint16_t w;
    std::memcpy(&w, p, 2);
    return static_cast<int>(w);
  };
  __m128i left = _mm_cvtsi32_si128(word(p00));
  left = _mm_insert_epi16(left, word(p00 + 1), 1);
  left = _mm_insert_epi16(left, word(p01), 2);
  left = _mm_insert_epi16(left, word(p01 + 1), 3);
  __m128i right = _mm_cvtsi32_si128(word(p10));
  right = _mm_insert_epi16(right, word(p10 + 1), 1);
  right = _mm_insert_epi16(right, word(p11), 2);
  right = _mm_insert_epi16(right, word(p11 + 1), 3);
  const __m128i zero = _mm_setzero_si128();
  left = _mm_unpacklo_epi8(left, zero);    // p00 lanes 0-3, p01 lanes 4-7
  right = _mm_unpacklo_epi8(right, zero);  // p10, p11
  // A (lanes 0-3), B (lanes 4-7) = 256 left + fx (right - left), exact modulo 2^16.
  const __m128i ab = _mm_add_epi16(_mm_slli_epi16(left, 8),
                                   _mm_mullo_epi16(_mm_sub_epi16(right, left),
                                                   _mm_load_si128(reinterpret_cast<const __m128i*>(
                                                       kBilinearWeights.fx[fx]))));
  __m128i inter = _mm_unpacklo_epi16(ab, _mm_unpackhi_epi64(ab, ab));  // A0 B0 A1 B1 ...
  inter = _mm_xor_si128(inter, _mm_set1_epi16(static_cast<short>(0x8000)));
  __m128i sum =
      _mm_madd_epi16(inter, _mm_load_si128(reinterpret_cast<const __m128i*>(kBilinearWeights.fy[fy])));
  sum = _mm_srli_epi32(_mm_add_epi32(sum, _mm_set1_epi32((1 << 23) + 32896)), 16);
  sum = _mm_packs_epi32(sum, sum);
  const std::uint32_t v = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(sum, sum)));
  px[0] = static_cast<std::uint8_t>(v);
  px[1] = static_cast<std::uint8_t>(v >> 8);
  px[2] = static_cast<std::uint8_t>(v >> 24);
#else
  const int w00 = (256 - fx) * (256 - fy), w10 = fx * (256 - fy), w01 = (256 - fx) * fy,
            w11 = fx * fy;
  for (int c = 0; c < 3; ++c)
    px[c] = static_cast<std::uint8_t>(
        (p00[c] * w00 + p10[c] * w10 + p01[c] * w01 + p11[c] * w11 + 32896) >> 16);
#endif
}

/// Nearest-texel sample at fixed-point texel coordinates; out = BGR * 256.
template <bool kRepeat, bool kPow2 = false>
inline void fetch_nearest(const LevelView& L, std::int64_t U, std::int64_t V, int out[3]) {
  int x0, x1, y0, y1;
  texel_pair<kRepeat, kPow2>(U + 32768, L.w, L.wmask, x0, x1);
  texel_pair<kRepeat, kPow2>(V + 32768, L.h, L.hmask, y0, y1);
  const std::uint8_t* p = L.data + static_cast<std::size_t>(y0) * L.step + 3 * x0;
  for (int c = 0; c < 3; ++c) out[c] = p[c] << 8;
}

template <bool kRepeat>
inline void sample_bilinear(const LevelView& L, double u, double v, int out[3]) {
  fetch_bilinear<kRepeat>(L, to_fixed(u, L.w), to_fixed(v, L.h), out);
}

}  // namespace detail

}  // namespace visnav::sim
