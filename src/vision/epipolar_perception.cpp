#include "visnav/vision/epipolar_perception.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/core/stage_clock.hpp"

namespace visnav::vision {

void to_observation(const EpipolarObservation& e, Observation& obs) {
  obs.valid = e.valid;
  obs.status = e.status;
  obs.payload = e;
  auto& d = obs.diagnostics;
  d.emplace_back("matches", e.matches);
  d.emplace_back("inliers", e.inliers);
  d.emplace_back("epipoles_ok", e.epipoles_ok ? 1.0 : 0.0);
  d.emplace_back("e_c_u", e.e_c_u);
  d.emplace_back("e_c_v", e.e_c_v);
  d.emplace_back("e_t_u", e.e_t_u);
  d.emplace_back("e_t_v", e.e_t_v);
  d.emplace_back("conditioning", e.conditioning);
  d.emplace_back("prefers_h", e.prefers_h ? 1.0 : 0.0);
  d.emplace_back("gric_f", e.gric_f);
  d.emplace_back("gric_h", e.gric_h);
  d.emplace_back("scale_ok", e.scale_ok ? 1.0 : 0.0);
  d.emplace_back("scale", e.scale);
  d.emplace_back("scale_mad", e.scale_mad);
  d.emplace_back("rotation_deg", e.rotation * 180.0 / M_PI);
  d.emplace_back("shift_v", e.shift_v);
}

Eigen::Vector2d derotate_pixel(const Eigen::Matrix3d& K, const Eigen::Vector2d& px,
                               double rotation) {
  // Ray in the robot frame (forward, left, up) = (1, -x, -y); turning it by `rotation` about up
  // expresses it in a frame turned by -rotation, i.e. the reference orientation.
  const double x = (px.x() - K(0, 2)) / K(0, 0);
  const double y = (px.y() - K(1, 2)) / K(1, 1);
  const double c = std::cos(rotation), s = std::sin(rotation);
  const double fwd = c + x * s;
  const double xr = (x * c - s) / fwd;
  const double yr = y / fwd;
  return {K(0, 2) + K(0, 0) * xr, K(1, 2) + K(1, 1) * yr};
}

ScaleRotation estimate_scale_rotation(const Eigen::Matrix3d& K,
                                      std::span<const Eigen::Vector2d> x_cur,
                                      std::span<const Eigen::Vector2d> x_ref, int iterations) {
  ScaleRotation out;
  const std::size_t n = std::min(x_cur.size(), x_ref.size());
  if (n < 6) return out;
  const Eigen::Vector2d c(K(0, 2), K(1, 2));
  std::vector<Eigen::Vector2d> p(n), q(n);
  std::vector<double> w(n, 1.0), res(n);
  double rotation = 0.0, s = 1.0, tu = 0.0, tv = 0.0;
  for (std::size_t i = 0; i < n; ++i) q[i] = x_ref[i] - c;
  for (int it = 0; it < std::max(1, iterations) + 2; ++it) {
    for (std::size_t i = 0; i < n; ++i) p[i] = derotate_pixel(K, x_cur[i], rotation) - c;
    // Weighted least squares for q = s p + (tu, tv), then trimming at 3 robust sigmas.
    for (int irls = 0; irls < 3; ++irls) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        if (w[i] <= 0) continue;
        const Eigen::Vector3d ju(p[i].x(), 1, 0), jv(p[i].y(), 0, 1);
        A += w[i] * (ju * ju.transpose() + jv * jv.transpose());
        b += w[i] * (ju * q[i].x() + jv * q[i].y());
      }
      if (std::abs(A.determinant()) < 1e-9) return out;
      const Eigen::Vector3d sol = A.ldlt().solve(b);
      s = sol(0);
      tu = sol(1);
      tv = sol(2);
      for (std::size_t i = 0; i < n; ++i)
        res[i] = (q[i] - s * p[i] - Eigen::Vector2d(tu, tv)).norm();
      std::vector<double> tmp = res;
      const double sigma = std::max(0.3, 1.4826 * median_in_place(tmp));
      for (std::size_t i = 0; i < n; ++i) w[i] = res[i] < 3.0 * sigma ? 1.0 : 0.0;
    }
    if (!(s > 0.05)) return out;
    // A residual horizontal shift tu means the points still need turning by -tu / (s f).
    if (it < std::max(1, iterations)) rotation -= std::atan(tu / (s * K(0, 0)));
  }
  // Spread of the scale: per-point radial ratios of the inliers far enough from the centre.
  std::vector<double> ratios;
  for (std::size_t i = 0; i < n; ++i) {
    if (w[i] <= 0 || p[i].norm() < 20.0) continue;
    ratios.push_back(p[i].norm() / (q[i] - Eigen::Vector2d(tu, tv)).norm());
  }
  double mad = 0;
  if (!ratios.empty()) {
    std::vector<double> tmp = ratios;
    const double med = median_in_place(tmp);
    for (double& r : ratios) r = std::abs(r - med);
    mad = 1.4826 * median_in_place(ratios);
  }
  out.ok = std::isfinite(s) && std::isfinite(rotation);
  out.scale = 1.0 / s;  // size of the current features relative to the reference
  out.rotation = rotation;
  out.shift_v = tv;
  out.scale_mad = mad;
  return out;
}

