#include "visnav/geometry/pose2.hpp"

#include <gtest/gtest.h>

#include "visnav/geometry/se3.hpp"

using namespace visnav::geometry;

TEST(Pose2, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(0.1 - 2 * M_PI), 0.1, 1e-12);
}

TEST(Pose2, ComposeInverse) {
  const Pose2 a{1.0, -2.0, 0.7}, b{0.3, 0.4, -1.2};
  const Pose2 i = (a * b) * b.inverse();
  EXPECT_NEAR(i.x, a.x, 1e-12);
  EXPECT_NEAR(i.y, a.y, 1e-12);
  EXPECT_NEAR(i.theta, a.theta, 1e-12);
  const Eigen::Isometry3d T = to_isometry(a) * to_isometry(b);
  const Pose2 c = a * b;
  EXPECT_NEAR(T.translation().x(), c.x, 1e-12);
  EXPECT_NEAR(T.translation().y(), c.y, 1e-12);
}

TEST(Pose2, ArcIntegrationMatchesFineEuler) {
  const Pose2 s{0.5, 0.2, 0.3};
  for (const Twist2 tw : {Twist2{0.4, 0.0}, Twist2{0.4, 0.8}, Twist2{0.0, -1.0}, Twist2{-0.3, 1e-12}}) {
    Pose2 e = s;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
      e.x += tw.v * std::cos(e.theta) * (1.0 / n);
      e.y += tw.v * std::sin(e.theta) * (1.0 / n);
      e.theta += tw.omega * (1.0 / n);
    }
    const Pose2 a = integrate_arc(s, tw, 1.0);
    EXPECT_NEAR(a.x, e.x, 1e-5);
    EXPECT_NEAR(a.y, e.y, 1e-5);
    EXPECT_NEAR(a.theta, wrap_angle(e.theta), 1e-9);
  }
}

TEST(Se3, AdjointMapsTwists) {
  // A point fixed in frame b moves with velocity v_b + w_b x p_b; the same motion seen from a.
  const Eigen::Isometry3d a_T_b = make_isometry(rot_z(0.4) * rot_x(-0.3), {0.2, -0.1, 0.5});
  Vector6d xi_b;
  xi_b << 0.3, -0.2, 0.1, 0.05, 0.4, -0.3;
  const Vector6d xi_a = adjoint(a_T_b) * xi_b;
  const Eigen::Vector3d p_b(1.0, 2.0, -0.5);
  const Eigen::Vector3d vel_b = xi_b.head<3>() + xi_b.tail<3>().cross(p_b);
  const Eigen::Vector3d p_a = a_T_b * p_b;
  const Eigen::Vector3d vel_a = xi_a.head<3>() + xi_a.tail<3>().cross(p_a);
  EXPECT_LT((a_T_b.rotation() * vel_b - vel_a).norm(), 1e-12);
}

TEST(Se3, OpticalFrame) {
  const Eigen::Matrix3d R = body_R_optical();
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((R * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
}
