// The FOV-path feature: the image of a square's centre is its diagonals' intersection.
#include "visnav/vision/fov_feature.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace visnav::vision {
namespace {

TEST(FovFeature, CentreIsTheProjectionOfTheSquaresCentre) {
  // A 0.1 m square seen obliquely (turned 50 deg about the vertical), 1.2 m ahead.
  const Eigen::Matrix3d R(Eigen::AngleAxisd(0.87, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d centre(0.2, -0.15, 1.2);
  auto project = [](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(300 * p.x() / p.z() + 160, 300 * p.y() / p.z() + 120);
  };
  ColourTargetResult t;
  const double h = 0.05;
  const Eigen::Vector3d offsets[4] = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  for (int i = 0; i < 4; ++i) t.corners[i] = project(centre + R * offsets[i]);
  const Eigen::Vector2d truth = project(centre);
  EXPECT_LT((colour_target_centre(t) - truth).norm(), 1e-9);
  // Control: the corners' mean is biased by the perspective.
  const Eigen::Vector2d mean = 0.25 * (t.corners[0] + t.corners[1] + t.corners[2] + t.corners[3]);
  EXPECT_GT((mean - truth).norm(), 0.05);
}


// Omega from synthetic matched features: 80 scene points seen from the goal camera and a
// current camera turned by Omega about the vertical and moved in the ground plane, 0.3 px noise,
// each point with its own random descriptor in both views (so every match is right).
struct OmegaScene {
  Features current, goal;
  double omega = 0.0;
};

OmegaScene omega_scene(double omega, double pitch_rad, unsigned seed) {
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 300, 0, 160, 0, 300, 120, 0, 0, 1).finished();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-2.0, 2.0), up(-0.8, 0.8), depth(2.5, 6.0);
  std::normal_distribution<double> noise(0.0, 0.3), value(0.0, 1.0);
  // Camera coordinates: x right, y down, z forward. The current camera: X_c = R X_g + t, with R
  // a turn by Omega about y (and an optional pitch about x, which the planar model ignores).
  const Eigen::Matrix3d R = Eigen::Matrix3d(Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX())) *
                            Eigen::Matrix3d(Eigen::AngleAxisd(-omega, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d t(0.4, 0.0, 0.6);
  OmegaScene s;
  s.omega = omega;
  s.current.descriptors = cv::Mat(0, 128, CV_32F);
  s.goal.descriptors = cv::Mat(0, 128, CV_32F);
  for (int i = 0; i < 80; ++i) {
    const Eigen::Vector3d Xg(lateral(rng), up(rng), depth(rng));
    const Eigen::Vector3d Xc = R * Xg + t;
    if (Xc.z() < 0.5) continue;
    const Eigen::Vector3d pg = K * Xg, pc = K * Xc;
    s.goal.keypoints.emplace_back(static_cast<float>(pg.x() / pg.z() + noise(rng)),
                                  static_cast<float>(pg.y() / pg.z() + noise(rng)), 2.f);
    s.current.keypoints.emplace_back(static_cast<float>(pc.x() / pc.z() + noise(rng)),
                                     static_cast<float>(pc.y() / pc.z() + noise(rng)), 2.f);
    cv::Mat d(1, 128, CV_32F);
    for (int j = 0; j < 128; ++j) d.at<float>(0, j) = static_cast<float>(value(rng));
    s.goal.descriptors.push_back(d);
    s.current.descriptors.push_back(d);
  }
  return s;
}

FovFeatureOptions omega_options(OmegaModel model) {
  FovFeatureOptions o;
  o.K << 300, 0, 160, 0, 300, 120, 0, 0, 1;
  o.omega_model = model;
  o.matching.ratio = 0.9;
  return o;
}

TEST(FovFeature, GeneralFundamentalMatrixGivesOmega) {
  // The chapter's Omega (section 1.4.1: F from >= 8 points, here its rotation about the
  // vertical) against the truth, as the planar model gives it, for three turns.
  for (const double omega : {0.45, -0.65, 0.15}) {
    const OmegaScene s = omega_scene(omega, 0.0, 5);
    for (const OmegaModel model : {OmegaModel::kPlanar, OmegaModel::kGeneral}) {
      const OmegaMeasurement m = measure_omega(s.current, s.goal, omega_options(model));
      ASSERT_TRUE(m.omega.has_value()) << omega;
      EXPECT_NEAR(*m.omega, omega, 0.01) << omega << (model == OmegaModel::kGeneral ? " general" : " planar");
      EXPECT_GE(m.inliers, 60);
    }
  }
}

TEST(FovFeature, GeneralModelKeepsOmegaWhenTheCameraIsPitched) {
  // A camera pitched by 3 deg breaks the planar model's assumption; the general F does not
  // assume it. The planar Omega is then off by more than the general one (control).
  const OmegaScene s = omega_scene(0.4, 0.05, 9);
  const OmegaMeasurement general = measure_omega(s.current, s.goal, omega_options(OmegaModel::kGeneral));
  ASSERT_TRUE(general.omega.has_value());
  EXPECT_NEAR(*general.omega, 0.4, 0.01);
  const OmegaMeasurement planar = measure_omega(s.current, s.goal, omega_options(OmegaModel::kPlanar));
  if (planar.omega) {
    EXPECT_GT(std::abs(*planar.omega - 0.4), std::abs(*general.omega - 0.4));
  }
}

}  // namespace
}  // namespace visnav::vision
