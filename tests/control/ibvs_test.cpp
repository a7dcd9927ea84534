// Tests of the set-point IBVS law of "Set-Point Control of a Mobile Robot with Real-Time Visual
// Servoing": analytic matrices against numeric differentiation, the adaptive gain, and closed
// loops on ideal projections of a square poster (no images) with a unicycle integrated on arcs.
#include "visnav/control/ibvs.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "visnav/control/adaptive_gain.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/numeric_diff.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::control {
namespace {

using geometry::deg2rad;
using geometry::make_isometry;
using geometry::Pose2;
using geometry::Twist2;

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// A mount off the rotation axis (forward, left and up) with pitch and a little yaw.
Eigen::Isometry3d off_axis_mount() {
  return make_isometry(
      geometry::rot_z(deg2rad(7.0)) * geometry::rot_y(deg2rad(12.0)) * geometry::body_R_optical(),
      {0.12, -0.05, 0.31});
}

TEST(PointInteractionMatrix, MatchesNumericDifferentiationOfTheProjection) {
  const Eigen::Vector3d P(0.3, -0.2, 1.7);
  // Camera moved by a small twist xi (camera frame): c_T_c' = (exp(w), v); P' = R^T (P - v).
  auto f = [&](const Eigen::VectorXd& xi) {
    const Eigen::Vector3d v = xi.head<3>(), w = xi.tail<3>();
    const Eigen::Matrix3d R = w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).matrix()
                                           : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d q = R.transpose() * (P - v);
    return Eigen::VectorXd(Eigen::Vector2d(q.x() / q.z(), q.y() / q.z()));
  };
  const Eigen::MatrixXd Jn = geometry::numeric_jacobian(f, Eigen::VectorXd::Zero(6));
  const auto L = point_interaction_matrix(P.x() / P.z(), P.y() / P.z(), P.z());
  EXPECT_LT((Jn - L).cwiseAbs().maxCoeff(), 1e-7) << "numeric\n" << Jn << "\nanalytic\n" << L;
  EXPECT_THROW(point_interaction_matrix(0.1, 0.1, 0.0), Error);
}

// Camera displacement c_T_c' when the robot drives the arc u = (v, omega) for 1 s.
Eigen::VectorXd camera_motion(const Eigen::Isometry3d& r_T_c, const Eigen::VectorXd& u) {
  const Pose2 moved = geometry::integrate_arc(Pose2{}, Twist2{u[0], u[1]}, 1.0);
  const Eigen::Isometry3d c_T_c2 = r_T_c.inverse() * geometry::to_isometry(moved) * r_T_c;
  Eigen::VectorXd out(6);
  out << c_T_c2.translation(), rotation_vector(c_T_c2.rotation());
  return out;
}

TEST(CameraTwistFromUnicycle, MatchesNumericDifferentiationOfTheCameraPose) {
  for (const Eigen::Isometry3d& mount :
       {off_axis_mount(), make_isometry(geometry::body_R_optical(), Eigen::Vector3d::Zero())}) {
    auto f = [&](const Eigen::VectorXd& u) { return camera_motion(mount, u); };
    const Eigen::MatrixXd Jn = geometry::numeric_jacobian(f, Eigen::VectorXd::Zero(2));
    const Eigen::Matrix<double, 6, 2> M = camera_twist_from_unicycle(mount);
    EXPECT_LT((Jn - M).cwiseAbs().maxCoeff(), 1e-7) << "numeric\n" << Jn << "\nanalytic\n" << M;
  }
  // Level forward camera at the base origin: v drives the optical z axis, omega (about base up)
  // turns about optical -y, and there is no induced translation.
  const auto M0 = camera_twist_from_unicycle(
      make_isometry(geometry::body_R_optical(), Eigen::Vector3d::Zero()));
  Eigen::Matrix<double, 6, 2> expected = Eigen::Matrix<double, 6, 2>::Zero();
  expected(2, 0) = 1.0;
  expected(4, 1) = -1.0;
  EXPECT_LT((M0 - expected).cwiseAbs().maxCoeff(), 1e-12);
}

// A square poster of side 0.2 m in the world, its corners TL, TR, BR, BL as the camera sees them.
struct Scene {
  Eigen::Isometry3d mount;
  camera::PinholeCamera cam{camera::Intrinsics{}};
  std::vector<Eigen::Vector3d> corners;  // world
  Pose2 goal;
};

