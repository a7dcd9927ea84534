#include "visnav/vision/harris_laplace.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::vision {
namespace {

struct Level {
  double sigma = 1.0;   // integration scale, full-resolution pixels
  double factor = 1.0;  // working image = full / factor
  cv::Mat lx, ly;       // derivatives at the differentiation scale (working resolution)
  cv::Mat harris;       // scale-normalised cornerness
  cv::Mat log;          // scale-normalised |Laplacian of Gaussian| at the integration scale
};

// A pixel of a level subsampled by `factor` (INTER_AREA) covers full-resolution pixels
// [i f, (i + 1) f), so its centre is at i f + (f - 1) / 2 (pixel centres at integers).
double to_full(double i, double factor) { return i * factor + 0.5 * (factor - 1); }
double to_level(double p, double factor) { return (p - 0.5 * (factor - 1)) / factor; }

// Sub-pixel offset of a 3-sample peak by the vertex of the fitting parabola, in [-0.5, 0.5].
double parabola_peak(double l, double c, double r) {
  const double d = l - 2 * c + r;
  if (!(d < 0)) return 0.0;
  return std::clamp(0.5 * (l - r) / d, -0.5, 0.5);
}

float sample(const cv::Mat& m, double x, double y) {
  const int ix = std::clamp(static_cast<int>(std::lround(x)), 0, m.cols - 1);
  const int iy = std::clamp(static_cast<int>(std::lround(y)), 0, m.rows - 1);
  return m.at<float>(iy, ix);
}

// Scale n: cornerness, derivatives and |LoG| at sigma0 scale_step^n, on an image subsampled
// for large scales (keeps Gaussian kernels short).
void build_level(const cv::Mat& base, const HarrisLaplaceOptions& o, int n, Level& L) {
  L.sigma = o.sigma0 * std::pow(o.scale_step, n);
  L.factor = 1.0;
  while (L.sigma / (2 * L.factor) >= 2.0) L.factor *= 2;
  cv::Mat img;
  if (L.factor > 1)
    cv::resize(base, img, cv::Size(), 1.0 / L.factor, 1.0 / L.factor, cv::INTER_AREA);
  else
    img = base;
  const double si = L.sigma / L.factor, sd = o.diff_ratio * si;
  cv::Mat blur_d;
  cv::GaussianBlur(img, blur_d, cv::Size(), sd, sd, cv::BORDER_REFLECT);
  cv::Sobel(blur_d, L.lx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(blur_d, L.ly, CV_32F, 0, 1, 1, 0.5);
  cv::Mat xx = L.lx.mul(L.lx), yy = L.ly.mul(L.ly), xy = L.lx.mul(L.ly);
  cv::GaussianBlur(xx, xx, cv::Size(), si, si, cv::BORDER_REFLECT);
  cv::GaussianBlur(yy, yy, cv::Size(), si, si, cv::BORDER_REFLECT);
  cv::GaussianBlur(xy, xy, cv::Size(), si, si, cv::BORDER_REFLECT);
  const float norm = static_cast<float>(std::pow(sd, 4));  // sigma_D^2 normalisation of M
  L.harris = (xx.mul(yy) - xy.mul(xy) - o.alpha * (xx + yy).mul(xx + yy)) * norm;
  cv::Mat blur_i, lap;
  cv::GaussianBlur(img, blur_i, cv::Size(), si, si, cv::BORDER_REFLECT);
  cv::Laplacian(blur_i, lap, CV_32F, 1);
  L.log = cv::abs(lap) * static_cast<float>(si * si);
}

// Scale selection: the normalised Laplacian `lap` at full-resolution (fx, fy) of level n must
// exceed its neighbours' at the same place.
bool laplacian_peaks(const std::vector<Level>& levels, int n, double fx, double fy, float lap) {
  bool peak = true;
  for (int m : {n - 1, n + 1}) {
    if (m < 0 || m >= static_cast<int>(levels.size())) continue;
    const Level& M = levels[m];
    if (sample(M.log, to_level(fx, M.factor), to_level(fy, M.factor)) >= lap) peak = false;
  }
  return peak;
}

// Dominant orientation (deg, bin centre) at (x, y) of level L: 36-bin gradient histogram,
// Gaussian window of 1.5 sigma.
float dominant_orientation(const Level& L, int x, int y) {
  const cv::Mat& R = L.harris;
  const double sw = 1.5 * L.sigma / L.factor;
  const int rad = static_cast<int>(std::ceil(3 * sw));
  float hist[36] = {0};
  for (int dy = -rad; dy <= rad; ++dy) {
    const int yy = y + dy;
    if (yy < 0 || yy >= R.rows) continue;
    for (int dx = -rad; dx <= rad; ++dx) {
      const int xx2 = x + dx;
      if (xx2 < 0 || xx2 >= R.cols) continue;
      const float gx = L.lx.at<float>(yy, xx2), gy = L.ly.at<float>(yy, xx2);
      const float w = std::exp(-static_cast<float>(dx * dx + dy * dy) / (2 * sw * sw));
      double a = std::atan2(gy, gx) * 180.0 / M_PI;
      if (a < 0) a += 360.0;
      hist[static_cast<int>(a / 10.0) % 36] += w * std::hypot(gx, gy);
    }
  }
  int best = 0;
  for (int b = 1; b < 36; ++b)
    if (hist[b] > hist[best]) best = b;
  return 10.0f * best + 5.0f;
}

}  // namespace

std::vector<cv::KeyPoint> detect_harris_laplace(const cv::Mat& gray,
                                                const HarrisLaplaceOptions& o) {
  require(!gray.empty(), "harris-laplace: empty image");
  require(o.num_scales >= 3 && o.sigma0 > 0 && o.scale_step > 1,
          "harris-laplace: need >= 3 scales, sigma0 > 0 and scale_step > 1");
  cv::Mat base;
  gray.convertTo(base, CV_32F, gray.depth() == CV_8U ? 1.0 / 255.0 : 1.0);
  if (base.channels() != 1) cv::cvtColor(base, base, cv::COLOR_BGR2GRAY);

  std::vector<Level> levels(o.num_scales);
  for (int n = 0; n < o.num_scales; ++n) build_level(base, o, n, levels[n]);

  std::vector<cv::KeyPoint> out;
  for (int n = 0; n < o.num_scales; ++n) {
    const Level& L = levels[n];
    const cv::Mat& R = L.harris;
    for (int y = 1; y + 1 < R.rows; ++y) {
      const float* r0 = R.ptr<float>(y - 1);
      const float* r1 = R.ptr<float>(y);
      const float* r2 = R.ptr<float>(y + 1);
      for (int x = 1; x + 1 < R.cols; ++x) {
        const float v = r1[x];
        if (v < o.harris_threshold) continue;
        if (v <= r1[x - 1] || v < r1[x + 1] || v <= r0[x - 1] || v <= r0[x] || v <= r0[x + 1] ||
            v < r2[x - 1] || v < r2[x] || v < r2[x + 1])
          continue;
        // Full-resolution position, refined to sub-pixel by a parabola through the cornerness
        // (a pixel of a subsampled level spans `factor` full pixels).
        const double fx = to_full(x + parabola_peak(r1[x - 1], v, r1[x + 1]), L.factor);
        const double fy = to_full(y + parabola_peak(r0[x], v, r2[x]), L.factor);
        const float lap = L.log.at<float>(y, x);
        if (lap < o.laplacian_threshold) continue;
        const bool peak = laplacian_peaks(levels, n, fx, fy, lap);
        if (!peak || n == 0 || n == o.num_scales - 1) continue;
        cv::KeyPoint kp(static_cast<float>(fx), static_cast<float>(fy),
                        static_cast<float>(o.size_factor * L.sigma), dominant_orientation(L, x, y),
                        v, 0);
        set_sift_octave(kp);
        out.push_back(kp);
      }
    }
  }
  return out;
}

void set_sift_octave(cv::KeyPoint& kp, int octave_layers) {
  require(octave_layers >= 1 && kp.size > 0, "set_sift_octave: need octave_layers >= 1, size > 0");
  // OpenCV's SIFT (4.x, calcDescriptors) unpacks octave = kp.octave & 255, layer = (>> 8) & 255,
  // describes from gpyr[(octave - first) * (layers + 3) + layer], whose blur is
  // 1.6 * 2^(octave + layer / layers) full-resolution pixels, with a window scaled by size / 2.
  // Level k = octave * layers + layer; k < 0 would make SIFT upsample the whole image, so the
  // finest scales share level 0 (they are at most 1.6 px).
  constexpr double kSiftSigma = 1.6;
  const double k = octave_layers * std::log2(0.5 * kp.size / kSiftSigma);
  const int level = std::max(0, static_cast<int>(std::lround(k)));
  kp.octave = (level / octave_layers) | ((level % octave_layers) << 8);
}

}  // namespace visnav::vision
