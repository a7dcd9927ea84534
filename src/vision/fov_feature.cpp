#include "visnav/vision/fov_feature.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "visnav/core/error.hpp"
#include "visnav/vision/fundamental.hpp"

namespace visnav::vision {

Eigen::Vector2d colour_target_centre(const ColourTargetResult& t) {
  // TL + s (BR - TL) = TR + u (BL - TR).
  const Eigen::Vector2d a = t.corners[0], b = t.corners[2], c = t.corners[1], d = t.corners[3];
  Eigen::Matrix2d A;
  A.col(0) = b - a;
  A.col(1) = c - d;
  const Eigen::Vector2d su = A.colPivHouseholderQr().solve(c - a);
  if (!su.allFinite()) return 0.25 * (a + b + c + d);
  return a + su.x() * (b - a);
}

OmegaMeasurement measure_omega(const Features& current, const Features& goal,
                               const FovFeatureOptions& o) {
  OmegaMeasurement m;
  const std::vector<Match> matches =
      match_descriptors(current.descriptors, goal.descriptors, o.matching);
  m.matches = static_cast<int>(matches.size());
  if (m.matches < std::max(o.min_inliers, 8)) return m;
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<float> scores;
  for (const Match& mt : matches) {
    const auto& p = current.keypoints[static_cast<std::size_t>(mt.index1)].pt;
    const auto& q = goal.keypoints[static_cast<std::size_t>(mt.index2)].pt;
    x1.emplace_back(p.x, p.y);
    x2.emplace_back(q.x, q.y);
    scores.push_back(mt.distance);
  }
  const bool planar = o.omega_model == OmegaModel::kPlanar;
  const RobustResult r = planar ? estimate_planar_fundamental(o.K, x1, x2, o.robust, scores)
                                : estimate_fundamental(x1, x2, o.robust, scores);
  m.inliers = r.num_inliers;
  if (!r.ok || r.num_inliers < std::max(o.min_inliers, planar ? 3 : 8)) return m;
  if (planar) {
    // E = [t]x R_y(theta): turning the robot left rotates camera coordinates by +Omega about y.
    m.omega = planar_motion_from_fundamental(o.K, r.model).theta;
    return m;
  }
  std::vector<Eigen::Vector2d> in1, in2;
  for (std::size_t i = 0; i < x1.size(); ++i)
    if (r.inlier_mask[i]) {
      in1.push_back(x1[i]);
      in2.push_back(x2[i]);
    }
  const std::optional<RelativePose> pose = relative_pose_from_fundamental(o.K, r.model, in1, in2);
  if (!pose) return m;
  // The rotation about the optical y axis (the vertical) of R, as R_y(Omega) in the planar case.
  const Eigen::Matrix3d& R = pose->R;
  m.omega = std::atan2(R(0, 2) - R(2, 0), R(0, 0) + R(2, 2));
  return m;
}

FovFeaturePerception::FovFeaturePerception(FovFeatureOptions options, const cv::Mat& goal_image)
    : options_(std::move(options)), extractor_(options_.features) {
  const ColourTargetResult goal = detect_colour_target(goal_image, options_.target, buffers_);
  require(goal.found, "the colour square is not seen in the goal image ({})", goal.status);
  desired_ = colour_target_centre(goal);
  goal_features_ = extractor_.extract(goal_image);
  if (options_.source == FovFeatureSource::kSift) {
    // Of the keypoints within 3 px of the square's centre, the largest: the blob of the whole
    // square, which SIFT finds again from afar (smaller ones are texture at its centre).
    int nearest = -1;
    float size = 0.f;
    for (std::size_t i = 0; i < goal_features_.keypoints.size(); ++i) {
      const auto& kp = goal_features_.keypoints[i];
      if ((Eigen::Vector2d(kp.pt.x, kp.pt.y) - desired_).norm() < 3.0 && kp.size > size) {
        size = kp.size;
        nearest = static_cast<int>(i);
      }
    }
    require(nearest >= 0, "no SIFT keypoint within 3 px of the square's centre in the goal image");
    const auto& pt = goal_features_.keypoints[static_cast<std::size_t>(nearest)].pt;
    desired_ = Eigen::Vector2d(pt.x, pt.y);
    // SIFT gives a blob one keypoint per dominant orientation (a square has up to four): all of
    // them describe the feature.
    for (std::size_t i = 0; i < goal_features_.keypoints.size(); ++i) {
      const auto& kp = goal_features_.keypoints[i];
      if ((Eigen::Vector2d(kp.pt.x, kp.pt.y) - desired_).norm() < 1.0 &&
          std::abs(kp.size - size) < 0.1f * size)
        tracked_descriptor_.push_back(goal_features_.descriptors.row(static_cast<int>(i)));
    }
  }
}

std::optional<Eigen::Vector2d> FovFeaturePerception::track(const Features& current,
                                                           Observation& obs) {
  // The nearest descriptor (L2, over the feature's orientations) and the nearest elsewhere (a
  // keypoint more than 2 px from it: not one of its own orientations): Lowe's ratio, then the
  // jump gate, which widens by one gate per frame lost.
  const cv::Mat& d = current.descriptors;
  std::vector<double> distance(static_cast<std::size_t>(d.rows),
                               std::numeric_limits<double>::infinity());
  int index = -1;
  for (int i = 0; i < d.rows; ++i) {
    for (int j = 0; j < tracked_descriptor_.rows; ++j)
      distance[static_cast<std::size_t>(i)] =
          std::min(distance[static_cast<std::size_t>(i)],
                   cv::norm(tracked_descriptor_.row(j), d.row(i), cv::NORM_L2));
    if (index < 0 || distance[static_cast<std::size_t>(i)] < distance[static_cast<std::size_t>(index)])
      index = i;
  }
  if (index < 0) return std::nullopt;
  const double best = distance[static_cast<std::size_t>(index)];
  double second = std::numeric_limits<double>::infinity();
  const cv::Point2f at = current.keypoints[static_cast<std::size_t>(index)].pt;
  for (int i = 0; i < d.rows; ++i)
    if (cv::norm(current.keypoints[static_cast<std::size_t>(i)].pt - at) > 2.0)
      second = std::min(second, distance[static_cast<std::size_t>(i)]);
  if (index < 0) return std::nullopt;
  const auto& pt = current.keypoints[static_cast<std::size_t>(index)].pt;
  const Eigen::Vector2d p(pt.x, pt.y);
  const double ratio = std::isfinite(second) && second > 0 ? best / second : 0.0;
  const double jump = last_ ? (p - *last_).norm() : 0.0;
  obs.diagnostics.emplace_back("track_ratio", ratio);
  obs.diagnostics.emplace_back("track_jump_px", jump);
  recognised_ = false;
  if (ratio > options_.track_ratio) return std::nullopt;
  if (last_ && jump > options_.track_gate_px * (1 + frames_lost_)) return std::nullopt;
  recognised_ = true;
  return p;
}

std::optional<Eigen::Vector2d> FovFeaturePerception::flow(const cv::Mat& gray) {
  // Forward, then backward: kept when it comes back within 0.5 px. The window is wider than the
  // square (up to ~30 px near the goal), so it holds the square's edges, not its flat inside.
  const cv::Size win(41, 41);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<cv::Point2f> from{cv::Point2f(static_cast<float>(last_->x()),
                                            static_cast<float>(last_->y()))},
      to, back;
  std::vector<unsigned char> status, back_status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(last_gray_, gray, from, to, status, err, win, 3, crit);
  if (status.empty() || !status[0]) return std::nullopt;
  back = from;
  cv::calcOpticalFlowPyrLK(gray, last_gray_, to, back, back_status, err, win, 3, crit,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  if (back_status.empty() || !back_status[0] || cv::norm(back[0] - from[0]) > 0.5)
    return std::nullopt;
  if (to[0].x < 0 || to[0].y < 0 || to[0].x > gray.cols - 1 || to[0].y > gray.rows - 1)
    return std::nullopt;
  return Eigen::Vector2d(to[0].x, to[0].y);
}

Observation FovFeaturePerception::process(const camera::Frame& frame) {
  Observation obs;
  obs.stamp = frame.stamp;
  obs.frame_index = frame.index;
  const bool sift = options_.source == FovFeatureSource::kSift;
  std::optional<Features> current;  // SIFT of this frame, when needed (~50 ms)
  std::optional<Eigen::Vector2d> pixel;
  if (sift) {
    // SIFT recognition of the goal image's keypoint in every frame; where SIFT misses it,
    // pyramidal Lucas-Kanade from the last frame (the chapter's setup: SIFT recognition with
    // ERSP, features tracked by OpenCV's optical flow, section 1.3.5).
    current = extractor_.extract(frame.image);
    cv::Mat gray;
    if (frame.image.channels() == 3)
      cv::cvtColor(frame.image, gray, cv::COLOR_BGR2GRAY);
    else
      gray = frame.image;
    pixel = track(*current, obs);
    if (!pixel && last_ && frames_lost_ == 0 && !last_gray_.empty()) pixel = flow(gray);
    obs.diagnostics.emplace_back("track_by_flow", pixel && !recognised_ ? 1.0 : 0.0);
    frames_lost_ = pixel ? 0 : frames_lost_ + 1;
    last_gray_ = gray;
  } else {
    const ColourTargetResult t = detect_colour_target(frame.image, options_.target, buffers_);
    if (t.found) pixel = colour_target_centre(t);
    obs.status = t.status;
  }
  obs.diagnostics.emplace_back("target_found", pixel ? 1.0 : 0.0);
  if (!pixel) {
    if (sift) obs.status = "target lost: the SIFT feature is not matched";
    return obs;
  }
  last_ = pixel;
  // Omega from the first frames that give it, then every omega_every_frames frames (SIFT is the
  // costly part). A failed re-measurement keeps the last Omega (not fresh).
  FovFeatureObservation f;
  ++frames_since_omega_;
  const bool again = options_.omega_every_frames > 0 &&
                     frames_since_omega_ >= options_.omega_every_frames;
  if (!omega_.omega || again) {
    if (!current) current = extractor_.extract(frame.image);
    OmegaMeasurement m = measure_omega(*current, goal_features_, options_);
    if (m.omega || !omega_.omega) {
      omega_ = m;
      f.omega_fresh = m.omega.has_value();
    }
    frames_since_omega_ = 0;
  }
  f.pixel = *pixel;
  f.omega = omega_.omega;
  f.omega_inliers = omega_.inliers;
  obs.valid = true;
  obs.status = "ok";
  obs.points = {f.pixel};
  obs.diagnostics.emplace_back("feature_u", f.pixel.x());
  obs.diagnostics.emplace_back("feature_v", f.pixel.y());
  if (f.omega) obs.diagnostics.emplace_back("omega_rad", *f.omega);
  obs.diagnostics.emplace_back("omega_inliers", f.omega_inliers);
  obs.diagnostics.emplace_back("omega_fresh", f.omega_fresh ? 1.0 : 0.0);
  obs.payload = f;
  return obs;
}

}  // namespace visnav::vision
