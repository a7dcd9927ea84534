#include "visnav/vision/colour_target.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "visnav/core/error.hpp"

namespace visnav::vision {
namespace {

using Vec2 = Eigen::Vector2d;
using Line = Eigen::Vector3d;  // homogeneous a x + b y + c = 0

Eigen::Vector3d bgr_at(const cv::Mat& img, int x, int y) {
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return {double(p[0]), double(p[1]), double(p[2])};
}

double median(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Per-channel median colour of the pixels at `offset` px along `normal` from points of the edge
// a-b (its middle 60 %).
std::optional<Eigen::Vector3d> side_colour(const cv::Mat& img, const Vec2& a, const Vec2& b,
                                           const Vec2& normal, double offset) {
  std::array<std::vector<double>, 3> ch;
  const int n = std::max(3, static_cast<int>((b - a).norm() * 0.6));
  for (int i = 0; i < n; ++i) {
    const double t = 0.2 + 0.6 * (i + 0.5) / n;
    const Vec2 p = a + t * (b - a) + offset * normal;
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
    const Eigen::Vector3d c = bgr_at(img, x, y);
    for (int k = 0; k < 3; ++k) ch[k].push_back(c[k]);
  }
  if (ch[0].size() < 3) return std::nullopt;
  return Eigen::Vector3d(median(ch[0]), median(ch[1]), median(ch[2]));
}

// Area-based sub-pixel line of the edge a-b of the quadrilateral whose inside contains `inside`.
// `trim_a`, `trim_b`: lengths along the edge near a and b left out (neighbouring edges).
std::optional<Line> refine_edge(const cv::Mat& img, const Vec2& a, const Vec2& b,
                                const Vec2& inside, double trim_a, double trim_b, int w) {
  const Vec2 d = b - a;
  const double len = d.norm();
  if (len < 4.0) return std::nullopt;
  Vec2 normal(-d.y() / len, d.x() / len);  // unit, pointing inside
  if (normal.dot(inside - a) < 0) normal = -normal;
  const auto fg = side_colour(img, a, b, normal, w + 2.0);
  const auto bg = side_colour(img, a, b, -normal, w + 2.0);
  if (!fg || !bg) return std::nullopt;
  const Eigen::Vector3d span = *fg - *bg;
  if (span.norm() < 20.0) return std::nullopt;  // no contrast to measure
  const Eigen::Vector3d g = span / span.squaredNorm();

  const bool steep = std::abs(d.y()) >= std::abs(d.x());  // walk rows, else columns
  // Parametrise by the walking coordinate s (y for steep, x for flat); q is the other one.
  const double sa = steep ? a.y() : a.x(), sb = steep ? b.y() : b.x();
  const double qa = steep ? a.x() : a.y(), qb = steep ? b.x() : b.y();
  const double ds = sb - sa, dq = qb - qa;
  const double per_s = len / std::abs(ds);  // edge length per unit of s
  const double s_lo = std::min(sa, sb), s_hi = std::max(sa, sb);
  // Inside lies towards larger q when the normal's q component is positive.
  const bool inside_up = (steep ? normal.x() : normal.y()) > 0;
  const int smax = steep ? img.rows : img.cols, qmax = steep ? img.cols : img.rows;

  std::vector<Vec2> pts;  // (s, q_edge)
  for (int s = static_cast<int>(std::ceil(s_lo)); s <= static_cast<int>(std::floor(s_hi)); ++s) {
    if (s < 0 || s >= smax) continue;
    const double along_a = std::abs(s - sa) * per_s, along_b = std::abs(sb - s) * per_s;
    if (along_a < trim_a || along_b < trim_b) continue;
    const double q0 = qa + (s - sa) * dq / ds;
    const int qc = static_cast<int>(std::lround(q0));
    const int q_first = qc - w, q_last = qc + w;
    if (q_first < 0 || q_last >= qmax) continue;
    double sum = 0.0;
    for (int q = q_first; q <= q_last; ++q) {
      const Eigen::Vector3d c = steep ? bgr_at(img, q, s) : bgr_at(img, s, q);
      sum += (c - *bg).dot(g);
    }
    // Inside length of the strip [q_first - 0.5, q_last + 0.5] is `sum`.
    const double q_edge = inside_up ? (q_last + 0.5) - sum : (q_first - 0.5) + sum;
    pts.emplace_back(s, q_edge);
  }
  if (pts.size() < 4) return std::nullopt;
  // Least squares q = m s + c.
  double ms = 0, mq = 0;
  for (const auto& p : pts) {
    ms += p.x();
    mq += p.y();
  }
  ms /= pts.size();
  mq /= pts.size();
  double sss = 0, ssq = 0;
  for (const auto& p : pts) {
    sss += (p.x() - ms) * (p.x() - ms);
    ssq += (p.x() - ms) * (p.y() - mq);
  }
  if (sss <= 0) return std::nullopt;
  const double m = ssq / sss, c = mq - m * ms;
  // q - m s - c = 0 in (x, y).
  return steep ? Line(1.0, -m, -c) : Line(-m, 1.0, -c);
}

std::optional<Vec2> intersect(const Line& l1, const Line& l2) {
  const Eigen::Vector3d p = l1.cross(l2);
  if (std::abs(p.z()) < 1e-12) return std::nullopt;
  return Vec2(p.x() / p.z(), p.y() / p.z());
}

double corner_sine(const Vec2& prev, const Vec2& c, const Vec2& next) {
  const Vec2 u = (prev - c).normalized(), v = (next - c).normalized();
  return std::abs(u.x() * v.y() - u.y() * v.x());
}

// Sub-pixel corners of the quadrilateral q (cyclic order); false if any edge could not be refined
// (those corners keep their polygon values).
bool refine_corners(const cv::Mat& img, std::array<Vec2, 4>& q, int w) {
  bool all = true;
  for (int iter = 0; iter < 2; ++iter) {
    Vec2 inside = Vec2::Zero();
    for (const auto& c : q) inside += 0.25 * c;
    std::array<std::optional<Line>, 4> lines;
    for (int i = 0; i < 4; ++i) {
      const Vec2& a = q[i];
      const Vec2& b = q[(i + 1) % 4];
      const double sin_a = std::max(0.2, corner_sine(q[(i + 3) % 4], a, b));
      const double sin_b = std::max(0.2, corner_sine(a, b, q[(i + 2) % 4]));
      // Keep the window (w + 1.5 px wide) clear of the neighbouring edge.
      lines[i] =
          refine_edge(img, a, b, inside, (w + 1.5) / sin_a + 1.0, (w + 1.5) / sin_b + 1.0, w);
    }
    all = true;
    std::array<Vec2, 4> out = q;
    for (int i = 0; i < 4; ++i) {
      const auto& l_in = lines[(i + 3) % 4];  // edge ending at corner i
      const auto& l_out = lines[i];           // edge starting at corner i
      if (!l_in || !l_out) {
        all = false;
        continue;
      }
      const auto p = intersect(*l_in, *l_out);
      if (!p || (*p - q[i]).norm() > 3.0) {  // implausible jump: keep the polygon corner
        all = false;
        continue;
      }
      out[i] = *p;
    }
    q = out;
  }
  return all;
}

// Reorders to TL, TR, BR, BL by the angle around the centroid (image y down).
std::array<Vec2, 4> image_order(const std::array<Vec2, 4>& q) {
  Vec2 g = Vec2::Zero();
  for (const auto& c : q) g += 0.25 * c;
  std::array<int, 4> idx{0, 1, 2, 3};
  std::array<double, 4> ang;
  for (int i = 0; i < 4; ++i) ang[i] = std::atan2(q[i].y() - g.y(), q[i].x() - g.x());
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return ang[a] < ang[b]; });
  int start = 0;
  double best = 1e9;
  for (int k = 0; k < 4; ++k) {
    const double dist = std::abs(std::remainder(ang[idx[k]] + 0.75 * M_PI, 2.0 * M_PI));
    if (dist < best) {
      best = dist;
      start = k;
    }
  }
  std::array<Vec2, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = q[idx[(start + k) % 4]];
  return out;
}

}  // namespace