// Goal robot pose (0, 0, 0); the poster 0.8 m along the optical axis, facing the camera, its
// edges along the camera's x and y axes at the goal.
Scene make_scene(const Eigen::Isometry3d& mount) {
  Scene sc;
  sc.mount = mount;
  const Eigen::Isometry3d w_T_c = geometry::to_isometry(sc.goal) * mount;
  const Eigen::Vector3d centre = w_T_c * Eigen::Vector3d(0, 0, 0.8);
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                   Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
    sc.corners.push_back(centre + w_T_c.rotation() * Eigen::Vector3d(0.1 * c.x(), 0.1 * c.y(), 0));
  }
  return sc;
}

vision::Observation observe(const Scene& sc, const Pose2& pose) {
  vision::Observation obs;
  obs.valid = true;
  obs.status = "ok";
  const Eigen::Isometry3d c_T_w = (geometry::to_isometry(pose) * sc.mount).inverse();
  for (const auto& Pw : sc.corners) {
    const Eigen::Vector3d Pc = c_T_w * Pw;
    const auto px = sc.cam.project_if_visible(Pc);
    if (!px || !sc.cam.in_image(*px)) {
      obs.valid = false;
      obs.status = "target lost";
      obs.points.clear();
      obs.depths.clear();
      return obs;
    }
    obs.points.push_back(*px);
    obs.depths.push_back(Pc.z());
  }
  return obs;
}

IbvsController::Options make_options(const Scene& sc) {
  IbvsController::Options o;
  o.camera = sc.cam;
  o.robot_T_camera = sc.mount;
  o.desired_pixels = observe(sc, sc.goal).points;
  o.desired_depth_m = 0.8;
  o.target_side_m = 0.2;
  o.depth = IbvsController::Depth::kMeasured;
  o.gain = AdaptiveGain::constant(0.8);
  o.stall_time_s = 0.0;  // these tests study where the law itself settles
  return o;
}

TEST(ReducedInteractionMatrix, MatchesNumericDerivativesOfTheProjectedPoints) {
  const Scene sc = make_scene(off_axis_mount());
  const Pose2 start{-1.2, 0.15, deg2rad(8.0)};
  const vision::Observation obs = observe(sc, start);
  ASSERT_TRUE(obs.valid);
  auto f = [&](const Eigen::VectorXd& u) {
    const vision::Observation o =
        observe(sc, geometry::integrate_arc(start, Twist2{u[0], u[1]}, 1.0));
    Eigen::VectorXd s(8);
    for (int i = 0; i < 4; ++i) s.segment<2>(2 * i) = sc.cam.pixel_to_normalized(o.points[i]);
    return s;
  };
  const Eigen::MatrixXd Jn = geometry::numeric_jacobian(f, Eigen::VectorXd::Zero(2));
  std::vector<Eigen::Vector2d> s;
  for (const auto& p : obs.points) s.push_back(sc.cam.pixel_to_normalized(p));
  const Eigen::MatrixXd N = reduced_interaction_matrix(s, obs.depths, sc.mount);
  ASSERT_EQ(N.rows(), 8);
  ASSERT_EQ(N.cols(), 2);
  EXPECT_LT((Jn - N).cwiseAbs().maxCoeff(), 1e-7) << "numeric\n" << Jn << "\nanalytic\n" << N;
  EXPECT_THROW(reduced_interaction_matrix(s, {1.0, 1.0}, sc.mount), Error);
}

TEST(DepthsFromApparentSize, ExactForAVerticalPosterSeenByALevelCamera) {
  const Scene sc = make_scene(make_isometry(geometry::body_R_optical(), {0.1, 0.0, 0.3}));
  for (const Pose2& pose : {Pose2{-1.0, 0.2, deg2rad(15.0)}, Pose2{-0.3, -0.1, deg2rad(-10.0)}}) {
    const vision::Observation obs = observe(sc, pose);
    ASSERT_TRUE(obs.valid);
    std::vector<Eigen::Vector2d> s;
    for (const auto& p : obs.points) s.push_back(sc.cam.pixel_to_normalized(p));
    const auto Z = depths_from_apparent_size(s, 0.2);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(Z[i], obs.depths[i], 1e-9);
  }
}

