#pragma once
// Rendered two-view pairs with exact truth (poses from the simulator): forward, sideways, far
// with a 20 deg turn, strong rotation, few planes, near-planar and planar scenes. Each pair is
// rendered, matched (SIFT 1500, mutual, ratio 0.8) and evaluated: our estimate_two_view (MAPSAC F,
// model selection) against OpenCV's USAC_MAGSAC on the same matches. No assertions here: used by
// tests/sim/two_view_suite_test.cpp and `visnav bench` (section two_view_pairs). Needs the
// renderer (sim module).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>
#include <vector>

#include "../vision/match_quality.hpp"
#include "../vision/rendered_pair.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::test {

struct PairCase {
  const char* name;
  int scene;  // 0: general, 1: planar, 2: two planes, 3: plane + small panel
  Eigen::Vector3d p1;
  double yaw1_deg;
  Eigen::Vector3d p2;
  double yaw2_deg;
  /// The model the data determine: 'F', 'H' or '?' (near-planar: F holds, but the panel's 4 px
  /// of parallax on a few dozen points barely determine it). Only 'F' pairs have an epipole the
  /// data determine.
  char expect;
};

inline const std::vector<PairCase>& rendered_pair_cases() {
  static const std::vector<PairCase> cases{
      {"forward 1 m", 0, {0, 0, 1}, 0, {1.0, 0.0, 1}, 0, 'F'},
      {"sideways 0.8 m (+0.4 m forward)", 0, {0, 0, 1}, 0, {0.4, 0.8, 1}, 5, 'F'},
      {"far (11-15 m), 1 m, 20 deg turn", 0, {-8, 0, 1}, 0, {-7, 0.5, 1}, 20, 'F'},
      {"strong rotation 40 deg, 0.5 m", 0, {0, 0, 1}, -20, {0.5, 0.2, 1}, 20, 'F'},
      {"few planes (wall + one slanted)", 2, {0, 0, 1}, 0, {0.8, 0.3, 1}, 5, 'F'},
      {"near-planar (wall + 1 m panel 0.4 m off)", 3, {0, 0, 1}, 0, {0.8, 0.4, 1}, 5, '?'},
      {"planar wall, 0.8 m, 10 deg", 1, {0, 0, 1}, 0, {0.8, 0.5, 1}, 10, 'H'},
  };
  return cases;
}

// Textures are not repeated (a tiled texture gives consistent wrong matches one period apart,
// which both estimators then take for the motion).
inline sim::World rendered_pair_scene(int kind) {
  sim::World w;
  std::uint64_t seed = 21;
  const auto tex = [&] { return w.add_texture(sim::make_feature_texture(seed++, 1024)); };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), back = -Eigen::Vector3d::UnitX();
  if (kind == 1) {  // one wall filling the view
    w.add_plane({4.0, 0.0, 1.0}, back, up, 8.0, 6.0, tex());
    return w;
  }
  w.add_plane({7.0, 0.0, 1.0}, back, up, 12.0, 8.0, tex());
  if (kind == 0) {  // panels at different depths and slants (true 3-D structure)
    w.add_plane({4.0, 1.2, 1.2}, Eigen::Vector3d(-1, -0.4, 0).normalized(), up, 1.8, 1.8, tex());
    w.add_plane({3.2, -1.0, 0.8}, Eigen::Vector3d(-1, 0.5, 0).normalized(), up, 1.6, 1.6, tex());
    w.add_plane({5.0, -0.2, 2.0}, Eigen::Vector3d(-1, 0, -0.3).normalized(), up, 2.0, 1.2, tex());
    w.add_plane({3.0, 0.3, 0.2}, Eigen::Vector3d(-1, 0, 0.6).normalized(), up, 1.4, 1.0, tex());
  } else if (kind == 2) {  // a second, slanted plane in front of the wall
    w.add_plane({3.5, -0.8, 1.0}, Eigen::Vector3d(-1, 0.6, 0).normalized(), up, 2.5, 2.5, tex());
  } else {  // a small panel 0.4 m in front of the wall
    w.add_plane({6.6, 0.5, 1.3}, back, up, 1.0, 1.0, tex());
  }
  return w;
}

/// Each scene kind built once per run (building the textures takes longer than rendering).
class RenderedPairScenes {
 public:
  const sim::World& get(int kind) {
    auto it = worlds_.find(kind);
    if (it == worlds_.end()) it = worlds_.emplace(kind, rendered_pair_scene(kind)).first;
    return it->second;
  }

 private:
  std::map<int, sim::World> worlds_;
};

struct PairOutcome {
  bool ok = false;
  std::string status;                     ///< estimate_two_view's status when it failed
  double ours_px = NAN, magsac_px = NAN;  // epipole error in image 1 (+inf: at infinity)
  int matches = 0, f_inliers = 0, parallax_points = 0;
  /// By ModelSelection (GRIC on inliers = the default, GRIC on all, parallax); only [0] is
  /// filled unless all selections are requested.
  vision::TwoViewModel model[3]{};
};

