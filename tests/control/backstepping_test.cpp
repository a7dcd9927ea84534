#include "visnav/control/backstepping.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <complex>

#include "visnav/geometry/numeric_diff.hpp"

namespace visnav::control {
namespace {

using geometry::Pose2;

TEST(Backstepping, LinearisedPolesAreTheDesignPolynomialsRoots) {
  for (const auto& [v, w, zeta, g] : std::vector<std::tuple<double, double, double, double>>{
           {0.3, 0.0, 0.7, 20.0}, {0.4, 0.5, 0.7, 20.0}, {0.2, -1.0, 1.0, 5.0}, {1.0, 0.2, 0.5, 50.0}}) {
    const BacksteppingGains gains{zeta, g, 0.0};
    const Eigen::Matrix3d a = linearised_tracking_dynamics(v, w, gains);
    const double aa = std::sqrt(w * w + g * v * v);
    // Roots of (s + 2 zeta a)(s^2 + 2 zeta a s + a^2).
    std::vector<std::complex<double>> expected{-2.0 * zeta * aa};
    const std::complex<double> disc = std::sqrt(std::complex<double>(zeta * zeta - 1.0));
    expected.push_back(aa * (-zeta + disc));
    expected.push_back(aa * (-zeta - disc));
    Eigen::EigenSolver<Eigen::Matrix3d> es(a);
    for (const std::complex<double>& e : expected) {
      double best = 1e9;
      for (int i = 0; i < 3; ++i) best = std::min(best, std::abs(es.eigenvalues()[i] - e));
      EXPECT_LT(best, 1e-6 * aa) << "v " << v << " w " << w;
    }
  }
}

TEST(Backstepping, LinearisationMatchesTheNonlinearErrorDynamics) {
  // e' of eq. (7) with (v, w) from eq. (8), as a function of e (the reference fixed).
  const double v_r = 0.35, w_r = 0.4;
  const BacksteppingGains gains{0.7, 20.0, 0.0};
  auto closed_loop = [&](const Eigen::VectorXd& e) {
    // A robot pose that has error e against the reference at the origin heading 0.3.
    const Pose2 ref{1.0, 2.0, 0.3};
    const double th = ref.theta - e[2];
    const Pose2 robot{ref.x - (std::cos(th) * e[0] - std::sin(th) * e[1]),
                      ref.y - (std::sin(th) * e[0] + std::cos(th) * e[1]), th};
    const Eigen::Vector3d check = tracking_error(robot, ref);
    EXPECT_LT((check - Eigen::Vector3d(e)).norm(), 1e-12);
    const BacksteppingCommand u = backstepping_command(robot, {ref, v_r, w_r, 0.0}, gains);
    Eigen::VectorXd de(3);
    de << e[1] * u.twist.omega - u.twist.v + v_r * std::cos(e[2]),
        -e[0] * u.twist.omega + v_r * std::sin(e[2]), w_r - u.twist.omega;
    return de;
  };
  const Eigen::MatrixXd numeric = geometry::numeric_jacobian(closed_loop, Eigen::VectorXd::Zero(3));
  EXPECT_LT((numeric - linearised_tracking_dynamics(v_r, w_r, gains)).norm(), 1e-6);
}

// Simulates the unicycle tracking a reference given as a function of time.
template <typename Ref>
Eigen::Vector3d track(Ref ref, Pose2 robot, double duration, double dt = 0.01) {
  for (double t = 0.0; t < duration; t += dt) {
    const BacksteppingCommand u = backstepping_command(robot, ref(t));
    robot = geometry::integrate_arc(robot, u.twist, dt);
  }
  return tracking_error(robot, ref(duration).pose);
}

TEST(Backstepping, ConvergesOnALineACircleAndASharpCorner) {
  const auto line = [](double t) {
    return planning::ReferenceState{{0.3 * t, 0.0, 0.0}, 0.3, 0.0, 0.3 * t};
  };
  Eigen::Vector3d e = track(line, {-0.2, 0.3, 0.4}, 20.0);
  EXPECT_LT(e.head<2>().norm(), 1e-3);
  EXPECT_LT(std::abs(e.z()), 1e-3);
  const auto circle = [](double t) {  // radius 1 m at 0.3 m/s
    const double a = 0.3 * t;
    return planning::ReferenceState{{std::sin(a), 1.0 - std::cos(a), a}, 0.3, 0.3, 0.3 * t};
  };
  e = track(circle, {0.0, -0.3, -0.5}, 25.0);
  EXPECT_LT(e.head<2>().norm(), 1e-3);
  EXPECT_LT(std::abs(e.z()), 1e-3);
  // A 90-degree corner (heading jumps) at t = 5 s; 10 s later the error is gone again.
  const auto corner = [](double t) {
    if (t < 5.0) return planning::ReferenceState{{0.3 * t, 0.0, 0.0}, 0.3, 0.0, 0.3 * t};
    return planning::ReferenceState{{1.5, 0.3 * (t - 5.0), M_PI / 2}, 0.3, 0.0, 0.3 * t};
  };
  e = track(corner, {0.0, 0.0, 0.0}, 15.0);
  EXPECT_LT(e.head<2>().norm(), 0.01);
  EXPECT_LT(std::abs(e.z()), 0.01);
}

TEST(Backstepping, AStoppedReferenceIsStillReached) {
  const planning::ReferenceState stop{{1.0, 0.0, 0.0}, 0.0, 0.0, 0.0};
  const Eigen::Vector3d e = track([&](double) { return stop; }, {0.7, 0.0, 0.0}, 20.0);
  EXPECT_LT(std::abs(e.x()), 1e-3);  // along the heading: k1 e_x with the floor on the gain
}

}  // namespace
}  // namespace visnav::control