void ColourTargetOptions::validate() const {
  require(!ranges.empty(), "colour target: no HSV ranges");
  for (const auto& r : ranges) {
    for (int k = 0; k < 3; ++k) {
      require(r.low[k] <= r.high[k], "colour target: HSV range low {} > high {} in channel {}",
              r.low[k], r.high[k], k);
    }
  }
  require(min_area_px >= 1, "colour target: min_area_px {} must be >= 1", min_area_px);
  require(morph_open_px >= 0, "colour target: morph_open_px {} must be >= 0", morph_open_px);
  require(edge_window_px >= 1, "colour target: edge_window_px {} must be >= 1", edge_window_px);
  require(border_margin_px >= 0, "colour target: border_margin_px {} must be >= 0",
          border_margin_px);
  require(quad_area_tolerance > 0 && quad_area_tolerance < 1,
          "colour target: quad_area_tolerance {} must be in (0, 1)", quad_area_tolerance);
}

ColourTargetResult detect_colour_target(const cv::Mat& bgr, const ColourTargetOptions& options) {
  ColourTargetBuffers buffers;
  return detect_colour_target(bgr, options, buffers);
}

ColourTargetResult detect_colour_target(const cv::Mat& bgr, const ColourTargetOptions& o,
                                        ColourTargetBuffers& buf) {
  require(!bgr.empty(), "colour target: empty image");
  require(bgr.type() == CV_8UC3, "colour target: image must be 8-bit BGR (CV_8UC3), got type {}",
          bgr.type());
  o.validate();
  ColourTargetResult res;

  cv::cvtColor(bgr, buf.hsv, cv::COLOR_BGR2HSV);
  buf.mask.create(bgr.size(), CV_8UC1);
  buf.mask.setTo(0);
  for (const auto& r : o.ranges) {
    cv::inRange(buf.hsv, r.low, r.high, buf.part);
    cv::bitwise_or(buf.mask, buf.part, buf.mask);
  }
  if (o.morph_open_px > 0) {
    const int k = 2 * o.morph_open_px + 1;
    cv::morphologyEx(buf.mask, buf.mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
  }
  const int n =
      cv::connectedComponentsWithStats(buf.mask, buf.labels, buf.stats, buf.centroids, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int a = buf.stats.at<int>(i, cv::CC_STAT_AREA);
    if (a > best_area) {
      best_area = a;
      best = i;
    }
  }
  if (best < 0) {
    res.status = "target lost: no pixels in range";
    return res;
  }
  res.area_px = best_area;
  res.centroid = {buf.centroids.at<double>(best, 0), buf.centroids.at<double>(best, 1)};
  if (best_area < o.min_area_px) {
    res.status =
        fmt::format("target lost: largest blob {} px < min_area {} px", best_area, o.min_area_px);
    return res;
  }
  const int left = buf.stats.at<int>(best, cv::CC_STAT_LEFT);
  const int top = buf.stats.at<int>(best, cv::CC_STAT_TOP);
  const int right = left + buf.stats.at<int>(best, cv::CC_STAT_WIDTH) - 1;
  const int bottom = top + buf.stats.at<int>(best, cv::CC_STAT_HEIGHT) - 1;
  const int m = o.border_margin_px;
  if (left < m || top < m || right > bgr.cols - 1 - m || bottom > bgr.rows - 1 - m) {
    res.status = "target lost: touches the image border";
    return res;
  }

  // The blob's outline -> convex hull -> 4-gon by Douglas-Peucker with a growing tolerance.
  cv::compare(buf.labels, best, buf.blob, cv::CMP_EQ);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(buf.blob, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const auto largest = std::max_element(
      contours.begin(), contours.end(),
      [](const auto& a, const auto& b) { return cv::contourArea(a) < cv::contourArea(b); });
  std::vector<cv::Point> hull, poly;
  if (largest != contours.end()) cv::convexHull(*largest, hull);
  const double perimeter = hull.empty() ? 0.0 : cv::arcLength(hull, true);
  for (double f = 0.01; f <= 0.1 && perimeter > 0; f += 0.005) {
    cv::approxPolyDP(hull, poly, f * perimeter, true);
    if (poly.size() <= 4) break;
  }
  const double blob_area = largest == contours.end() ? 0.0 : cv::contourArea(*largest);
  if (poly.size() != 4 || !cv::isContourConvex(poly) || blob_area <= 0 ||
      std::abs(cv::contourArea(poly) / blob_area - 1.0) > o.quad_area_tolerance ||
      blob_area / cv::contourArea(hull) < 1.0 - o.quad_area_tolerance) {
    res.status = "target lost: not a quadrilateral";
    return res;
  }
  std::array<Vec2, 4> q;
  for (int i = 0; i < 4; ++i) q[i] = Vec2(poly[i].x, poly[i].y);
  if (o.subpixel) res.refined = refine_corners(bgr, q, o.edge_window_px);
  res.corners = image_order(q);
  res.found = true;
  res.status = "ok";
  return res;
}

ColourTargetPerception::ColourTargetPerception(ColourTargetOptions options)
    : options_(std::move(options)) {
  options_.validate();
}

Observation ColourTargetPerception::process(const camera::Frame& frame) {
  last_ = detect_colour_target(frame.image, options_, buffers_);
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  obs.valid = last_.found;
  obs.status = last_.status;
  if (last_.found) obs.points.assign(last_.corners.begin(), last_.corners.end());
  obs.diagnostics = {{"target_found", last_.found ? 1.0 : 0.0},
                     {"target_area_px", last_.area_px},
                     {"target_centroid_u", last_.centroid.x()},
                     {"target_centroid_v", last_.centroid.y()}};
  return obs;
}

}  // namespace visnav::vision
