#include "visnav/sim/texture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"

namespace visnav::sim {

Texture Texture::from_image(const cv::Mat& image, Wrap wrap) {
  require(!image.empty(), "texture image is empty");
  require(image.depth() == CV_8U, "texture image must be 8-bit (got depth {})", image.depth());
  cv::Mat bgr;
  switch (image.channels()) {
    case 1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      bgr = image.clone();
      break;
    case 4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      fail("texture image has {} channels (expected 1, 3 or 4)", image.channels());
  }
  Texture t;
  t.wrap = wrap;
  t.levels.push_back(bgr);
  // Box-filtered halving down to 1x1; odd sizes round up and INTER_AREA weights the overlap.
  while (t.levels.back().cols > 1 || t.levels.back().rows > 1) {
    const cv::Mat& prev = t.levels.back();
    cv::Mat next;
    cv::resize(prev, next,
               cv::Size(std::max(1, (prev.cols + 1) / 2), std::max(1, (prev.rows + 1) / 2)), 0, 0,
               cv::INTER_AREA);
    t.levels.push_back(next);
  }
  return t;
}

cv::Vec3f Texture::sample(double u, double v, int level) const {
  require(!levels.empty(), "sampling an empty texture");
  level = std::clamp(level, 0, level_count() - 1);
  int out[3];
  const detail::LevelView L = detail::level_view(*this, level);
  if (wrap == Wrap::kRepeat)
    detail::sample_bilinear<true>(L, u, v, out);
  else
    detail::sample_bilinear<false>(L, u, v, out);
  return {out[0] / 256.0f, out[1] / 256.0f, out[2] / 256.0f};
}

cv::Vec3d Texture::mean() const {
  require(!levels.empty(), "mean of an empty texture");
  const cv::Scalar m = cv::mean(levels[0]);
  return {m[0], m[1], m[2]};
}

Texture make_solid_texture(const cv::Vec3b& bgr) {
  return Texture::from_image(cv::Mat(4, 4, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])));
}

Texture make_checkerboard_texture(int squares_x, int squares_y, int square_px, int border_px,
                                  const cv::Vec3b& a, const cv::Vec3b& b, const cv::Vec3b& border,
                                  Wrap wrap) {
  require(squares_x > 0 && squares_y > 0 && square_px > 0 && border_px >= 0,
          "checkerboard {}x{} squares of {} px with border {} px is impossible", squares_x,
          squares_y, square_px, border_px);
  require(static_cast<long>(squares_x) * square_px + 2L * border_px <= 16384 &&
              static_cast<long>(squares_y) * square_px + 2L * border_px <= 16384,
          "checkerboard texture larger than 16384 texels");
  const int w = squares_x * square_px + 2 * border_px, h = squares_y * square_px + 2 * border_px;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(border[0], border[1], border[2]));
  for (int j = 0; j < squares_y; ++j)
    for (int i = 0; i < squares_x; ++i) {
      const cv::Vec3b& c = ((i + j) % 2 == 0) ? a : b;
      img(cv::Rect(border_px + i * square_px, border_px + j * square_px, square_px, square_px))
          .setTo(cv::Scalar(c[0], c[1], c[2]));
    }
  return Texture::from_image(img, wrap);
}

namespace {

cv::Scalar random_colour(Rng& rng) {
  return cv::Scalar(static_cast<double>(rng.index(256)), static_cast<double>(rng.index(256)),
                    static_cast<double>(rng.index(256)));
}

/// Tileable value noise in [0, 1] on a `cells` x `cells` lattice, smoothstep-interpolated.
void add_value_noise(cv::Mat& acc, int cells, double amplitude, Rng& rng) {
  std::vector<double> lattice(static_cast<std::size_t>(cells) * cells);
  for (double& x : lattice) x = rng.uniform();
  const int n = acc.rows;
  for (int y = 0; y < n; ++y) {
    const double gy = (y + 0.5) * cells / n - 0.5;
    const int y0 = static_cast<int>(std::floor(gy));
    double fy = gy - y0;
    fy = fy * fy * (3 - 2 * fy);
    const int ya = ((y0 % cells) + cells) % cells, yb = (ya + 1) % cells;
    auto* row = acc.ptr<float>(y);
    for (int x = 0; x < n; ++x) {
      const double gx = (x + 0.5) * cells / n - 0.5;
      const int x0 = static_cast<int>(std::floor(gx));
      double fx = gx - x0;
      fx = fx * fx * (3 - 2 * fx);
      const int xa = ((x0 % cells) + cells) % cells, xb = (xa + 1) % cells;
      const double v0 = lattice[ya * cells + xa] * (1 - fx) + lattice[ya * cells + xb] * fx;
      const double v1 = lattice[yb * cells + xa] * (1 - fx) + lattice[yb * cells + xb] * fx;
      row[x] += static_cast<float>(amplitude * (v0 * (1 - fy) + v1 * fy));
    }
  }
}

}  // namespace

