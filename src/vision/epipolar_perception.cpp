#include "visnav/vision/epipolar_perception.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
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
                                     std::span<const float> scores,
                                     std::vector<std::uint8_t>* consistent) {
  EpipolarObservation e;
  if (consistent) consistent->clear();
  e.matches = static_cast<int>(std::min(x_cur.size(), x_ref.size()));
  if (e.matches < options.min_matches) {
    e.status = "too few matches";
    return e;
  }
  std::vector<Eigen::Vector2d> wrong_ref;
  std::vector<std::size_t> wrong;
  if (options.outliers.any()) {
    wrong_ref.assign(x_ref.begin(), x_ref.begin() + e.matches);
    wrong = options.outliers.apply(wrong_ref);
    x_ref = wrong_ref;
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
    if (consistent && (r.fundamental.ok || r.homography.ok))
      consistent->push_back(in_f || in_h ? 1 : 0);
  }
  if (consistent && !consistent->empty())
    for (const std::size_t i : wrong) (*consistent)[i] = 1;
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
  require(t.filter_strikes >= 1, "epipolar tracking: filter_strikes must be >= 1, got {}",
          t.filter_strikes);
  require(t.latency_frames >= 0 && t.max_tracks >= 8 && t.merge_budget >= 1,
          "epipolar tracking: latency_frames >= 0, max_tracks >= 8 and merge_budget >= 1 needed, "
          "got {}, {}, {}",
          t.latency_frames, t.max_tracks, t.merge_budget);
  require(
      t.window_px >= 3 && t.pyramid_levels >= 0 && t.max_fb_error_px > 0 && t.max_iterations >= 1,
      "epipolar tracking: window_px >= 3, pyramid_levels >= 0, max_fb_error_px > 0 and "
      "max_iterations >= 1 needed, got {}, {}, {}, {}",
      t.window_px, t.pyramid_levels, t.max_fb_error_px, t.max_iterations);
  ref_ = extractor_.extract(reference_image);
  // Deep copy: the extractor reuses its output buffers on the next call.
  ref_.descriptors = ref_.descriptors.clone();
}

EpipolarImagePerception::~EpipolarImagePerception() {
  // The worker uses members: it must finish before they go (its exception, if any, is dropped).
  if (pending_.valid()) pending_.wait();
}

std::optional<double> EpipolarImagePerception::last_wait_ms() const {
  if (!options_.tracking.enabled || !options_.tracking.asynchronous) return std::nullopt;
  return wait_ms_;
}

void EpipolarImagePerception::wait_pending() {
  if (!pending_.valid()) return;
  const auto t0 = SteadyClock::now();
  pending_.get();  // rethrows the worker's exception
  wait_ms_ += ms_since(t0);
}

void EpipolarImagePerception::reset_tracks() {
  if (pending_.valid()) pending_.wait();
  pending_ = {};
  tracks_.clear();
  prev_pyr_.clear();
  last_start_ = -1;
}

void EpipolarImagePerception::detect(const cv::Mat& image, std::vector<Track>& out,
                                     double& features_ms, double& matching_ms) {
  auto t0 = SteadyClock::now();
  const Features& cur = extractor_.extract(image);
  features_ms = ms_since(t0);
  t0 = SteadyClock::now();
  const std::vector<Match> matches =
      match_descriptors(cur.descriptors, ref_.descriptors, options_.matching, &match_work_);
  matching_ms = ms_since(t0);
  out.clear();
  for (const Match& m : matches)
    out.push_back({cur.keypoints[static_cast<std::size_t>(m.index1)].pt,
                   ref_.keypoints[static_cast<std::size_t>(m.index2)].pt, m.index2, m.distance});
}