EpipolarObservation measure_epipolar(std::span<const Eigen::Vector2d> x_cur,
                                     std::span<const Eigen::Vector2d> x_ref,
                                     const EpipolarMeasureOptions& options,
                                     std::span<const float> scores) {
  EpipolarObservation e;
  e.matches = static_cast<int>(std::min(x_cur.size(), x_ref.size()));
  if (e.matches < options.min_matches) {
    e.status = "too few matches";
    return e;
  }
  TwoViewOptions tv = options.two_view;
  tv.epipoles.image_width = options.assumed.width;
  tv.epipoles.image_height = options.assumed.height;
  const TwoViewResult r = estimate_two_view(x_cur, x_ref, tv, scores);
  e.gric_f = r.gric_f;
  e.gric_h = r.gric_h;
  e.prefers_h = r.model == TwoViewModel::kHomography;
  e.conditioning = r.epipoles.conditioning;
  if (r.fundamental.ok) {
    e.inliers = r.fundamental.num_inliers;
    if (r.epipoles.image1.pixel && r.epipoles.image2.pixel) {
      e.epipoles_ok = true;
      e.e_c_u = r.epipoles.image1.pixel->x();
      e.e_c_v = r.epipoles.image1.pixel->y();
      e.e_t_u = r.epipoles.image2.pixel->x();
      e.e_t_v = r.epipoles.image2.pixel->y();
    }
  }
  // Scale and rotation on the inliers of F or H (outliers would bias the least squares).
  std::vector<Eigen::Vector2d> a, b;
  a.reserve(x_cur.size());
  b.reserve(x_cur.size());
  for (std::size_t i = 0; i < static_cast<std::size_t>(e.matches); ++i) {
    const bool in_f =
        r.fundamental.ok && i < r.fundamental.inlier_mask.size() && r.fundamental.inlier_mask[i];
    const bool in_h =
        r.homography.ok && i < r.homography.inlier_mask.size() && r.homography.inlier_mask[i];
    if (in_f || in_h || (!r.fundamental.ok && !r.homography.ok)) {
      a.push_back(x_cur[i]);
      b.push_back(x_ref[i]);
    }
  }
  const ScaleRotation sr = estimate_scale_rotation(options.assumed.matrix(), a, b);
  e.scale_ok = sr.ok && static_cast<int>(a.size()) >= options.min_matches;
  e.scale = sr.scale;
  e.scale_mad = sr.scale_mad;
  e.rotation = sr.rotation;
  e.shift_v = sr.shift_v;
  e.valid = e.epipoles_ok || e.scale_ok;
  e.status = e.valid ? "ok" : (r.ok ? "epipoles at infinity" : r.status);
  return e;
}

