// The image laws of the FOV-optimal arcs against projected simulated motion: the feature's pixel
// is computed independently, through the camera mount and the pinhole model.
#include "visnav/control/fov_image_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/planning/fov_paths.hpp"
#include "visnav/robot/camera_mount.hpp"

namespace visnav::control {
namespace {

constexpr double kPi = std::numbers::pi;

struct Rig {
  camera::PinholeCamera camera{camera::Intrinsics{300.0, 280.0, 160.0, 120.0, 320, 240}};
  robot::CameraMount mount;  // on the rotation axis, 0.3 m up, looking along the heading
  Eigen::Vector3d feature{0.0, 0.0, 0.8};
  FovImageModel model() const { return {300.0, 280.0, feature.z() - mount.position.z()}; }
  // (X, Y) = pixel - principal point of the feature seen from pose (x, y, theta).
  Eigen::Vector2d image(double x, double y, double theta) const {
    Eigen::Isometry3d world_T_robot = Eigen::Isometry3d::Identity();
    world_T_robot.translate(Eigen::Vector3d(x, y, 0.0));
    world_T_robot.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d p = (world_T_robot * mount.robot_T_camera()).inverse() * feature;
    return camera.project(p) - Eigen::Vector2d(160.0, 120.0);
  }
};

TEST(FovImage, JacobianMatchesFiniteDifferencesOfTheProjection) {
  const Rig rig;
  for (const Eigen::Vector3d& pose :
       {Eigen::Vector3d(2.0, 0.3, kPi + 0.1), Eigen::Vector3d(-1.0, 1.5, -0.9),
        Eigen::Vector3d(0.5, -2.0, 1.2)}) {
    for (const auto& [v, w] : {std::pair{0.4, 0.0}, {0.0, 0.3}, {-0.2, 0.5}}) {
      const double dt = 1e-6;
      const Eigen::Vector2d a = rig.image(pose.x(), pose.y(), pose.z());
      const Eigen::Vector2d b =
          rig.image(pose.x() + v * dt * std::cos(pose.z()), pose.y() + v * dt * std::sin(pose.z()),
                    pose.z() + w * dt);
      const Eigen::Vector2d numeric = (b - a) / dt;
      const Eigen::Vector2d ours = fov_image_velocity(a, v, w, rig.model());
      EXPECT_NEAR(ours.x(), numeric.x(), 1e-3 * (1 + numeric.norm())) << pose.transpose();
      EXPECT_NEAR(ours.y(), numeric.y(), 1e-3 * (1 + numeric.norm())) << pose.transpose();
    }
  }
  // Control: the extracted (1.4) entry (1,1) with fx instead of fy is measurably wrong here.
  const Eigen::Vector2d a = rig.image(2.0, 0.3, kPi + 0.1);
  const FovImageModel swapped{300.0, 300.0, rig.model().feature_height_m};
  EXPECT_GT(std::abs(fov_image_velocity(a, 0.4, 0.0, swapped).x() -
                     fov_image_velocity(a, 0.4, 0.0, rig.model()).x()),
            1e-3);
}

TEST(FovImage, RotationFollowsTheConicAndTheAngleLaw) {
  const Rig rig;
  const double x0 = 1.5, y0 = -0.8, th0 = kPi - 0.3;  // feature ahead, off to one side
  const Eigen::Vector2d start = rig.image(x0, y0, th0);
  for (double dth = -0.25; dth <= 0.25; dth += 0.05) {
    const Eigen::Vector2d p = rig.image(x0, y0, th0 + dth);
    EXPECT_NEAR(rotation_image_y(start, p.x(), rig.model()), p.y(), 1e-9);
    EXPECT_NEAR(rotation_angle(start.x(), p.x(), rig.model()), dth, 1e-12);
  }
}

TEST(FovImage, TranslationSlidesOnALineThroughThePrincipalPoint) {
  const Rig rig;
  const double th = kPi - 0.35;
  const Eigen::Vector2d start = rig.image(2.0, 0.4, th);
  for (double s = -0.5; s <= 1.0; s += 0.1) {
    const Eigen::Vector2d p = rig.image(2.0 + s * std::cos(th), 0.4 + s * std::sin(th), th);
    EXPECT_NEAR(translation_image_y(start, p.x()), p.y(), 1e-9) << s;
  }
  EXPECT_TRUE(std::isnan(translation_image_y({0.0, 3.0}, 1.0)));
}

TEST(FovImage, SpiralKeepsXAndTurnsAtTheImageRate) {
  // A T1 and a T2 arc from the planner (SL-T1_P / SL-T2_P, region III / III'): along the spiral
  // the feature's X is constant (-+ fx tan(Delta)) and the heading turns at spiral_turn_rate.
  const Rig rig;
  planning::FovPathOptions o;
  o.half_fov_rad = 25 * kPi / 180;
  o.sample_step_m = 0.002;
  for (const double side : {1.0, -1.0}) {
    const planning::FovPath path = planning::shortest_fov_path({3.0, side * 1.3}, {1.0, 0.0}, o);
    ASSERT_EQ(path.arcs.size(), 2u) << path.word;
    ASSERT_NE(path.arcs[1].kind, planning::FovArcKind::kStraight);
    int checked = 0;
    for (std::size_t i = 1; i + 1 < path.samples.size(); ++i) {
      const Eigen::Vector3d& s = path.samples[i];
      const double rho = s.head<2>().norm();
      if (rho > path.arcs[1].from.norm() - 1e-3) continue;  // still on the straight line
      const Eigen::Vector2d p = rig.image(s.x(), s.y(), s.z());
      EXPECT_NEAR(p.x(), side * rig.model().fx * std::tan(o.half_fov_rad), 1e-6);
      const Eigen::Vector3d& n = path.samples[i + 1];
      const double ds = (n - s).head<2>().norm();
      const double dtheta = std::remainder(n.z() - s.z(), 2 * kPi);
      // Forward (v = +ds/dt) on this arc: omega / v = dtheta / ds.
      EXPECT_NEAR(dtheta / ds, spiral_turn_rate(p, rig.model()),
                  2e-3 * (1 + std::abs(dtheta / ds)));
      ++checked;
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(FovImage, OmegaFromTheFundamentalMatrixMatchesTheTruth) {
  const Rig rig;
  const Eigen::Matrix3d K = rig.camera.intrinsics().matrix();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-1.5, 1.5), height(0.0, 1.5);
  std::normal_distribution<double> noise(0.0, 0.3);
  // Scene points round the feature; the desired pose P and several current poses Q.
  std::vector<Eigen::Vector3d> scene;
  for (int i = 0; i < 60; ++i) scene.emplace_back(coord(rng) - 2.0, coord(rng), height(rng));
  const Eigen::Vector3d desired(1.5, 0.2, kPi - 0.05);
  for (const Eigen::Vector3d& current :
       {Eigen::Vector3d(3.0, 1.0, kPi - 0.5), Eigen::Vector3d(2.5, -1.2, kPi + 0.6),
        Eigen::Vector3d(1.0, 0.8, kPi - 0.2)}) {
    std::vector<Eigen::Vector2d> xc, xd;
    for (const Eigen::Vector3d& X : scene) {
      Rig r = rig;
      r.feature = X;
      const Eigen::Vector2d pc = r.image(current.x(), current.y(), current.z());
      const Eigen::Vector2d pd = r.image(desired.x(), desired.y(), desired.z());
      xc.push_back(pc + Eigen::Vector2d(160.0 + noise(rng), 120.0 + noise(rng)));
      xd.push_back(pd + Eigen::Vector2d(160.0 + noise(rng), 120.0 + noise(rng)));
    }
    const auto omega = fov_omega_from_matches(K, xc, xd);
    ASSERT_TRUE(omega.has_value());
    const double truth = std::remainder(desired.z() - current.z(), 2 * kPi);
    EXPECT_NEAR(*omega, truth, 0.01) << current.transpose();
  }
}

}  // namespace
}  // namespace visnav::control