/// Distance of F's image-1 epipole to the truth (pixels); +inf when F's epipole is at infinity.
inline double epipole_error_in_image1(const Eigen::Matrix3d& F, const Eigen::Vector2d& truth) {
  const vision::Epipoles e = vision::compute_epipoles(F);
  if (!e.image1.pixel) return INFINITY;
  return (*e.image1.pixel - truth).norm();
}

/// Distance (pixels) from x2 to x1 carried into image 2 through the true depth of image 1
/// (`depth1`: optical z per pixel, +inf off the scene). Each of the four pixels around x1 gives a
/// depth; the smallest distance counts, so that a point on a depth edge is judged by the surface
/// it lies on. +inf when none of them has a depth.
inline double depth_transfer_error(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                                   const cv::Mat& depth1, const camera::Intrinsics& K,
                                   const Eigen::Isometry3d& cam2_T_cam1) {
  double best = INFINITY;
  const int u0 = static_cast<int>(std::floor(x1.x())), v0 = static_cast<int>(std::floor(x1.y()));
  for (int v = v0; v <= v0 + 1; ++v)
    for (int u = u0; u <= u0 + 1; ++u) {
      if (u < 0 || v < 0 || u >= depth1.cols || v >= depth1.rows) continue;
      const double z = depth1.at<float>(v, u);
      if (!std::isfinite(z)) continue;
      const Eigen::Vector3d X1(z * (x1.x() - K.cx) / K.fx, z * (x1.y() - K.cy) / K.fy, z);
      const Eigen::Vector3d X2 = cam2_T_cam1 * X1;
      if (!(X2.z() > 0)) continue;
      const Eigen::Vector2d p(K.fx * X2.x() / X2.z() + K.cx, K.fy * X2.y() / X2.z() + K.cy);
      best = std::min(best, (p - x2).norm());
    }
  return best;
}

/// A rendered pair's match counted correct: within this distance of the true depth's transfer.
inline constexpr double kRenderedCorrectPx = 2.0;

/// Renders the pair, matches it and evaluates both estimators. `all_selections` also runs the
/// non-default model selections (model[1], model[2]). `vs_opencv`, when given, receives our
/// matches and OpenCV's (SIFT defaults + cross-check) of the same images scored against the
/// true depth, and USAC_MAGSAC's epipole error on each (median over input orders).
inline PairOutcome run_rendered_pair(const PairCase& c, RenderedPairScenes& scenes,
                                     bool all_selections = true,
                                     MatchComparison* vs_opencv = nullptr) {
  const auto cam = test_camera();
  const sim::World& w = scenes.get(c.scene);
  const Eigen::Isometry3d T1 = camera_pose(c.p1, c.yaw1_deg * M_PI / 180);
  const Eigen::Isometry3d T2 = camera_pose(c.p2, c.yaw2_deg * M_PI / 180);
  sim::RenderOptions ro;
  ro.supersample = 2;
  sim::Renderer r(cam, ro);
  cv::Mat img1, img2, depth1;
  r.render(w, T1, img1, nullptr, vs_opencv ? &depth1 : nullptr);
  r.render(w, T2, img2);
  // Ratio 0.8 (as in epipolar-homing's configuration), not 0.9: 0.9 let through mismatches that
  // cost USAC_MAGSAC 3.7x in epipole error on the strong-rotation pair (docs/two-view.md "Our
  // matches against OpenCV SIFT + cross-check").
  const MatchedPair mp = match_pair(img1, img2, 0.8);
  PairOutcome o;
  o.matches = static_cast<int>(mp.x1.size());
  const Eigen::Vector2d truth = true_epipole(cam.intrinsics(), T1, T2);
  if (vs_opencv) {
    const Eigen::Isometry3d cam2_T_cam1 = T2.inverse() * T1;
    const auto error = [&](const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
      return depth_transfer_error(x1, x2, depth1, cam.intrinsics(), cam2_T_cam1);
    };
    const MatchedPair ref = opencv_sift_crosscheck(img1, img2);
    vs_opencv->ours = score_matches(mp, error, kRenderedCorrectPx);
    vs_opencv->opencv = score_matches(ref, error, kRenderedCorrectPx);
    const auto epipole_error = [&](const Eigen::Matrix3d& F) {
      return epipole_error_in_image1(F, truth);
    };
    vs_opencv->ours.magsac_epipole_px = median_magsac_error(mp, epipole_error);
    vs_opencv->opencv.magsac_epipole_px = median_magsac_error(ref, epipole_error);
  }
  vision::TwoViewOptions tv;
  vision::TwoViewResult ours;
  // The default selection (k = 0) last, so `ours` is its result.
  for (int k = all_selections ? 2 : 0; k >= 0; --k) {
    tv.selection = static_cast<vision::ModelSelection>(k);
    ours = vision::estimate_two_view(mp.x1, mp.x2, tv, mp.scores);
    if (!ours.ok) {
      o.status = ours.status;
      return o;
    }
    o.model[k] = ours.model;
  }
  o.ok = true;
  o.ours_px = epipole_error_in_image1(ours.fundamental.model, truth);
  o.f_inliers = ours.fundamental.num_inliers;
  o.parallax_points = ours.parallax_points;
  if (const auto F = magsac_fundamental(mp)) o.magsac_px = epipole_error_in_image1(*F, truth);
  return o;
}

}  // namespace visnav::test
