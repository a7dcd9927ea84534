#include "visnav/vision/fundamental.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "two_view_scene.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {
namespace {

using testing::make_scene;
using testing::SceneSpec;

double max_sampson(const Eigen::Matrix3d& F, const std::vector<Eigen::Vector2d>& a,
                   const std::vector<Eigen::Vector2d>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::sqrt(sampson_error_sq(F, a[i], b[i])));
  return m;
}

double f_distance(Eigen::Matrix3d A, Eigen::Matrix3d B) {
  A /= A.norm();
  B /= B.norm();
  return std::min((A - B).norm(), (A + B).norm());
}

TEST(SolveCubic, ThreeAndOneRealRoots) {
  std::array<double, 3> r{};
  // (x - 1)(x - 2)(x + 3) = x^3 - 7x + 6
  ASSERT_EQ(solve_cubic(1, 0, -7, 6, r), 3);
  std::sort(r.begin(), r.end());
  EXPECT_NEAR(r[0], -3, 1e-12);
  EXPECT_NEAR(r[1], 1, 1e-12);
  EXPECT_NEAR(r[2], 2, 1e-12);
  // x^3 + x + 1: one real root near -0.6823
  ASSERT_EQ(solve_cubic(1, 0, 1, 1, r), 1);
  EXPECT_NEAR(r[0], -0.6823278038280193, 1e-12);
  // Degenerates to the quadratic 2x^2 - 8 = 0
  ASSERT_EQ(solve_cubic(0, 2, 0, -8, r), 2);
  EXPECT_NEAR(std::abs(r[0]), 2, 1e-12);
  EXPECT_EQ(solve_cubic(0, 0, 0, 0, r), 0);
}

TEST(SevenPoint, RecoversExactFFromSevenNoiseFreePoints) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SceneSpec spec;
    spec.num_points = 7;
    spec.noise_px = 0.0;
    spec.outlier_ratio = 0.0;
    spec.seed = seed;
    const auto sc = make_scene(spec);
    std::array<Eigen::Vector2d, 7> a, b;
    for (int i = 0; i < 7; ++i) a[i] = sc.x1[i], b[i] = sc.x2[i];
    std::array<Eigen::Matrix3d, 3> sols;
    const int n = seven_point_pixels(a, b, sols);
    ASSERT_GE(n, 1);
    double best = 1e9;
    for (int i = 0; i < n; ++i) {
      EXPECT_LT(max_sampson(sols[i], sc.x1, sc.x2), 1e-6);  // every root fits the 7 points
      EXPECT_LT(std::abs(sols[i].determinant()), 1e-9);
      best = std::min(best, f_distance(sols[i], sc.F));
    }
    EXPECT_LT(best, 1e-6) << "seed " << seed;  // and one of them is the true F
  }
}

TEST(EightPoint, RecoversExactFFromEightNoiseFreePoints) {
  SceneSpec spec;
  spec.num_points = 8;
  spec.noise_px = 0.0;
  spec.outlier_ratio = 0.0;
  const auto sc = make_scene(spec);
  const auto F = eight_point(sc.x1, sc.x2);
  ASSERT_TRUE(F.has_value());
  EXPECT_LT(f_distance(*F, sc.F), 1e-7);
  EXPECT_LT(std::abs(F->determinant()), 1e-12);
}

TEST(EightPoint, RejectsTooFewAndDegeneratePoints) {
  std::vector<Eigen::Vector2d> a(7, Eigen::Vector2d(1, 2)), b(7, Eigen::Vector2d(3, 4));
  EXPECT_FALSE(eight_point(a, b).has_value());
  a.resize(10), b.resize(10);
  for (int i = 0; i < 10; ++i) a[i] = {i, 2.0 * i}, b[i] = {i, 3.0 * i};  // collinear
  EXPECT_FALSE(eight_point(a, b).has_value());
}

TEST(SampsonRefine, ReducesErrorOnNoisyInliers) {
  SceneSpec spec;
  spec.num_points = 200;
  spec.noise_px = 1.0;
  spec.outlier_ratio = 0.0;
  const auto sc = make_scene(spec);
  const auto F0 = eight_point(sc.x1, sc.x2);
  ASSERT_TRUE(F0.has_value());
  const Eigen::Matrix3d F1 = refine_fundamental_sampson(*F0, sc.x1, sc.x2);
  auto ss = [&](const Eigen::Matrix3d& F) {
    double s = 0;
    for (std::size_t i = 0; i < sc.x1.size(); ++i) s += sampson_error_sq(F, sc.x1[i], sc.x2[i]);
    return s;
  };
  EXPECT_LE(ss(F1), ss(*F0));
  EXPECT_LT(std::abs(F1.determinant()), 1e-12);
  // The Sampson optimum is below the cost of the true F (which it fits the noise around).
  EXPECT_LE(ss(F1), ss(sc.F) * 1.0001);
}

TEST(PlanarMotion, ExactFromThreePointsAndDecomposes) {
  SceneSpec spec;
  spec.num_points = 3;
  spec.noise_px = 0.0;
  spec.outlier_ratio = 0.0;
  spec.R = geometry::rot_y(0.3);
  spec.t = Eigen::Vector3d(0.5, 0.0, -0.8);
  const auto sc = make_scene(spec);
  const Eigen::Matrix3d K = sc.camera.intrinsics().matrix();
  const auto F = planar_motion_fundamental(K, sc.x1, sc.x2);
  ASSERT_TRUE(F.has_value());
  EXPECT_LT(f_distance(*F, sc.F), 1e-8);
  const auto m = planar_motion_from_fundamental(K, *F);
  // theta and t are recovered up to the sign of E.
  const Eigen::Vector2d t_true = Eigen::Vector2d(0.5, -0.8).normalized();
  EXPECT_NEAR(std::abs(m.t_xz.dot(t_true)), 1.0, 1e-8);
  EXPECT_NEAR(std::cos(m.theta), std::cos(0.3), 1e-8);
}

}  // namespace
}  // namespace visnav::vision