TEST(AdaptiveGain, ValuesAndValidation) {
  const AdaptiveGain g{4.0, 0.4, 30.0};
  g.validate();
  EXPECT_DOUBLE_EQ(g(0.0), 4.0);
  EXPECT_NEAR(g(1e3), 0.4, 1e-12);
  const double x = 0.05;
  EXPECT_NEAR(g(x), 3.6 * std::exp(-30.0 / 3.6 * x) + 0.4, 1e-12);
  const double h = 1e-6;
  EXPECT_NEAR((g(h) - g(0.0)) / h, -30.0, 1e-3);  // slope at zero is -l0'
  EXPECT_GT(g(0.01), g(0.02));                    // monotone decreasing
  const AdaptiveGain c = AdaptiveGain::constant(0.7);
  c.validate();
  EXPECT_DOUBLE_EQ(c(0.0), 0.7);
  EXPECT_DOUBLE_EQ(c(123.0), 0.7);
  EXPECT_THROW((AdaptiveGain{0.2, 0.4, 1.0}.validate()), Error);
  EXPECT_THROW((AdaptiveGain{4.0, 0.4, 0.0}.validate()), Error);
  EXPECT_THROW((AdaptiveGain{4.0, 0.0, 1.0}.validate()), Error);
  EXPECT_THROW((AdaptiveGain{NAN, 0.4, 1.0}.validate()), Error);
}

struct SimRun {
  Pose2 final_pose;
  double initial_px = 0, final_px = 0;
  double max_increase_px = 0;  // largest step-to-step increase of the RMS error
  bool converged = false, lost = false, stalled = false;
  double final_speed = 0;
  Eigen::Vector2d final_gradient = Eigen::Vector2d::Zero();  // N^T e at the end
  int steps = 0;
};

SimRun simulate(const Scene& sc, IbvsController& ctl, Pose2 pose, double dt = 0.05,
                int max_steps = 2000) {
  SimRun r;
  double prev = -1;
  for (int k = 0; k < max_steps; ++k) {
    const vision::Observation obs = observe(sc, pose);
    const ControlOutput out = ctl.step(obs, {}, k * dt);
    if (out.status == Status::kLost) {
      r.lost = true;
      break;
    }
    if (out.status == Status::kFailed) {
      r.stalled = true;
      break;
    }
    const double px = rms_pixel_error(obs.points, ctl.options().desired_pixels);
    if (k == 0) r.initial_px = px;
    if (prev >= 0) r.max_increase_px = std::max(r.max_increase_px, px - prev);
    prev = px;
    r.final_px = px;
    r.final_speed = std::hypot(out.twist.v, out.twist.omega);
    Eigen::VectorXd e(8);
    for (int i = 0; i < 4; ++i) {
      e.segment<2>(2 * i) = sc.cam.pixel_to_normalized(obs.points[i]) -
                            sc.cam.pixel_to_normalized(ctl.options().desired_pixels[i]);
    }
    r.final_gradient = ctl.last_interaction().transpose() * e;
    r.steps = k;
    if (out.status == Status::kConverged) {
      r.converged = true;
      break;
    }
    pose = geometry::integrate_arc(pose, out.twist, dt);
  }
  r.final_pose = pose;
  return r;
}

Eigen::Isometry3d forward_mount() {
  // Forward of the wheel axis, up, pitched down 5 deg: off the rotation axis, tilted.
  return make_isometry(geometry::rot_y(deg2rad(5.0)) * geometry::body_R_optical(), {0.1, 0.0, 0.3});
}

// Poster straight ahead, camera 2.5 m from it; target left / ahead / right of the optical axis.
class HeadingOffset : public ::testing::TestWithParam<double> {};

TEST_P(HeadingOffset, AlignThenServoReachesTheGoal) {
  const Scene sc = make_scene(forward_mount());
  IbvsController::Options o = make_options(sc);
  o.align_first_px = 1.0;
  IbvsController ctl(o);
  const SimRun r = simulate(sc, ctl, Pose2{-1.7, 0.0, deg2rad(GetParam())});
  ASSERT_FALSE(r.lost);
  EXPECT_TRUE(r.converged) << "final RMS " << r.final_px << " px";
  EXPECT_LT(r.final_px, 0.5);
  EXPECT_LT(geometry::position_distance(r.final_pose, sc.goal), 0.02);
  EXPECT_LT(geometry::rad2deg(geometry::heading_distance(r.final_pose, sc.goal)), 1.0);
  std::printf("align first %+.0f deg: %d steps, final (%.4f, %.4f, %.3f deg), rms %.3f px\n",
              GetParam(), r.steps, r.final_pose.x, r.final_pose.y,
              geometry::rad2deg(r.final_pose.theta), r.final_px);
}

TEST(IbvsClosedLoop, StallTestStopsAtTheNonGoalEquilibrium) {
  // From a lateral offset the law settles where N^T e = 0; with the stall test on, the
  // controller gives up there (Status::kFailed, phase "stalled") instead of running forever.
  const Scene sc = make_scene(off_axis_mount());
  IbvsController::Options o = make_options(sc);
  o.stall_time_s = 2.0;
  IbvsController ctl(o);
  const SimRun r = simulate(sc, ctl, Pose2{sc.goal.x - 1.5, sc.goal.y + 0.3, 0.0});
  EXPECT_TRUE(r.stalled);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.final_px, 0.5);
  EXPECT_LT(r.steps, 1999);
  // A reachable start is not mistaken for a stall.
  IbvsController ok(o);
  const SimRun g = simulate(sc, ok, Pose2{sc.goal.x - 1.5, sc.goal.y, 0.0});
  EXPECT_TRUE(g.converged);
  EXPECT_FALSE(g.stalled);
}