EpipolarPointPerception::EpipolarPointPerception(std::vector<Eigen::Vector3d> points,
                                                 const camera::PinholeCamera& camera,
                                                 const Eigen::Isometry3d& reference_pose,
                                                 std::function<Eigen::Isometry3d()> world_T_camera,
                                                 const Options& options, Rng rng)
    : points_(std::move(points)),
      camera_(camera),
      world_T_camera_(std::move(world_T_camera)),
      options_(options),
      rng_(rng) {
  require(options.noise_px >= 0, "epipolar point perception: noise_px must be >= 0, got {}",
          options.noise_px);
  const Eigen::Isometry3d cam_T_world = reference_pose.inverse();
  ref_px_.resize(points_.size());
  ref_visible_.assign(points_.size(), 0);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d pc = cam_T_world * points_[i];
    if (pc.z() < 0.1) continue;
    const Eigen::Vector2d px = camera_.project(pc);
    if (!camera_.in_image(px)) continue;
    ref_px_[i] =
        px + Eigen::Vector2d(rng_.normal(0, options.noise_px), rng_.normal(0, options.noise_px));
    ref_visible_[i] = 1;
  }
}

Observation EpipolarPointPerception::process(const camera::Frame& frame) {
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  const Eigen::Isometry3d cam_T_world = world_T_camera_().inverse();
  x_cur_.clear();
  x_ref_.clear();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!ref_visible_[i]) continue;
    const Eigen::Vector3d pc = cam_T_world * points_[i];
    if (pc.z() < 0.1) continue;
    Eigen::Vector2d px = camera_.project(pc);
    if (!camera_.in_image(px)) continue;
    if (options_.outlier_fraction > 0 && rng_.uniform() < options_.outlier_fraction) {
      px = {rng_.uniform(0, camera_.width()), rng_.uniform(0, camera_.height())};
    } else {
      px += Eigen::Vector2d(rng_.normal(0, options_.noise_px), rng_.normal(0, options_.noise_px));
    }
    x_cur_.push_back(px);
    x_ref_.push_back(ref_px_[i]);
  }
  const EpipolarObservation e = measure_epipolar(x_cur_, x_ref_, options_.measure);
  to_observation(e, obs);
  obs.points = x_cur_;
  return obs;
}

EpipolarImagePerception::EpipolarImagePerception(const cv::Mat& reference_image,
                                                 const Options& options)
    : options_(options), extractor_(options.features) {
  require(!reference_image.empty(), "epipolar image perception: empty reference image");
  const EpipolarTrackingOptions& t = options.tracking;
  require(t.redetect_every >= 1, "epipolar tracking: redetect_every must be >= 1, got {}",
          t.redetect_every);
  require(
      t.window_px >= 3 && t.pyramid_levels >= 0 && t.max_fb_error_px > 0 && t.max_iterations >= 1,
      "epipolar tracking: window_px >= 3, pyramid_levels >= 0, max_fb_error_px > 0 and "
      "max_iterations >= 1 needed, got {}, {}, {}, {}",
      t.window_px, t.pyramid_levels, t.max_fb_error_px, t.max_iterations);
  ref_ = extractor_.extract(reference_image);
  // Deep copy: the extractor reuses its output buffers on the next call.
  ref_.descriptors = ref_.descriptors.clone();
}

void EpipolarImagePerception::reset_tracks() {
  track_cur_.clear();
  track_ref_.clear();
  track_score_.clear();
  prev_pyr_.clear();
  frames_since_detect_ = 0;
}

void EpipolarImagePerception::detect_and_match(const cv::Mat& image) {
  auto t0 = SteadyClock::now();
  const Features& cur = extractor_.extract(image);
  features_ms_ = ms_since(t0);
  t0 = SteadyClock::now();
  const std::vector<Match> matches =
      match_descriptors(cur.descriptors, ref_.descriptors, options_.matching, &match_work_);
  matching_ms_ = ms_since(t0);
  track_cur_.clear();
  track_ref_.clear();
  track_score_.clear();
  for (const Match& m : matches) {
    track_cur_.push_back(cur.keypoints[static_cast<std::size_t>(m.index1)].pt);
    track_ref_.push_back(ref_.keypoints[static_cast<std::size_t>(m.index2)].pt);
    track_score_.push_back(m.distance);
  }
  detected_ = true;
  frames_since_detect_ = 0;
}

