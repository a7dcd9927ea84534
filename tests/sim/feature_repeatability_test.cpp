// Detector repeatability and matching score on rendered pairs with known geometry (depth and
// relative pose from the simulator), as in "A comparison of affine region detectors"
// (Mikolajczyk et al.) but with the point-transfer criterion: a keypoint of image 1 is repeated
// when its reprojection through the true depth and pose lands within 1.5 px of a keypoint of
// image 2, counted over the keypoints that are visible in both views. Lives in sim_tests because
// it needs the renderer (vision_tests link only the vision module).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "../vision/rendered_pair.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"

namespace visnav::vision {
namespace {

constexpr double kTolPx = 1.5;

struct View {
  Eigen::Isometry3d world_T_camera;
  cv::Mat bgr, depth;
};

View render_view(const sim::World& w, const camera::PinholeCamera& cam,
                 const Eigen::Isometry3d& T) {
  sim::Renderer r(cam);
  View v;
  v.world_T_camera = T;
  r.render(w, T, v.bgr, nullptr, &v.depth);
  return v;
}

// Transfers pixel p of view a into view b through a's depth; nullopt when there is no depth,
// it leaves b's image or is occluded in b (b's depth disagrees by more than 2 %).
std::optional<Eigen::Vector2d> transfer(const camera::Intrinsics& K, const View& a, const View& b,
                                        const cv::Point2f& p) {
  const int u = static_cast<int>(std::lround(p.x)), v = static_cast<int>(std::lround(p.y));
  if (u < 0 || v < 0 || u >= K.width || v >= K.height) return std::nullopt;
  const float z = a.depth.at<float>(v, u);
  if (!std::isfinite(z)) return std::nullopt;
  const Eigen::Vector3d pa(z * (p.x - K.cx) / K.fx, z * (p.y - K.cy) / K.fy, z);
  const Eigen::Vector3d pb = b.world_T_camera.inverse() * (a.world_T_camera * pa);
  if (pb.z() <= 0.1) return std::nullopt;
  const Eigen::Vector2d q(K.fx * pb.x() / pb.z() + K.cx, K.fy * pb.y() / pb.z() + K.cy);
  const int qu = static_cast<int>(std::lround(q.x())), qv = static_cast<int>(std::lround(q.y()));
  if (qu < 0 || qv < 0 || qu >= K.width || qv >= K.height) return std::nullopt;
  const float zb = b.depth.at<float>(qv, qu);
  if (!std::isfinite(zb) || std::abs(zb - pb.z()) > 0.02 * pb.z()) return std::nullopt;
  return q;
}

struct Score {
  int n1 = 0, n2 = 0;              // keypoints
  int common1 = 0, common2 = 0;    // of them visible in the other view
  int repeated = 0;                // common keypoints of 1 with a keypoint of 2 within kTolPx
  int matches = 0, correct = 0;    // mutual matches and the correct ones (transfer within kTolPx)
  double repeatability() const { return repeated / std::max(1.0, 1.0 * std::min(common1, common2)); }
  double matching_score() const { return correct / std::max(1.0, 1.0 * std::min(common1, common2)); }
  double precision() const { return correct / std::max(1.0, 1.0 * matches); }
};

Score evaluate(FeatureType type, const camera::Intrinsics& K, const View& a, const View& b) {
  FeatureOptions fo;
  fo.type = type;
  fo.max_features = 1000;
  // One extractor per image: extract() returns its reused buffers (a copy of Features would
  // share the descriptor matrix with the next call's output).
  FeatureExtractor ex1(fo), ex2(fo);
  const Features& f1 = ex1.extract(a.bgr);
  const Features& f2 = ex2.extract(b.bgr);
  Score s;
  s.n1 = static_cast<int>(f1.keypoints.size());
  s.n2 = static_cast<int>(f2.keypoints.size());
  std::vector<std::optional<Eigen::Vector2d>> t1(f1.keypoints.size());
  for (std::size_t i = 0; i < f1.keypoints.size(); ++i) {
    t1[i] = transfer(K, a, b, f1.keypoints[i].pt);
    if (!t1[i]) continue;
    ++s.common1;
    for (const auto& k2 : f2.keypoints)
      if (std::hypot(k2.pt.x - t1[i]->x(), k2.pt.y - t1[i]->y()) < kTolPx) {
        ++s.repeated;
        break;
      }
  }
  for (const auto& k2 : f2.keypoints) s.common2 += transfer(K, b, a, k2.pt).has_value();
  for (const Match& m : match_descriptors(f1.descriptors, f2.descriptors)) {
    ++s.matches;
    const auto& q = t1[m.index1];
    const cv::Point2f p2 = f2.keypoints[m.index2].pt;
    if (q && std::hypot(p2.x - q->x(), p2.y - q->y()) < kTolPx) ++s.correct;
  }
  return s;
}

TEST(FeatureRepeatability, RenderedViewpointChanges) {
  const sim::World world = test::textured_scene(false);
  const camera::PinholeCamera cam = test::test_camera();
  const camera::Intrinsics& K = cam.intrinsics();
  const Eigen::Isometry3d T0 = test::camera_pose({0, 0, 1}, 0);
  const View v0 = render_view(world, cam, T0);
  struct Change {
    const char* name;
    Eigen::Isometry3d T;
  };
  const Change changes[] = {
      {"0.5 m forward", test::camera_pose({0.5, 0, 1}, 0)},
      {"10 deg yaw", test::camera_pose({0, 0, 1}, 10 * M_PI / 180)},
      {"1 m sideways", test::camera_pose({0, 1.0, 1}, 0)},
  };
  std::printf("%-14s %-15s %5s %5s %6s %6s %6s %6s\n", "change", "detector", "n1", "n2", "rep",
              "mscore", "prec", "match");
  for (const Change& c : changes) {
    const View v1 = render_view(world, cam, c.T);
    for (FeatureType type : {FeatureType::kSift, FeatureType::kHarrisLaplace, FeatureType::kOrb}) {
      const Score s = evaluate(type, K, v0, v1);
      std::printf("%-14s %-15s %5d %5d %6.3f %6.3f %6.3f %6d\n", c.name, to_string(type), s.n1,
                  s.n2, s.repeatability(), s.matching_score(), s.precision(), s.matches);
      ASSERT_GT(s.common1, 100) << c.name << " " << to_string(type);
      // Lower bounds well below what is measured (docs/two-view.md), so they hold across
      // renderer and OpenCV versions, yet a broken detector or descriptor fails them.
      EXPECT_GT(s.repeatability(), 0.3) << c.name << " " << to_string(type);
      EXPECT_GT(s.matching_score(), 0.1) << c.name << " " << to_string(type);
      EXPECT_GT(s.precision(), 0.25) << c.name << " " << to_string(type);
    }
  }
}

}  // namespace
}  // namespace visnav::vision