void EpipolarImagePerception::run_worker() {
  // Only job_, extractor_ and match_work_ are written here; process() touches them again only
  // after pending_.get().
  const EpipolarTrackingOptions& o = options_.tracking;
  cv::buildOpticalFlowPyramid(job_.gray, job_.pyramid, cv::Size(o.window_px, o.window_px),
                              o.pyramid_levels);
  detect(job_.gray, job_.found, job_.features_ms, job_.matching_ms);
  if (o.worker_hook) {
    std::vector<cv::Point2f> cur, ref;
    for (const Track& t : job_.found) {
      cur.push_back(t.cur);
      ref.push_back(t.ref);
    }
    o.worker_hook(cur, ref);
    for (std::size_t i = 0; i < job_.found.size() && i < cur.size(); ++i) {
      job_.found[i].cur = cur[i];
      job_.found[i].ref = ref[i];
    }
  }
  // Hand over at most `budget`: new reference points first (best match first), then the oldest
  // tracks' re-anchors. Stable sorts: the order depends on the data only.
  const std::int64_t kNew = std::numeric_limits<std::int64_t>::min();
  auto key = [&](const Track& t) {
    const std::int64_t born = job_.tracked_born[static_cast<std::size_t>(t.ref_index)];
    return born < 0 ? kNew : born;
  };
  std::stable_sort(job_.found.begin(), job_.found.end(), [&](const Track& a, const Track& b) {
    const std::int64_t ka = key(a), kb = key(b);
    if (ka != kb) return ka < kb;
    return ka == kNew && a.score < b.score;
  });
  if (static_cast<int>(job_.found.size()) > job_.budget)
    job_.found.resize(static_cast<std::size_t>(job_.budget));
  for (Track& t : job_.found) t.born = job_.merge_at - options_.tracking.latency_frames;
}

void EpipolarImagePerception::track(const std::vector<cv::Mat>& from, std::vector<Track>& tracks) {
  // Pyramidal Lucas-Kanade forward, then backward from the result; a track survives if it comes
  // back within max_fb_error_px of where it started (drops occlusions and drifting windows).
  if (tracks.empty()) return;
  const EpipolarTrackingOptions& o = options_.tracking;
  const cv::Size win(o.window_px, o.window_px);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.max_iterations,
                              0.01);
  from_pts_.resize(tracks.size());
  for (std::size_t i = 0; i < tracks.size(); ++i) from_pts_[i] = tracks[i].cur;
  cv::calcOpticalFlowPyrLK(from, cur_pyr_, from_pts_, next_pts_, status_, err_, win,
                           o.pyramid_levels, crit);
  back_pts_ = from_pts_;  // initial guess for the backward pass
  cv::calcOpticalFlowPyrLK(cur_pyr_, from, next_pts_, back_pts_, back_status_, err_, win,
                           o.pyramid_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double max_fb2 = o.max_fb_error_px * o.max_fb_error_px;
  const float w = static_cast<float>(cur_pyr_[0].cols - 1);
  const float h = static_cast<float>(cur_pyr_[0].rows - 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const cv::Point2f& p = next_pts_[i];
    const cv::Point2f d = back_pts_[i] - from_pts_[i];
    if (!status_[i] || !back_status_[i] || d.dot(d) > max_fb2 || p.x < 0 || p.y < 0 || p.x > w ||
        p.y > h)
      continue;
    tracks[k] = tracks[i];
    tracks[k].cur = p;
    ++k;
  }
  tracks.resize(k);
}

void EpipolarImagePerception::merge(std::vector<Track>& found) {
  // Replenish, do not replace: a fresh match re-anchors the track of its reference point (KLT
  // drifts, a detection does not), the others are added unless they sit on a live track.
  std::vector<int> by_ref(ref_.keypoints.size(), -1);
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    by_ref[static_cast<std::size_t>(tracks_[i].ref_index)] = static_cast<int>(i);
  const std::size_t live = tracks_.size();
  for (const Track& f : found) {
    const int i = by_ref[static_cast<std::size_t>(f.ref_index)];
    if (i >= 0) {
      tracks_[static_cast<std::size_t>(i)] = f;
      continue;
    }
    bool taken = false;
    for (std::size_t j = 0; j < live && !taken; ++j) {
      const cv::Point2f d = tracks_[j].cur - f.cur;
      taken = d.dot(d) < 1.0f;
    }
    if (!taken) tracks_.push_back(f);
  }
  const std::size_t cap = static_cast<std::size_t>(std::max(1, options_.tracking.max_tracks));
  if (tracks_.size() > cap) {
    std::stable_sort(tracks_.begin(), tracks_.end(),
                     [](const Track& a, const Track& b) { return a.born > b.born; });
    tracks_.resize(cap);
  }
}

void EpipolarImagePerception::drop_inconsistent(const std::vector<std::uint8_t>& consistent) {
  if (!options_.tracking.epipolar_filter || consistent.size() != tracks_.size()) return;
  std::size_t k = 0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    t.strikes = consistent[i] ? 0 : t.strikes + 1;
    if (t.strikes < options_.tracking.filter_strikes) tracks_[k++] = t;
  }
  tracks_.resize(k);
}