void EpipolarImagePerception::track(const cv::Mat& gray) {
  // Pyramidal Lucas-Kanade forward, then backward from the result; a track survives if it comes
  // back within max_fb_error_px of where it started (drops occlusions and drifting windows).
  const EpipolarTrackingOptions& o = options_.tracking;
  const cv::Size win(o.window_px, o.window_px);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.max_iterations,
                              0.01);
  cv::calcOpticalFlowPyrLK(prev_pyr_, cur_pyr_, track_cur_, next_pts_, status_, err_, win,
                           o.pyramid_levels, crit);
  back_pts_ = track_cur_;  // initial guess for the backward pass
  cv::calcOpticalFlowPyrLK(cur_pyr_, prev_pyr_, next_pts_, back_pts_, back_status_, err_, win,
                           o.pyramid_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double max_fb2 = o.max_fb_error_px * o.max_fb_error_px;
  const float w = static_cast<float>(gray.cols - 1), h = static_cast<float>(gray.rows - 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < track_cur_.size(); ++i) {
    const cv::Point2f& p = next_pts_[i];
    const cv::Point2f d = back_pts_[i] - track_cur_[i];
    if (!status_[i] || !back_status_[i] || d.dot(d) > max_fb2 || p.x < 0 || p.y < 0 || p.x > w ||
        p.y > h)
      continue;
    track_cur_[k] = p;
    track_ref_[k] = track_ref_[i];
    track_score_[k] = track_score_[i];
    ++k;
  }
  track_cur_.resize(k);
  track_ref_.resize(k);
  track_score_.resize(k);
  detected_ = false;
  ++frames_since_detect_;
}

Observation EpipolarImagePerception::process(const camera::Frame& frame) {
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  const EpipolarTrackingOptions& o = options_.tracking;
  if (!o.enabled) {
    detect_and_match(frame.image);
  } else {
    auto t0 = SteadyClock::now();
    if (frame.image.channels() == 1) {
      frame.image.copyTo(gray_);
    } else {
      cv::cvtColor(frame.image, gray_,
                   frame.image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    }
    // One pyramid per frame, reused as the previous pyramid of the next frame.
    std::swap(prev_pyr_, cur_pyr_);
    cv::buildOpticalFlowPyramid(gray_, cur_pyr_, cv::Size(o.window_px, o.window_px),
                                o.pyramid_levels);
    const bool need_detect = prev_pyr_.empty() || frames_since_detect_ + 1 >= o.redetect_every ||
                             static_cast<int>(track_cur_.size()) < o.min_tracks ||
                             prev_pyr_[0].size() != cur_pyr_[0].size();
    if (!need_detect) track(gray_);
    // Too few survivors: detect now rather than run the geometry on a handful of tracks.
    if (need_detect || static_cast<int>(track_cur_.size()) < options_.measure.min_matches) {
      detect_and_match(gray_);
      features_ms_ = ms_since(t0) - matching_ms_;  // grey, pyramid, (tracking,) detection
    } else {
      features_ms_ = ms_since(t0);  // grey, pyramid and tracking
      matching_ms_ = 0.0;
    }
  }
  auto t0 = SteadyClock::now();
  x_cur_.resize(track_cur_.size());
  x_ref_.resize(track_cur_.size());
  for (std::size_t i = 0; i < track_cur_.size(); ++i) {
    x_cur_[i] = {track_cur_[i].x, track_cur_[i].y};
    x_ref_[i] = {track_ref_[i].x, track_ref_[i].y};
  }
  scores_.assign(track_score_.begin(), track_score_.end());
  const EpipolarObservation e = measure_epipolar(x_cur_, x_ref_, options_.measure, scores_);
  geometry_ms_ = ms_since(t0);
  to_observation(e, obs);
  obs.points = x_cur_;
  obs.diagnostics.emplace_back("features_ms", features_ms_);
  obs.diagnostics.emplace_back("matching_ms", matching_ms_);
  obs.diagnostics.emplace_back("geometry_ms", geometry_ms_);
  if (o.enabled) {
    obs.diagnostics.emplace_back("detected", detected_ ? 1.0 : 0.0);
    obs.diagnostics.emplace_back("tracks", static_cast<double>(track_cur_.size()));
  }
  return obs;
}

}  // namespace visnav::vision
