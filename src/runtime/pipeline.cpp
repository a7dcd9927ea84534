#include "visnav/runtime/pipeline.hpp"

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/runtime/system.hpp"

namespace visnav::runtime {

std::unique_ptr<Pipeline> make_pipeline(const Scenario& scenario) {
  return find_system(scenario.system, scenario.source).simulate(scenario);
}

SimulatedPlatform::SimulatedPlatform(const Scenario& s, Rng rng)
    : robot_T_camera_(s.camera.mount.robot_T_camera()),
      robot_(std::make_unique<sim::SimulatedRobot>(s.drive, s.start, s.odometry, rng)),
      faults_(s.faults),
      // Its own stream, from the seed: faults do not change the other random draws of a run.
      fault_rng_(static_cast<std::uint64_t>(s.run.seed) ^ 0xFA017FA017ull),
      // The outlier matches' own stream too: drawing them leaves the camera's and robot's faults.
      outliers_(vision::make_match_outliers(s.faults.outlier_match_fraction,
                                            static_cast<std::uint64_t>(s.run.seed) ^
                                                0x0071E55Eull)) {}

SimulatedPipeline::SimulatedPipeline(Scenario scenario)
    : scenario_(std::move(scenario)),
      world_(build_world(scenario_.world)),
      camera_(scenario_.camera.intrinsics, scenario_.camera.distortion),
      rng_(static_cast<std::uint64_t>(scenario_.run.seed)),
      platform_(scenario_, rng_.split()) {}

Eigen::Isometry3d SimulatedPlatform::world_T_camera(const geometry::Pose2& robot_pose) const {
  return geometry::to_isometry(robot_pose) * robot_T_camera_;
}

Loop SimulatedPlatform::loop(camera::CameraSource* camera, vision::Perception* perception,
                             control::Controller* controller, robot::SafetyFilter* safety) {
  Loop loop;
  loop.camera = camera;
  loop.robot = robot_.get();
  if (faults_.camera.any()) {
    faulty_camera_ =
        std::make_unique<sim::FaultyCamera>(*camera, faults_.camera, fault_rng_.split());
    loop.camera = faulty_camera_.get();
  }
  if (faults_.robot.any()) {
    faulty_robot_ = std::make_unique<sim::FaultyRobot>(*robot_, faults_.robot, fault_rng_.split());
    loop.robot = faulty_robot_.get();
  }
  loop.perception = perception;
  loop.controller = controller;
  loop.safety = safety;
  loop.advance = [this](double dt) {
    robot_->step(dt);
    time_ += dt;
  };
  loop.ground_truth = [this] { return robot_->true_pose(); };
  return loop;
}

double last_finite(const std::vector<double>& values) {
  for (auto it = values.rbegin(); it != values.rend(); ++it)
    if (std::isfinite(*it)) return *it;
  return std::numeric_limits<double>::quiet_NaN();
}

SuccessCheck converged(const RunResult& run) {
  return holds("converged", run.status == control::Status::kConverged);
}

std::vector<SuccessCheck> servo_checks(const Scenario& scenario, const RunResult& run,
                                       const geometry::Pose2& final_pose,
                                       const geometry::Pose2& goal) {
  return {converged(run),
          at_most("position_error_m", geometry::position_distance(final_pose, goal),
                  scenario.success.position_m),
          at_most("heading_error_deg",
                  geometry::rad2deg(geometry::heading_distance(final_pose, goal)),
                  scenario.success.heading_deg)};
}

nlohmann::json common_metrics(const Scenario& scenario, const RunResult& run, const RunLog& log,
                              const geometry::Pose2& final_pose, const geometry::Pose2& goal,
                              double final_feature_px, const std::vector<SuccessCheck>& checks) {
  double max_v = 0, max_w = 0;
  for (const auto& c : log.commanded) {
    max_v = std::max(max_v, std::abs(c.v));
    max_w = std::max(max_w, std::abs(c.omega));
  }
  auto pose_json = [](const geometry::Pose2& p) {
    return nlohmann::json{{"x", p.x}, {"y", p.y}, {"theta_deg", geometry::rad2deg(p.theta)}};
  };
  nlohmann::json m;
  m["scenario"] = scenario.name;
  m["system"] = scenario.system;
  m["seed"] = scenario.run.seed;
  judge_success(m, checks);
  m["status"] = run.interrupted ? "interrupted"
                : run.timed_out ? "timed_out"
                                : control::to_string(run.status);
  m["reason"] = run.reason;
  m["steps"] = run.steps;
  m["sim_time_s"] = run.time;
  m["final"] = {
      {"position_error_m", geometry::position_distance(final_pose, goal)},
      {"heading_error_deg", geometry::rad2deg(geometry::heading_distance(final_pose, goal))},
      {"feature_error_px", std::isfinite(final_feature_px) ? nlohmann::json(final_feature_px)
                                                           : nlohmann::json(nullptr)},
      {"pose", pose_json(final_pose)}};
  m["start"] = pose_json(scenario.start);
  m["goal"] = pose_json(goal);
  m["path_length_m"] = path_length(log);
  m["max_abs_v"] = max_v;
  m["max_abs_omega"] = max_w;
  m["timing"] = timing_json(log);
  return m;
}

}  // namespace visnav::runtime
