// The per-arc Lyapunov laws of the FOV-path IBVS: V decreases along the true motion, and the
// controller drives the planned words to the goal on projected (not rendered) features.
#include "visnav/control/fov_ibvs.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "visnav/geometry/pose2.hpp"
#include "visnav/vision/fov_feature.hpp"

namespace visnav::control {
namespace {

constexpr double kPi = std::numbers::pi;
const FovImageModel kModel{300.0, 280.0, 0.25};
const Eigen::Vector2d kFeature(3.0, 0.0);

Eigen::Vector2d image_of(const Eigen::Vector3d& pose) {
  return fov_feature_image(pose, kFeature, kModel);
}

void integrate(Eigen::Vector3d& pose, const geometry::Twist2& u, double dt) {
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    pose.x() += u.v * std::cos(pose.z()) * dt / n;
    pose.y() += u.v * std::sin(pose.z()) * dt / n;
    pose.z() += u.omega * dt / n;
  }
}

TEST(FovIbvsLaw, RotationLyapunovDecreasesAlongTheMotion) {
  FovIbvsGains g;
  for (const double x_target : {-80.0, 0.0, 95.0}) {
    Eigen::Vector3d pose(1.0, 0.4, -0.35);  // feature on the left
    double v_prev = INFINITY;
    for (int k = 0; k < 1000; ++k) {
      const Eigen::Vector2d p = image_of(pose);
      const double V = 0.5 * (p.x() - x_target) * (p.x() - x_target);
      EXPECT_LE(V, v_prev + 1e-12) << "step " << k;
      v_prev = V;
      const geometry::Twist2 u =
          scale_into_limits(fov_rotation_law(p.x(), x_target, g, kModel), 0.3, 0.5);
      EXPECT_EQ(u.v, 0.0);
      integrate(pose, u, 0.01);
    }
    EXPECT_LT(v_prev, 1e-6) << x_target;
    // The position never moved, so the feature slid on the conic of (1.9).
    EXPECT_NEAR(pose.x(), 1.0, 1e-12);
  }
}

TEST(FovIbvsLaw, ImageLyapunovDecreasesAndTheFeatureMovesStraight) {
  FovIbvsGains g;
  // A translation target on the line through the principal point, and a spiral target on the
  // same column: the motion stays on the line / column, the Lyapunov function decreases.
  const Eigen::Vector3d start(1.0, 0.3, std::atan2(-0.3, 2.0) - 0.1);
  const Eigen::Vector2d p0 = image_of(start);
  for (const Eigen::Vector2d& target :
       {Eigen::Vector2d(1.6 * p0), Eigen::Vector2d(p0.x(), 1.5 * p0.y())}) {
    Eigen::Vector3d pose = start;
    double v_prev = INFINITY, off_path = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector2d p = image_of(pose);
      const double V = 0.5 * (p - target).squaredNorm();
      EXPECT_LE(V, v_prev + 1e-9) << "step " << k;
      v_prev = V;
      // Distance from the straight image segment p0 -> target.
      const Eigen::Vector2d d = (target - p0).normalized();
      off_path = std::max(off_path, std::abs(d.x() * (p - p0).y() - d.y() * (p - p0).x()));
      const geometry::Twist2 u = scale_into_limits(fov_image_law(p, target, g, kModel), 0.3, 0.5);
      // dV/dt from the (independent) image Jacobian is negative.
      const Eigen::Vector2d pdot = fov_image_velocity(p, u.v, u.omega, kModel);
      if (V > 1e-8) {
        EXPECT_LT((p - target).dot(pdot), 0.0);
      }
      integrate(pose, u, 0.005);
    }
    EXPECT_LT(v_prev, 1e-4);
    EXPECT_LT(off_path, 0.05) << target.transpose();
  }
  // Control: a law that ignores omega (v alone) leaves the spiral's column.
  Eigen::Vector3d pose = start;
  const Eigen::Vector2d column_target(p0.x(), 1.5 * p0.y());
  for (int k = 0; k < 200; ++k) {
    geometry::Twist2 u = fov_image_law(image_of(pose), column_target, g, kModel);
    u.omega = 0.0;
    integrate(pose, scale_into_limits(u, 0.3, 0.5), 0.005);
  }
  EXPECT_GT(std::abs(image_of(pose).x() - p0.x()), 1.0);
}

