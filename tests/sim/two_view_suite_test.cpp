// Two-view geometry on rendered pairs with exact truth (poses from the simulator): forward,
// sideways, far with a 20 deg turn, strong rotation, few planes, near-planar and planar scenes.
// Our pipeline (SIFT, mutual matching, MAPSAC F, GRIC) against OpenCV's USAC_MAGSAC on the same
// matches; the table is printed (docs/two-view.md) and the model choice is asserted. Lives in
// sim_tests because it needs the renderer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>

#include "../vision/rendered_pair.hpp"
#include "../vision/matched_pair.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {
namespace {

struct PairCase {
  const char* name;
  int scene;  // 0: general (textured_scene), 1: planar, 2: two planes, 3: plane + small panel
  Eigen::Vector3d p1;
  double yaw1_deg;
  Eigen::Vector3d p2;
  double yaw2_deg;
  char expect;  // the model the data determine: 'F', 'H' or '?' (either)
};

// Textures are not repeated (a tiled texture gives consistent wrong matches one period apart,
// which both estimators then take for the motion).
sim::World scene(int kind) {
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

struct Outcome {
  double ours_px = NAN, magsac_px = NAN;  // epipole error in image 1
  int matches = 0, f_inliers = 0, parallax_points = 0;
  TwoViewModel model[3]{};  // by ModelSelection: GRIC on inliers, GRIC on all, parallax
};

double epipole_error(const Eigen::Matrix3d& F, const Eigen::Vector2d& truth) {
  const Epipoles e = compute_epipoles(F);
  if (!e.image1.pixel) return INFINITY;
  return (*e.image1.pixel - truth).norm();
}

Outcome run_case(const PairCase& c) {
  const auto cam = test::test_camera();
  const sim::World w = scene(c.scene);
  const Eigen::Isometry3d T1 = test::camera_pose(c.p1, c.yaw1_deg * M_PI / 180);
  const Eigen::Isometry3d T2 = test::camera_pose(c.p2, c.yaw2_deg * M_PI / 180);
  sim::RenderOptions ro;
  ro.supersample = 2;
  sim::Renderer r(cam, ro);
  cv::Mat img1, img2;
  r.render(w, T1, img1);
  r.render(w, T2, img2);
  const test::MatchedPair mp = test::match_pair(img1, img2, 0.9);
  const auto& [x1, x2, c1, c2, scores] = mp;
  Outcome o;
  o.matches = static_cast<int>(x1.size());
  const Eigen::Vector2d truth = test::true_epipole(cam.intrinsics(), T1, T2);
  TwoViewOptions tv;
  TwoViewResult ours;
  for (int k = 0; k < 3; ++k) {
    tv.selection = static_cast<ModelSelection>(k);
    ours = estimate_two_view(x1, x2, tv, scores);
    EXPECT_TRUE(ours.ok) << c.name << ": " << ours.status;
    if (!ours.ok) return o;
    o.model[k] = ours.model;
  }
  o.ours_px = epipole_error(ours.fundamental.model, truth);
  o.f_inliers = ours.fundamental.num_inliers;
  o.parallax_points = ours.parallax_points;
  cv::Mat mask;
  const cv::Mat F = cv::findFundamentalMat(c1, c2, cv::USAC_MAGSAC, 1.0, 0.999, 10000, mask);
  if (F.rows == 3 && F.cols == 3) {
    Eigen::Matrix3d Fe;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Fe(i, j) = F.at<double>(i, j);
    o.magsac_px = epipole_error(Fe, truth);
  }
  return o;
}

const char* name(TwoViewModel m) { return m == TwoViewModel::kHomography ? "H" : "F"; }

TEST(RenderedTwoViewSuite, EpipolesAgainstMagsacAndModelChoice) {
  // expect: 'F' general, 'H' planar, '?' near-planar (F holds, but the panel's 4 px of parallax
  // on a few dozen points barely determine it: not asserted).
  const std::vector<PairCase> cases{
      {"forward 1 m", 0, {0, 0, 1}, 0, {1.0, 0.0, 1}, 0, 'F'},
      {"sideways 0.8 m (+0.4 m forward)", 0, {0, 0, 1}, 0, {0.4, 0.8, 1}, 5, 'F'},
      {"far (11-15 m), 1 m, 20 deg turn", 0, {-8, 0, 1}, 0, {-7, 0.5, 1}, 20, 'F'},
      {"strong rotation 40 deg, 0.5 m", 0, {0, 0, 1}, -20, {0.5, 0.2, 1}, 20, 'F'},
      {"few planes (wall + one slanted)", 2, {0, 0, 1}, 0, {0.8, 0.3, 1}, 5, 'F'},
      {"near-planar (wall + 1 m panel 0.4 m off)", 3, {0, 0, 1}, 0, {0.8, 0.4, 1}, 5, '?'},
      {"planar wall, 0.8 m, 10 deg", 1, {0, 0, 1}, 0, {0.8, 0.5, 1}, 10, 'H'},
  };
  std::printf(
      "| pair | matches | ours MAPSAC | USAC_MAGSAC | parallax pts / F inliers | GRIC inliers | "
      "GRIC all | parallax | truth |\n|---|---|---|---|---|---|---|---|---|\n");
  int right[3] = {0, 0, 0};
  for (const auto& c : cases) {
    const Outcome o = run_case(c);
    for (int k = 0; k < 3; ++k) right[k] += *name(o.model[k]) == c.expect;
    std::printf("| %s | %d | %.2f px | %.2f px | %d / %d | %s | %s | %s | %c |\n", c.name,
                o.matches, o.ours_px, o.magsac_px, o.parallax_points, o.f_inliers,
                name(o.model[0]), name(o.model[1]), name(o.model[2]), c.expect);
    EXPECT_GE(o.matches, 100) << c.name;
    if (c.expect != '?') {
      // The parallax criterion (ModelSelection::kParallax) is right on every decided pair.
      EXPECT_EQ(*name(o.model[2]), c.expect) << c.name;
    }
    if (c.expect == 'F') {
      EXPECT_TRUE(std::isfinite(o.ours_px)) << c.name;
    }
  }
  std::printf("model right (of 6 decided): GRIC inliers %d, GRIC all %d, parallax %d\n", right[0],
              right[1], right[2]);
}

}  // namespace
}  // namespace visnav::vision
