#pragma once
// The colour-target IBVS system of "Set-Point Control of a Mobile Robot with Real-Time Visual
// Servoing" assembled for simulation: world, simulated robot and camera, colour-target
// perception with a simulated range finder, IBVS controller, safety filter.
#include <memory>
#include <nlohmann/json.hpp>

#include "visnav/app/pipeline.hpp"
#include "visnav/control/ibvs.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/simulated_camera.hpp"
#include "visnav/sim/simulated_robot.hpp"
#include "visnav/sim/world.hpp"
#include "visnav/vision/colour_target.hpp"

namespace visnav::app {

class IbvsPipeline : public Pipeline {
 public:
  explicit IbvsPipeline(const Scenario& scenario);
  IbvsPipeline(const IbvsPipeline&) = delete;
  IbvsPipeline& operator=(const IbvsPipeline&) = delete;

  Loop loop() override;
  const camera::PinholeCamera& camera_model() const override { return camera_; }
  const std::vector<Eigen::Vector2d>& desired_pixels() const override { return desired_pixels_; }
  const cv::Mat& goal_image() const override { return goal_image_; }
  const sim::World& world() const override { return world_; }
  geometry::Pose2 goal_pose() const override { return scenario_.ibvs.goal; }
  nlohmann::json metrics(const RunResult& run, const RunLog& log) const override;

 private:
  Scenario scenario_;
  sim::World world_;
  camera::PinholeCamera camera_;
  Rng rng_;
  SimulatedPlatform platform_;
  std::unique_ptr<sim::SimulatedCamera> sim_camera_;
  std::unique_ptr<vision::Perception> perception_;
  std::unique_ptr<control::IbvsController> controller_;
  std::unique_ptr<robot::SafetyFilter> safety_;
  cv::Mat goal_image_;
  std::vector<Eigen::Vector2d> desired_pixels_;
};

}  // namespace visnav::app