Texture make_feature_texture(std::uint64_t seed, int size_px) {
  require(size_px >= 16 && size_px <= 8192, "feature texture size {} px out of range 16..8192",
          size_px);
  Rng rng(seed);
  const int n = size_px;
  cv::Mat img(n, n, CV_8UC3, cv::Scalar(128, 128, 128));
  // Coarse colour patches first, then ever smaller shapes on top: corners at every scale.
  for (int scale = n / 3; scale >= 3; scale /= 2) {
    const int count = std::max(4, 3 * (n / scale) * (n / scale) / 4);
    for (int k = 0; k < count; ++k) {
      const int cx = static_cast<int>(rng.index(n)), cy = static_cast<int>(rng.index(n));
      const int sx = std::max(2, static_cast<int>(scale * rng.uniform(0.3, 1.0)));
      const int sy = std::max(2, static_cast<int>(scale * rng.uniform(0.3, 1.0)));
      const cv::Scalar c = random_colour(rng);
      switch (rng.index(4)) {
        case 0:
        case 1:
          cv::rectangle(img, cv::Rect(cx - sx / 2, cy - sy / 2, sx, sy), c, cv::FILLED);
          break;
        case 2:
          cv::circle(img, {cx, cy}, std::max(1, sx / 2), c, cv::FILLED, cv::LINE_AA);
          break;
        default: {
          const cv::Point pts[3] = {{cx, cy},
                                    {cx + static_cast<int>(rng.uniform(-1, 1) * sx),
                                     cy + static_cast<int>(rng.uniform(-1, 1) * sy)},
                                    {cx + static_cast<int>(rng.uniform(-1, 1) * sx),
                                     cy + static_cast<int>(rng.uniform(-1, 1) * sy)}};
          cv::fillConvexPoly(img, pts, 3, c, cv::LINE_AA);
        }
      }
    }
  }
  // Fine per-texel noise so that no region is perfectly flat.
  cv::Mat noise(n, n, CV_8UC3);
  for (int y = 0; y < n; ++y) {
    auto* p = noise.ptr<std::uint8_t>(y);
    for (int x = 0; x < 3 * n; ++x) p[x] = static_cast<std::uint8_t>(rng.index(17));
  }
  cv::add(img, noise, img);
  return Texture::from_image(img, Wrap::kRepeat);
}

Texture make_brick_texture(std::uint64_t seed, int size_px) {
  require(size_px >= 16 && size_px <= 8192, "brick texture size {} px out of range 16..8192",
          size_px);
  Rng rng(seed);
  const int n = size_px, rows = 8, bricks_per_row = 4;
  const int bh = n / rows, bw = n / bricks_per_row, mortar = std::max(1, n / 64);
  cv::Mat img(n, n, CV_8UC3, cv::Scalar(175, 180, 185));  // mortar
  for (int r = 0; r < rows; ++r) {
    const int offset = (r % 2) * bw / 2;
    for (int b = -1; b < bricks_per_row; ++b) {
      const double shade = rng.uniform(0.75, 1.15);
      const cv::Scalar c(std::min(255.0, 60 * shade), std::min(255.0, 75 * shade),
                         std::min(255.0, 160 * shade));
      const int x0 = b * bw + offset + mortar / 2, y0 = r * bh + mortar / 2;
      // Draw wrapped copies so the texture tiles horizontally.
      for (int dx : {-n, 0, n})
        cv::rectangle(img, cv::Rect(x0 + dx, y0, bw - mortar, bh - mortar), c, cv::FILLED);
    }
  }
  cv::Mat noise(n, n, CV_32F, cv::Scalar(0));
  add_value_noise(noise, n / 4, 1.0, rng);
  add_value_noise(noise, n / 2, 1.0, rng);
  for (int y = 0; y < n; ++y) {
    auto* p = img.ptr<cv::Vec3b>(y);
    const float* q = noise.ptr<float>(y);
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c)
        p[x][c] = cv::saturate_cast<std::uint8_t>(p[x][c] * (0.85 + 0.15 * q[x]));
  }
  return Texture::from_image(img, Wrap::kRepeat);
}

Texture make_grass_texture(std::uint64_t seed, int size_px) {
  require(size_px >= 16 && size_px <= 8192, "grass texture size {} px out of range 16..8192",
          size_px);
  Rng rng(seed);
  const int n = size_px;
  cv::Mat a(n, n, CV_32F, cv::Scalar(0)), b(n, n, CV_32F, cv::Scalar(0));
  double amp = 0.5, total = 0.0;
  for (int cells = 4; cells <= n / 2; cells *= 2) {
    add_value_noise(a, cells, amp, rng);
    total += amp;
    amp *= 0.6;
  }
  add_value_noise(b, 8, 1.0, rng);  // green / brown mix
  cv::Mat img(n, n, CV_8UC3);
  for (int y = 0; y < n; ++y) {
    const float* pa = a.ptr<float>(y);
    const float* pb = b.ptr<float>(y);
    auto* p = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < n; ++x) {
      const double l = 0.45 + 0.9 * pa[x] / total;
      const double m = pb[x];
      p[x] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(l * (40 * (1 - m) + 50 * m)),
                       cv::saturate_cast<std::uint8_t>(l * (120 * (1 - m) + 90 * m)),
                       cv::saturate_cast<std::uint8_t>(l * (60 * (1 - m) + 110 * m)));
    }
  }
  return Texture::from_image(img, Wrap::kRepeat);
}

Texture make_poster_texture(const cv::Vec3b& colour, int square_px, int border_px) {
  require(square_px > 0 && border_px >= 0 && square_px + 2 * border_px <= 16384,
          "poster texture square {} px border {} px is impossible", square_px, border_px);
  const int n = square_px + 2 * border_px;
  cv::Mat img(n, n, CV_8UC3, cv::Scalar(255, 255, 255));
  img(cv::Rect(border_px, border_px, square_px, square_px))
      .setTo(cv::Scalar(colour[0], colour[1], colour[2]));
  return Texture::from_image(img, Wrap::kClamp);
}

Texture load_texture(const std::string& path, Wrap wrap) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  require(!img.empty(), "cannot read texture image '{}'", path);
  return Texture::from_image(img, wrap);
}

}  // namespace visnav::sim