struct Loop {
  Eigen::Vector3d start;
  double goal_heading;
  const char* word;
};

class FovIbvsClosedLoop : public ::testing::TestWithParam<Loop> {};

TEST_P(FovIbvsClosedLoop, ReachesTheGoalAlongThePlannedImagePath) {
  const Loop& c = GetParam();
  const Eigen::Vector2d goal(2.0, 0.0);
  const Eigen::Vector2d pp(160.0, 120.0);
  FovIbvsOptions o;
  o.model = kModel;
  o.principal_point = pp;
  o.plan_half_fov_rad = 22.0 * kPi / 180.0;
  o.desired_pixel = image_of({goal.x(), goal.y(), c.goal_heading}) + pp;
  FovIbvsController ctl(o);
  Eigen::Vector3d pose = c.start;
  const double omega = geometry::wrap_angle(c.goal_heading - c.start.z());
  double max_bearing = 0.0, max_off = 0.0;
  Status status = Status::kRunning;
  double t = 0.0;
  for (int k = 0; k < 2000 && status == Status::kRunning; ++k, t += 0.05) {
    vision::Observation obs;
    obs.valid = true;
    vision::FovFeatureObservation f;
    f.pixel = image_of(pose) + pp;
    f.omega = omega;
    obs.payload = f;
    const ControlOutput out = ctl.step(obs, {}, t);
    status = out.status;
    integrate(pose, out.twist, 0.05);
    const Eigen::Vector2d d = kFeature - pose.head<2>();
    max_bearing =
        std::max(max_bearing, std::abs(geometry::wrap_angle(std::atan2(d.y(), d.x()) - pose.z())));
    if (ctl.plan().ok) {
      double near = INFINITY;
      for (const auto& q : ctl.plan().planned_image)
        near = std::min(near, (q - (f.pixel - pp)).norm());
      max_off = std::max(max_off, near);
    }
  }
  ASSERT_EQ(status, Status::kConverged) << to_string(ctl.phase());
  EXPECT_EQ(ctl.plan().path.word, c.word);
  EXPECT_LT((pose.head<2>() - goal).norm(), 0.02);
  EXPECT_LT(std::abs(geometry::wrap_angle(pose.z() - c.goal_heading)), 0.01);
  EXPECT_LT(max_bearing, 22.5 * kPi / 180.0);
  // The executed image path stays within a few pixels of the planned one.
  EXPECT_LT(max_off, 3.0);
  // The plan in the start frame: the goal at the true relative pose.
  const Eigen::Rotation2Dd R0(-c.start.z());
  const Eigen::Vector2d g_rel = R0 * (goal - c.start.head<2>());
  EXPECT_LT((Eigen::Vector2d(ctl.plan().goal.x, ctl.plan().goal.y) - g_rel).norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Words, FovIbvsClosedLoop,
                         ::testing::Values(Loop{{0.8, -0.25, -0.096}, 0.087, "SL"},
                                           Loop{{0.8, -0.6, 0.05}, -0.05, "SL-T1_P"}));

TEST(FovIbvs, FailsWithoutOmegaAndWaitsWhileTheFeatureIsLost) {
  FovIbvsOptions o;
  o.model = kModel;
  o.desired_pixel = {170, 40};
  o.principal_point = {160, 120};
  FovIbvsController ctl(o);
  vision::Observation lost;
  EXPECT_EQ(ctl.step(lost, {}, 0.0).status, Status::kLost);
  vision::Observation obs;
  obs.valid = true;
  obs.payload = vision::FovFeatureObservation{{150, 80}, std::nullopt, 0};
  EXPECT_EQ(ctl.step(obs, {}, 0.1).status, Status::kRunning);
  const ControlOutput out = ctl.step(obs, {}, 3.2);
  EXPECT_EQ(out.status, Status::kFailed);
  EXPECT_EQ(out.phase, "failed: no Omega from F");
  EXPECT_EQ(out.twist.v, 0.0);
  // A feature seen below the horizon (Y > 0 with w > 0) cannot be reconstructed: failed, no throw.
  FovIbvsController below(o);
  obs.payload = vision::FovFeatureObservation{{150, 160}, 0.1, 30};
  const ControlOutput b = below.step(obs, {}, 0.0);
  EXPECT_EQ(b.status, Status::kFailed);
  EXPECT_EQ(b.phase, "failed: no image plan");
}

}  // namespace
}  // namespace visnav::control
