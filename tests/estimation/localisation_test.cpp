// Localisation of the PBVS system ("from PBVS Towards IBVS", section 1.3.1): least squares (1.5)
// exact on noise-free data, the EKF's Jacobians against central differences, its consistency
// (NEES within the chi-square bounds over Monte-Carlo runs) and the Mahalanobis gate against a
// wrong match, each beside a control case that shows the test can fail.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/estimation/feature_ekf.hpp"
#include "visnav/estimation/goal_frame_localisation.hpp"
#include "visnav/estimation/known_height.hpp"
#include "visnav/geometry/numeric_diff.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::estimation {
namespace {

using geometry::Pose2;

camera::PinholeCamera test_camera() {
  return camera::PinholeCamera({250, 250, 159.5, 119.5, 320, 240});
}

Eigen::Isometry3d test_mount() {
  return geometry::make_isometry(geometry::body_R_optical(), {0.05, 0.0, 0.4});
}

// Four features ahead of the goal, two below and two above the camera (0.4 m) (heights give depth).
std::vector<GroundFeature> test_features() {
  return {{{2.0, 0.6}, 0.05}, {{2.4, 0.2}, 0.75}, {{2.2, -0.3}, 0.1}, {{2.0, -0.6}, 0.7}};
}

std::vector<std::optional<Eigen::Vector2d>> observe(const Pose2& pose,
                                                    const std::vector<GroundFeature>& features,
                                                    double sigma, Rng& rng) {
  const camera::PinholeCamera cam = test_camera();
  std::vector<std::optional<Eigen::Vector2d>> px;
  for (const auto& f : features) {
    auto p = feature_pixel(cam, test_mount(), pose, f);
    if (p && cam.in_image(*p)) {
      *p += Eigen::Vector2d(rng.normal(0, sigma), rng.normal(0, sigma));
      px.push_back(p);
    } else {
      px.push_back(std::nullopt);
    }
  }
  return px;
}

// Least squares (1.5) on the pixels through the known heights.
LeastSquaresPose localise(const std::vector<std::optional<Eigen::Vector2d>>& px,
                          const std::vector<GroundFeature>& features) {
  std::vector<Eigen::Vector2d> goal, seen;
  for (std::size_t i = 0; i < px.size(); ++i) {
    if (!px[i]) continue;
    const auto p = point_at_known_height(test_camera(), test_mount(), *px[i], features[i].height_m);
    if (!p) continue;
    goal.push_back(features[i].position);
    seen.push_back(p->head<2>());
  }
  return localise_least_squares(goal, seen);
}

TEST(LeastSquaresLocalisation, IsExactOnNoiseFreePixels) {
  Rng rng(3);
  for (int k = 0; k < 20; ++k) {
    const Pose2 truth{rng.uniform(-3.0, -1.0), rng.uniform(-0.8, 0.8), rng.uniform(-0.3, 0.3)};
    const auto px = observe(truth, test_features(), 0.0, rng);
    const LeastSquaresPose ls = localise(px, test_features());
    EXPECT_NEAR(ls.pose.x, truth.x, 1e-9);
    EXPECT_NEAR(ls.pose.y, truth.y, 1e-9);
    EXPECT_NEAR(ls.pose.theta, truth.theta, 1e-9);
    EXPECT_LT(ls.rms_m, 1e-9);
  }
}

TEST(LeastSquaresLocalisation, PixelNoiseGivesCentimetresAndAResidual) {
  Rng rng(4);
  const Pose2 truth{-1.5, 0.3, 0.1};
  const LeastSquaresPose ls = localise(observe(truth, test_features(), 0.5, rng), test_features());
  // Depth comes from a 0.35 m height step (23 px here): 0.5 px moves it by centimetres, and the
  // depths of features 1.2 m apart set the heading, so the lever arm shows in y.
  EXPECT_GT(ls.rms_m, 1e-4);  // control: noise is visible in the residual
  EXPECT_NEAR(ls.pose.x, truth.x, 0.15);
  EXPECT_NEAR(ls.pose.y, truth.y, 0.3);
  EXPECT_NEAR(ls.pose.theta, truth.theta, 0.1);
}

TEST(LeastSquaresLocalisation, RejectsTooFewOrCoincidentFeatures) {
  EXPECT_THROW(localise_least_squares({{1, 0}}, {{1, 0}}), Error);
  EXPECT_THROW(localise_least_squares({{1, 0}, {1, 0}, {1, 0}}, {{1, 0}, {1, 0}, {1, 0}}), Error);
  EXPECT_THROW(localise_least_squares({{1, 0}, {2, 0}}, {{1, 0}}), Error);
}

TEST(PointAtKnownHeight, NeedsARayThatReachesTheHeight) {
  const camera::PinholeCamera cam = test_camera();
  // The principal point's ray is horizontal: it never reaches another height.
  EXPECT_FALSE(point_at_known_height(cam, test_mount(), {159.5, 119.5}, 0.5));
  // Below the principal point the ray descends: it meets a lower height, not a higher one.
  EXPECT_TRUE(point_at_known_height(cam, test_mount(), {159.5, 160.0}, 0.1));
  EXPECT_FALSE(point_at_known_height(cam, test_mount(), {159.5, 160.0}, 0.5));
}

TEST(FeatureEkfJacobians, MatchCentralDifferences) {
  const GroundFeature f{{2.1, 0.4}, 0.45};
  const Pose2 pose{-1.3, 0.2, 0.15};
  Eigen::Matrix<double, 2, 3> Jp;
  Eigen::Matrix2d Jf;
  ASSERT_TRUE(feature_pixel(test_camera(), test_mount(), pose, f, &Jp, &Jf));
  auto of_pose = [&](const Eigen::VectorXd& s) {
    return Eigen::VectorXd(*feature_pixel(test_camera(), test_mount(), {s[0], s[1], s[2]}, f));
  };
  auto of_feature = [&](const Eigen::VectorXd& q) {
    return Eigen::VectorXd(
        *feature_pixel(test_camera(), test_mount(), pose, {{q[0], q[1]}, f.height_m}));
  };
  EXPECT_LT((Jp - geometry::numeric_jacobian(of_pose, Eigen::Vector3d(-1.3, 0.2, 0.15))).norm(),
            1e-5 * Jp.norm());
  EXPECT_LT((Jf - geometry::numeric_jacobian(of_feature, Eigen::Vector2d(2.1, 0.4))).norm(),
            1e-5 * Jf.norm());

  Eigen::Matrix3d A;
  Eigen::Matrix<double, 3, 2> B;
  const double axle = 0.3;
  unicycle_motion(pose, 0.05, 0.02, axle, &A, &B);
  auto motion_pose = [&](const Eigen::VectorXd& s) {
    const Pose2 p = unicycle_motion({s[0], s[1], s[2]}, 0.05, 0.02, axle);
    return Eigen::VectorXd(Eigen::Vector3d(p.x, p.y, p.theta));
  };
  auto motion_wheels = [&](const Eigen::VectorXd& w) {
    const Pose2 p = unicycle_motion(pose, w[0], w[1], axle);
    return Eigen::VectorXd(Eigen::Vector3d(p.x, p.y, p.theta));
  };
  EXPECT_LT((A - geometry::numeric_jacobian(motion_pose, Eigen::Vector3d(-1.3, 0.2, 0.15))).norm(),
            1e-7);
  EXPECT_LT((B - geometry::numeric_jacobian(motion_wheels, Eigen::Vector2d(0.05, 0.02))).norm(),
            1e-7);
}

TEST(WheelArcs, RecoverTheWheelsOfAnArc) {
  const double axle = 0.26;
  const Pose2 from{1.0, -0.5, 0.7};
  const Pose2 to = geometry::integrate_arc(from, {0.3, -0.8}, 0.1);
  const Eigen::Vector2d arcs = wheel_arcs(from, to, axle);
  EXPECT_NEAR(arcs[0], (0.3 - 0.8 * axle / 2) * 0.1, 1e-12);
  EXPECT_NEAR(arcs[1], (0.3 + 0.8 * axle / 2) * 0.1, 1e-12);
  const Eigen::Vector2d back = wheel_arcs(to, from, axle);
  EXPECT_NEAR(back[0], -arcs[0], 1e-12);
}

FeatureEkfOptions test_options() {
  FeatureEkfOptions o;
  o.camera = test_camera();
  o.robot_T_camera = test_mount();
  o.axle_length_m = 0.3;
  // The colour detector's sub-pixel accuracy. At 1 px the depth from a 0.35 m height step at
  // 4-5 m (15-20 px) is too nonlinear for an EKF: NEES then sits near 12 (docs/pbvs-fov.md).
  o.pixel_sigma = 0.5;
  return o;
}

// A run as the filter models it: truth driven by the wheels plus Q, wheel arcs measured with
// fractional noise, pixels with `true_pixel_sigma`; the features' initial estimates drawn from
// their prior, refined by the goal image; the pose from least squares on the first frame.
std::vector<double> simulate_nees(const FeatureEkfOptions& o, double true_pixel_sigma, Rng& rng) {
  const auto truth_features = test_features();
  std::vector<GroundFeature> initial = truth_features;
  for (auto& f : initial)
    f.position +=
        Eigen::Vector2d(rng.normal(0, o.sigma_feature0_m), rng.normal(0, o.sigma_feature0_m));
  FeatureEkf ekf(o, {}, initial);
  ekf.update_from_goal(observe({}, truth_features, true_pixel_sigma, rng));
  for (std::size_t i = 0; i < initial.size(); ++i) initial[i] = ekf.feature(i);
  Pose2 truth{-2.5, 0.4, -0.05};
  const auto first = observe(truth, truth_features, true_pixel_sigma, rng);
  ekf.reset_pose(localise(first, initial).pose);
  ekf.update(first);
  std::vector<double> nees;
  for (int k = 0; k < 80; ++k) {
    const double v = 0.2, w = 0.08 * std::sin(0.05 * k);
    const double right = (v + w * o.axle_length_m / 2) * 0.1;
    const double left = (v - w * o.axle_length_m / 2) * 0.1;
    truth = unicycle_motion(truth, right, left, o.axle_length_m);
    truth.x += rng.normal(0, o.q_xy_m);
    truth.y += rng.normal(0, o.q_xy_m);
    truth.theta += rng.normal(0, o.q_theta_rad);
    const double sg =
        o.wheel_sigma_fraction * std::max(std::abs(right), std::abs(left)) + o.wheel_sigma_floor_m;
    ekf.predict(right + rng.normal(0, sg), left + rng.normal(0, sg));
    ekf.update(observe(truth, truth_features, true_pixel_sigma, rng));
    nees.push_back(pose_nees(ekf.pose(), ekf.pose_covariance(), truth));
  }
  return nees;
}

// Wilson-Hilferty: the quantile at standard normal z of chi-square with k degrees of freedom.
double chi2_quantile(double z, double k) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// Fraction of time steps whose NEES averaged over `runs` lies in the 95 % chi-square interval
// of the mean of `runs` 3-dof NEES values.
double fraction_within_bounds(double true_pixel_sigma, int runs, double* mean_nees) {
  Rng rng(11);
  const FeatureEkfOptions o = test_options();
  std::vector<double> sum(80, 0.0);
  for (int r = 0; r < runs; ++r) {
    const std::vector<double> nees = simulate_nees(o, true_pixel_sigma, rng);
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += nees[k];
  }
  const double lo = chi2_quantile(-1.96, 3.0 * runs) / runs;
  const double hi = chi2_quantile(1.96, 3.0 * runs) / runs;
  int within = 0;
  double total = 0;
  for (double s : sum) {
    within += (s / runs >= lo && s / runs <= hi);
    total += s / runs;
  }
  *mean_nees = total / static_cast<double>(sum.size());
  return within / static_cast<double>(sum.size());
}

TEST(FeatureEkf, NeesStaysWithinTheChiSquareBounds) {
  double mean = 0;
  const double fraction = fraction_within_bounds(test_options().pixel_sigma, 40, &mean);
  EXPECT_GE(fraction, 0.8) << "mean NEES " << mean;
  EXPECT_NEAR(mean, 3.0, 0.6);
  // Control: pixels three times noisier than the filter assumes make it overconfident.
  double bad_mean = 0;
  const double bad = fraction_within_bounds(3.0 * test_options().pixel_sigma, 40, &bad_mean);
  EXPECT_LT(bad, 0.3) << "mean NEES " << bad_mean;
  EXPECT_GT(bad_mean, 6.0);
  std::cout << "mean NEES " << mean << ", " << fraction << " of steps within bounds; control "
            << bad_mean << ", " << bad << "\n";
}

// The run of simulate_nees without noise, every pixel's v shifted by `v_bias_px` (a calibrated
// cy off by that much): the final position error, and the filter's estimate of the offset.
double biased_run_error(const FeatureEkfOptions& o, double v_bias_px, double* offset) {
  Rng rng(3);
  const auto features = test_features();
  auto seen = [&](const Pose2& pose) {
    auto px = observe(pose, features, 0.0, rng);
    for (auto& p : px)
      if (p) p->y() += v_bias_px;
    return px;
  };
  FeatureEkf ekf(o, {}, features);
  ekf.update_from_goal(seen({}));
  Pose2 truth{-2.5, 0.4, -0.05};
  ekf.reset_pose(localise(seen(truth), features).pose);
  for (int k = 0; k < 80; ++k) {
    const double v = 0.2, w = 0.08 * std::sin(0.05 * k);
    const double right = (v + w * o.axle_length_m / 2) * 0.1;
    const double left = (v - w * o.axle_length_m / 2) * 0.1;
    truth = unicycle_motion(truth, right, left, o.axle_length_m);
    ekf.predict(right, left);
    ekf.update(seen(truth));
  }
  *offset = ekf.state()[ekf.state().size() - 1];
  return std::hypot(ekf.pose().x - truth.x, ekf.pose().y - truth.y);
}

TEST(FeatureEkf, EstimatesACommonVerticalOffset) {
  double offset = 0;
  const double error = biased_run_error(test_options(), 0.5, &offset);
  EXPECT_NEAR(offset, 0.5, 0.1);
  EXPECT_LT(error, 0.01);
  // Control: the offset pinned at zero (the filter before it had the state) is pulled aside.
  FeatureEkfOptions pinned = test_options();
  pinned.sigma_v_offset0_px = 1e-6;
  double pinned_offset = 0;
  const double pinned_error = biased_run_error(pinned, 0.5, &pinned_offset);
  EXPECT_NEAR(pinned_offset, 0.0, 1e-3);
  EXPECT_GT(pinned_error, 3.0 * error);
  std::cout << "v bias 0.5 px: offset " << offset << " px, error " << error << " m; pinned "
            << pinned_error << " m\n";
}

TEST(FeatureEkf, GatesOneWrongMatch) {
  for (const bool gate : {true, false}) {
    FeatureEkfOptions o = test_options();
    if (!gate) o.gate_chi2 = 1e12;
    Rng rng(5);
    const auto features = test_features();
    Pose2 truth{-2.5, 0.2, 0.0};
    FeatureEkf ekf(o, localise(observe(truth, features, 1.0, rng), features).pose, features);
    for (int k = 0; k < 30; ++k) ekf.update(observe(truth, features, 1.0, rng));
    const Pose2 before = ekf.pose();
    auto px = observe(truth, features, 1.0, rng);
    ASSERT_TRUE(px[1] && px[3]);
    px[1] = px[3];  // feature 1 matched to feature 3's blob
    const EkfUpdate u = ekf.update(px);
    const double moved = std::hypot(ekf.pose().x - before.x, ekf.pose().y - before.y);
    if (gate) {
      EXPECT_EQ(u.gated, 1);
      EXPECT_FALSE(u.accepted[1]);
      EXPECT_EQ(u.used, 3);
      EXPECT_LT(moved, 0.01);
    } else {
      EXPECT_EQ(u.gated, 0);  // control: ungated, the wrong match pulls the pose
      EXPECT_GT(moved, 0.03);
    }
  }
}

TEST(FeatureEkf, RejectsBadInput) {
  FeatureEkfOptions o = test_options();
  EXPECT_THROW(FeatureEkf(o, {}, {}), Error);
  o.pixel_sigma = 0;
  EXPECT_THROW(FeatureEkf(o, {}, test_features()), Error);
  FeatureEkf ekf(test_options(), {}, test_features());
  EXPECT_THROW(ekf.update({std::nullopt}), Error);
  EXPECT_THROW(ekf.predict(NAN, 0.0), Error);
}

TEST(GoalFrameLocalisation, LocalisesInTheGoalFrameAndReportsInTheWorld) {
  const auto features = test_features();
  std::vector<double> heights;
  for (const auto& f : features) heights.push_back(f.height_m);
  Rng rng(5);
  const Pose2 world_T_goal{1.0, 2.0, 0.3};
  GoalFrameLocalisation loc(test_options(), world_T_goal, heights, observe({}, features, 0.0, rng),
                            "test");
  // No frame yet with two features: invalid, nothing logged.
  EXPECT_FALSE(loc.estimate({}, {}, {}, 0.0).valid);
  EXPECT_FALSE(loc.localised());
  // Noise-free pixels from 2.5 m behind the goal: least squares on them is exact.
  const Pose2 truth_goal{-2.5, 0.3, -0.05};
  const Pose2 truth_world = world_T_goal * truth_goal;
  const Estimate e = loc.estimate(observe(truth_goal, features, 0.0, rng), {}, truth_world, 0.1);
  ASSERT_TRUE(e.valid);
  EXPECT_TRUE(loc.localised());
  EXPECT_NEAR(e.pose.x, truth_world.x, 1e-3);
  EXPECT_NEAR(e.pose.y, truth_world.y, 1e-3);
  EXPECT_NEAR(geometry::wrap_angle(e.pose.theta - truth_world.theta), 0.0, 1e-3);
  ASSERT_EQ(e.landmarks.size(), features.size());
  const Eigen::Vector2d first = world_T_goal * features[0].position;
  EXPECT_NEAR((e.landmarks[0] - first).norm(), 0.0, 0.05);
  ASSERT_EQ(loc.log().size(), 1u);
  EXPECT_NEAR(loc.log()[0].truth.x, truth_goal.x, 1e-12);  // logged in the goal frame
  EXPECT_EQ(loc.metrics()["updates"], 1);
}

TEST(GoalFrameLocalisation, RejectsAGoalImageThatMissesAFeature) {
  const auto features = test_features();
  std::vector<double> heights;
  for (const auto& f : features) heights.push_back(f.height_m);
  Rng rng(5);
  auto goal = observe({}, features, 0.0, rng);
  goal[1].reset();
  EXPECT_THROW(GoalFrameLocalisation(test_options(), {}, heights, goal, "test"), Error);
  goal.pop_back();
  EXPECT_THROW(GoalFrameLocalisation(test_options(), {}, heights, goal, "test"), Error);
}

}  // namespace
}  // namespace visnav::estimation