INSTANTIATE_TEST_SUITE_P(LeftAheadRight, HeadingOffset, ::testing::Values(20.0, 0.0, -20.0));

// Prediction for the paper's law (docs/ibvs-colour.md, "why 4 points and 2 inputs..."): the
// image error decays as exp(-lambda t) in bearing beta and inverse depth alike, so the robot
// drives forward while still turning and drifts around the poster. The polar angle of the robot
// about the poster grows by beta0 * (ln(Z0/Z*) / (1 - Z*/Z0) - 1) before the law settles at an
// equilibrium N^T e = 0 that is not the goal, facing the poster from that angle.
double predicted_drift(double beta0, double z0, double zstar) {
  const double k = 1.0 - zstar / z0;
  return beta0 * (std::log(z0 / zstar) / k - 1.0);
}

void expect_non_goal_equilibrium(const SimRun& r, double predicted_heading_deg) {
  ASSERT_FALSE(r.lost);  // no divergence: the poster stayed in view
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.final_px, 0.5);                // a residual the two inputs cannot remove
  EXPECT_LT(r.final_px, r.initial_px);       // ... though smaller than at the start
  EXPECT_LT(r.max_increase_px, 1e-6);        // |e| never grows (Lyapunov)
  EXPECT_LT(r.final_gradient.norm(), 1e-9);  // stopped where N^T e = 0
  EXPECT_LT(r.final_speed, 1e-6);
  EXPECT_NEAR(geometry::rad2deg(r.final_pose.theta), predicted_heading_deg,
              0.1 * std::abs(predicted_heading_deg));
}

// The paper's law (no align phase) from the same starts: only "ahead" reaches the goal.
TEST(IbvsClosedLoop, PaperLawFromHeadingOffsetDriftsAsPredicted) {
  const Scene sc = make_scene(forward_mount());
  for (double deg : {20.0, -20.0}) {
    IbvsController ctl(make_options(sc));
    const SimRun r = simulate(sc, ctl, Pose2{-1.7, 0.0, deg2rad(deg)});
    std::printf("paper law %+.0f deg: final (%.4f, %.4f, %.3f deg), rms %.3f px (start %.1f)\n",
                deg, r.final_pose.x, r.final_pose.y, geometry::rad2deg(r.final_pose.theta),
                r.final_px, r.initial_px);
    // Heading +beta0 puts the poster at bearing -beta0; the robot ends facing it from the side.
    expect_non_goal_equilibrium(r, -predicted_drift(deg, 2.5, 0.8));
  }
  IbvsController ctl(make_options(sc));
  const SimRun ahead = simulate(sc, ctl, Pose2{-1.7, 0.0, 0.0});
  EXPECT_TRUE(ahead.converged);
  EXPECT_LT(geometry::position_distance(ahead.final_pose, sc.goal), 0.02);
  EXPECT_LT(geometry::heading_distance(ahead.final_pose, sc.goal), deg2rad(1.0));
}

// Brockett: a lateral offset cannot be removed by a smooth time-invariant law. Start parallel to
// the poster axis, 0.3 m to the left: the poster is at bearing beta0 = polar angle phi0.
TEST(IbvsClosedLoop, LateralOffsetEndsAtThePredictedNonGoalEquilibrium) {
  const Scene sc = make_scene(forward_mount());
  const double phi0 = geometry::rad2deg(std::atan2(0.3, 2.5));
  {
    IbvsController ctl(make_options(sc));
    const SimRun r = simulate(sc, ctl, Pose2{-1.7, 0.3, 0.0});
    std::printf("lateral 0.3 m, paper law: final (%.4f, %.4f, %.3f deg), rms %.3f px\n",
                r.final_pose.x, r.final_pose.y, geometry::rad2deg(r.final_pose.theta), r.final_px);
    expect_non_goal_equilibrium(r, -(phi0 + predicted_drift(phi0, 2.5, 0.8)));
  }
  {
    // Aligning first removes the drift but not the offset: it ends near polar angle phi0.
    IbvsController::Options o = make_options(sc);
    o.align_first_px = 1.0;
    IbvsController ctl(o);
    const SimRun r = simulate(sc, ctl, Pose2{-1.7, 0.3, 0.0});
    std::printf("lateral 0.3 m, align first: final (%.4f, %.4f, %.3f deg), rms %.3f px\n",
                r.final_pose.x, r.final_pose.y, geometry::rad2deg(r.final_pose.theta), r.final_px);
    ASSERT_FALSE(r.lost);
    EXPECT_FALSE(r.converged);
    EXPECT_GT(r.final_px, 0.5);
    EXPECT_NEAR(geometry::rad2deg(r.final_pose.theta), -phi0, 0.15 * phi0);
  }
}