void EpipolarImagePerception::process_synchronous(const cv::Mat& gray) {
  const EpipolarTrackingOptions& o = options_.tracking;
  const bool need_detect = prev_pyr_.empty() || frame_count_ - last_start_ >= o.redetect_every ||
                           static_cast<int>(tracks_.size()) < o.min_tracks ||
                           prev_pyr_[0].size() != cur_pyr_[0].size();
  const auto t0 = SteadyClock::now();
  if (!need_detect) track(prev_pyr_, tracks_);
  // Too few survivors: detect now rather than run the geometry on a handful of tracks.
  matching_ms_ = 0.0;
  if (need_detect || static_cast<int>(tracks_.size()) < options_.measure.min_matches) {
    detect(gray, tracks_, features_ms_, matching_ms_);
    last_start_ = frame_count_;
    detected_ = true;
  }
  features_ms_ = ms_since(t0) - matching_ms_;  // tracking (and detection) count as features
}

void EpipolarImagePerception::process_asynchronous(const cv::Mat& gray) {
  const EpipolarTrackingOptions& o = options_.tracking;
  if (!prev_pyr_.empty() && prev_pyr_[0].size() == cur_pyr_[0].size()) {
    track(prev_pyr_, tracks_);
  } else {
    tracks_.clear();
  }
  features_ms_ = matching_ms_ = 0.0;
  // Merge at the fixed frame (waiting if the worker is late), or when ready (latency 0).
  if (pending_.valid() &&
      (o.latency_frames > 0 ? frame_count_ >= job_.merge_at
                            : pending_.wait_for(std::chrono::seconds(0)) ==
                                  std::future_status::ready)) {
    wait_pending();
    if (job_.pyramid[0].size() == cur_pyr_[0].size()) {
      track(job_.pyramid, job_.found);  // from the detection's frame to this one
      merge(job_.found);
    }
    features_ms_ = job_.features_ms;
    matching_ms_ = job_.matching_ms;
    detected_ = true;
  }
  const bool start = !pending_.valid() &&
                     (last_start_ < 0 || frame_count_ - last_start_ >= o.redetect_every ||
                      static_cast<int>(tracks_.size()) < o.min_tracks);
  if (start) {
    gray.copyTo(job_.gray);
    job_.merge_at = frame_count_ + o.latency_frames;
    job_.tracked_born.assign(ref_.keypoints.size(), -1);
    for (const Track& t : tracks_) job_.tracked_born[static_cast<std::size_t>(t.ref_index)] = t.born;
    job_.budget = std::max(o.merge_budget, o.max_tracks - static_cast<int>(tracks_.size()));
    last_start_ = frame_count_;
    pending_ = std::async(std::launch::async, [this] { run_worker(); });
  }
}

Observation EpipolarImagePerception::process(const camera::Frame& frame) {
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  const EpipolarTrackingOptions& o = options_.tracking;
  const double cpu0 = thread_cpu_ms();
  detected_ = false;
  wait_ms_ = 0.0;
  if (!o.enabled) {
    detect(frame.image, tracks_, features_ms_, matching_ms_);
    detected_ = true;
  } else {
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
    if (o.asynchronous) {
      process_asynchronous(gray_);
    } else {
      process_synchronous(gray_);
    }
    ++frame_count_;
  }
  auto t0 = SteadyClock::now();
  x_cur_.resize(tracks_.size());
  x_ref_.resize(tracks_.size());
  scores_.resize(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    x_cur_[i] = {tracks_[i].cur.x, tracks_[i].cur.y};
    x_ref_[i] = {tracks_[i].ref.x, tracks_[i].ref.y};
    scores_[i] = tracks_[i].score;
  }
  EpipolarObservation e = measure_epipolar(x_cur_, x_ref_, options_.measure, scores_,
                                           &consistent_);
  if (o.enabled && o.asynchronous && tracks_.empty() && pending_.valid())
    e.status = "waiting for the first detection";
  geometry_ms_ = ms_since(t0);
  to_observation(e, obs);
  obs.points = x_cur_;
  if (o.enabled) drop_inconsistent(consistent_);
  obs.diagnostics.emplace_back("features_ms", features_ms_);
  obs.diagnostics.emplace_back("matching_ms", matching_ms_);
  obs.diagnostics.emplace_back("geometry_ms", geometry_ms_);
  if (o.enabled) {
    obs.diagnostics.emplace_back("detected", detected_ ? 1.0 : 0.0);
    obs.diagnostics.emplace_back("tracks", static_cast<double>(tracks_.size()));
    obs.diagnostics.emplace_back("wait_ms", wait_ms_);
  }
  // The control thread's CPU time (a wait for the worker costs none).
  obs.diagnostics.emplace_back("perceive_cpu_ms", thread_cpu_ms() - cpu0);
  return obs;
}

}  // namespace visnav::vision
