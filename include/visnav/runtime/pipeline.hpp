#pragma once
// A pipeline assembles one system (IBVS colour, epipolar homing, ...) from a scenario for
// simulation: it owns the world, the simulated devices, perception, controller and safety
// filter, and hands the loop to `run_loop`. Reports are generic; a pipeline adds its own plots.
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/io/report.hpp"
#include "visnav/runtime/run_log.hpp"
#include "visnav/runtime/runner.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/success.hpp"
#include "visnav/sim/faults.hpp"
#include "visnav/sim/simulated_robot.hpp"
#include "visnav/sim/world.hpp"
#include "visnav/vision/outliers.hpp"

namespace visnav::runtime {

class Pipeline {
 public:
  virtual ~Pipeline() = default;
  virtual Loop loop() = 0;
  virtual const camera::PinholeCamera& camera_model() const = 0;
  /// Desired image points drawn on the camera view (may be empty).
  virtual const std::vector<Eigen::Vector2d>& desired_pixels() const = 0;
  /// The image taken at the goal (teach by showing), may be empty.
  virtual const cv::Mat& goal_image() const = 0;
  virtual const sim::World& world() const = 0;
  virtual geometry::Pose2 goal_pose() const = 0;
  /// The true world pose of the (left) camera for a robot pose (what the renderer renders from).
  virtual Eigen::Isometry3d world_T_camera(const geometry::Pose2& robot) const = 0;
  /// metrics.json for a finished run.
  virtual nlohmann::json metrics(const RunResult& run, const RunLog& log) const = 0;
  /// System-specific plots for the report (also saved as SVG files: name -> svg).
  virtual std::vector<std::pair<std::string, std::string>> extra_plots(const RunLog&) const {
    return {};
  }
  /// System-specific files for the run folder (e.g. the visual map built by the run).
  virtual void write_files(const std::string& /*folder*/) const {}
};

/// The simulated half every pipeline shares: the robot (true pose and odometry), the camera
/// mount and the simulated clock, and the loop wired from them.
class SimulatedPlatform {
 public:
  /// The robot starts at `scenario.start`; `rng` drives its odometry noise.
  SimulatedPlatform(const Scenario& scenario, Rng rng);
  SimulatedPlatform(const SimulatedPlatform&) = delete;
  SimulatedPlatform& operator=(const SimulatedPlatform&) = delete;

  Eigen::Isometry3d world_T_camera(const geometry::Pose2& robot_pose) const;
  /// The camera's true pose now (what a simulated camera renders from).
  Eigen::Isometry3d true_world_T_camera() const { return world_T_camera(robot_->true_pose()); }
  const Eigen::Isometry3d& robot_T_camera() const { return robot_T_camera_; }
  double time() const { return time_; }
  const sim::SimulatedRobot& robot() const { return *robot_; }
  /// The run's injected outlier matches (faults.outlier_match_fraction; off when 0), for the
  /// options of each matching stage: copies share one seeded stream.
  const vision::MatchOutliers& match_outliers() const { return outliers_; }
  /// The loop: these devices (behind the scenario's injected faults, if any), and advance()
  /// moving the robot and the clock.
  Loop loop(camera::CameraSource* camera, vision::Perception* perception,
            control::Controller* controller, robot::SafetyFilter* safety);

 private:
  Eigen::Isometry3d robot_T_camera_;
  std::unique_ptr<sim::SimulatedRobot> robot_;
  sim::Faults faults_;
  Rng fault_rng_;
  vision::MatchOutliers outliers_;
  std::unique_ptr<sim::FaultyCamera> faulty_camera_;
  std::unique_ptr<sim::FaultyRobot> faulty_robot_;
  double time_ = 0.0;
};

/// What the simulated pipelines of one camera in a built world share: the scenario as the
/// system runs it, its world, the true camera, the run's random stream, the platform (robot,
/// faults, clock), the goal image and the safety filter; and the accessors over them. A system
/// builds its perception and controller in its own constructor.
class SimulatedPipeline : public Pipeline {
 public:
  const camera::PinholeCamera& camera_model() const override { return camera_; }
  const cv::Mat& goal_image() const override { return goal_image_; }
  const sim::World& world() const override { return world_; }
  Eigen::Isometry3d world_T_camera(const geometry::Pose2& robot) const override {
    return platform_.world_T_camera(robot);
  }

 protected:
  /// Builds the world of `scenario` and the platform; `rng_` is seeded by run.seed and has
  /// given the platform its first split.
  explicit SimulatedPipeline(Scenario scenario);

  Scenario scenario_;
  sim::World world_;
  camera::PinholeCamera camera_;  ///< the true camera (the renderer's)
  Rng rng_;
  SimulatedPlatform platform_;
  cv::Mat goal_image_;
  std::unique_ptr<robot::SafetyFilter> safety_;
};

/// The simulated pipeline of `scenario.system` (from the system registry).
std::unique_ptr<Pipeline> make_pipeline(const Scenario& scenario);

/// The common part of metrics.json: scenario, status, final errors against `goal`, path,
/// velocity maxima, timing, and `success` with the system's `checks` (runtime/success.hpp).
/// `final_feature_px` may be NaN (not measured).
nlohmann::json common_metrics(const Scenario& scenario, const RunResult& run, const RunLog& log,
                              const geometry::Pose2& final_pose, const geometry::Pose2& goal,
                              double final_feature_px, const std::vector<SuccessCheck>& checks);

/// The check every servoing system starts with: the controller ended converged.
SuccessCheck converged(const RunResult& run);
/// A servoing system's checks: it converged, and the true final position and heading are within
/// the scenario's success limits of the goal (its image error may end the run, never pass it).
std::vector<SuccessCheck> servo_checks(const Scenario& scenario, const RunResult& run,
                                       const geometry::Pose2& final_pose,
                                       const geometry::Pose2& goal);

/// Last finite value of a log column (NaN if none).
double last_finite(const std::vector<double>& values);

}  // namespace visnav::runtime