// The other interaction choices and depth sources on the reachable "align then servo" case.
TEST(IbvsClosedLoop, InteractionAndDepthVariantsReachTheGoal) {
  const Scene sc = make_scene(forward_mount());
  using I = IbvsController::Interaction;
  using D = IbvsController::Depth;
  for (const auto& [inter, depth] :
       {std::pair{I::kCurrent, D::kApparentSize}, std::pair{I::kCurrent, D::kDesired},
        std::pair{I::kMean, D::kMeasured}, std::pair{I::kDesired, D::kMeasured}}) {
    IbvsController::Options o = make_options(sc);
    o.align_first_px = 1.0;
    o.interaction = inter;
    o.depth = depth;
    o.gain = AdaptiveGain{1.5, 0.5, 10.0};
    IbvsController ctl(o);
    const SimRun r = simulate(sc, ctl, Pose2{-1.7, 0.0, deg2rad(15.0)});
    std::printf("interaction %d depth %d: %d steps, final (%.4f, %.4f, %.3f deg), rms %.3f px\n",
                static_cast<int>(inter), static_cast<int>(depth), r.steps, r.final_pose.x,
                r.final_pose.y, geometry::rad2deg(r.final_pose.theta), r.final_px);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(geometry::position_distance(r.final_pose, sc.goal), 0.02);
    EXPECT_LT(geometry::heading_distance(r.final_pose, sc.goal), deg2rad(1.0));
  }
}

TEST(IbvsController, LimitsScaleTheCommandUniformly) {
  const Scene sc = make_scene(forward_mount());
  IbvsController::Options o = make_options(sc);
  const vision::Observation obs = observe(sc, Pose2{-1.7, 0.1, deg2rad(5.0)});
  const Twist2 free = IbvsController(o).step(obs, {}, 0.0).twist;
  o.max_v = 0.1;
  o.max_omega = 0.05;
  const Twist2 lim = IbvsController(o).step(obs, {}, 0.0).twist;
  EXPECT_LE(std::abs(lim.v), 0.1 + 1e-12);
  EXPECT_LE(std::abs(lim.omega), 0.05 + 1e-12);
  EXPECT_NEAR(lim.v * free.omega - lim.omega * free.v, 0.0, 1e-12);  // same direction
  EXPECT_GT(lim.v * free.v, 0.0);
}

TEST(IbvsController, ConvergedAfterTheRequiredFramesAndOptionsValidated) {
  const Scene sc = make_scene(forward_mount());
  IbvsController::Options o = make_options(sc);
  o.convergence_frames = 3;
  IbvsController ctl(o);
  vision::Observation at_goal = observe(sc, sc.goal);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(ctl.step(at_goal, {}, k).status, Status::kRunning);
  const ControlOutput out = ctl.step(at_goal, {}, 2);
  EXPECT_EQ(out.status, Status::kConverged);
  EXPECT_EQ(out.twist.v, 0.0);
  EXPECT_EQ(out.twist.omega, 0.0);
  IbvsController::Options bad = make_options(sc);
  bad.desired_pixels.clear();
  EXPECT_THROW(IbvsController{bad}, Error);
  bad = make_options(sc);
  bad.depth = IbvsController::Depth::kApparentSize;
  bad.desired_pixels.pop_back();
  EXPECT_THROW(IbvsController{bad}, Error);
  bad = make_options(sc);
  bad.convergence_frames = 0;
  EXPECT_THROW(IbvsController{bad}, Error);
}

TEST(IbvsController, LostTargetGivesZeroCommand) {
  const Scene sc = make_scene(forward_mount());
  IbvsController ctl(make_options(sc));
  vision::Observation obs;
  obs.valid = false;
  obs.status = "target lost";
  const ControlOutput out = ctl.step(obs, {}, 0.0);
  EXPECT_EQ(out.status, Status::kLost);
  EXPECT_EQ(out.phase, "lost");
  EXPECT_EQ(out.twist.v, 0.0);
  EXPECT_EQ(out.twist.omega, 0.0);
}

}  // namespace
}  // namespace visnav::control
