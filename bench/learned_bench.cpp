// The learned visual servo (docs/learned-servoing.md): training time per 10k samples (200 RPROP
// epochs, the 24-24-24-3 network) and, in the same run, one control step of the learned
// controller (features + network + posture law) against one step of the analytic IBVS law on the
// same 8 points.
#include <benchmark/benchmark.h>

#include "systems/learned_servo/learned_servo.hpp"
#include "visnav/control/ibvs.hpp"
#include "visnav/control/learned_controller.hpp"
#include "visnav/learning/goal_regressor.hpp"
#include "visnav/runtime/scenario.hpp"

namespace {

using namespace visnav;

const runtime::Scenario& scenario() {
  static const runtime::Scenario s = runtime::load_scenario("learned-servo", {});
  return s;
}

const learning::ServoData& data10k() {
  static const learning::ServoData d = [] {
    learning::ServoDataOptions o =
        runtime::system_config<systems::LearnedServoConfig>(scenario()).data;
    o.samples = 10000;
    return learning::generate_servo_data(systems::learned_servo_geometry(scenario()), o);
  }();
  return d;
}

learning::MlpOptions bench_options(int epochs) {
  learning::MlpOptions o;
  o.max_epochs = epochs;
  o.epochs_per_check = epochs;
  return o;
}

void BM_TrainPer10kSamples200Epochs(benchmark::State& state) {
  const learning::ServoData& d = data10k();
  for (auto _ : state) {
    learning::Mlp mlp;
    benchmark::DoNotOptimize(mlp.train(d.X, d.Y, bench_options(200)));
  }
}
BENCHMARK(BM_TrainPer10kSamples200Epochs)->Unit(benchmark::kSecond)->Iterations(1);

void BM_GenerateData10k(benchmark::State& state) {
  for (auto _ : state) {
    learning::ServoDataOptions o =
        runtime::system_config<systems::LearnedServoConfig>(scenario()).data;
    o.samples = 10000;
    benchmark::DoNotOptimize(
        learning::generate_servo_data(systems::learned_servo_geometry(scenario()), o));
  }
}
BENCHMARK(BM_GenerateData10k)->Unit(benchmark::kMillisecond);

struct StepFixture {
  std::vector<Eigen::Vector2d> goal_px, current_px;
  vision::Observation obs;
  StepFixture() {
    const learning::ServoGeometry g = systems::learned_servo_geometry(scenario());
    goal_px = *learning::project_servo_points(g, g.goal, 0);
    current_px = *learning::project_servo_points(g, g.goal * geometry::Pose2{-0.6, 0.1, 0.1}, 0);
    obs.valid = true;
    obs.points = current_px;
    for (int i = 0; i < 8; ++i) obs.depths.push_back(i < 4 ? 1.6 : 1.4);
    control::LearnedServoObservation m;
    m.pixels = current_px;
    obs.payload = m;
  }
};

void BM_LearnedControllerStep(benchmark::State& state) {
  const StepFixture f;
  const learning::ServoData& d = data10k();
  learning::Mlp mlp;
  mlp.train(d.X.topRows(2000), d.Y.topRows(2000), bench_options(50));
  control::LearnedController::Options o;
  o.regressor = std::make_shared<learning::MlpGoalRegressor>(std::move(mlp));
  o.desired_pixels = f.goal_px;
  o.align_first = false;
  control::LearnedController c(o);
  double t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c.step(f.obs, {}, t += 0.05));
}
BENCHMARK(BM_LearnedControllerStep)->Unit(benchmark::kMicrosecond);

void BM_IbvsControllerStep(benchmark::State& state) {
  const StepFixture f;
  control::IbvsController::Options o;
  o.camera = camera::PinholeCamera(scenario().camera.intrinsics);
  o.robot_T_camera = scenario().camera.mount.robot_T_camera();
  o.desired_pixels = f.goal_px;
  o.desired_depths.assign(8, 1.0);
  o.depth = control::IbvsController::Depth::kMeasured;
  o.stall_time_s = 0;
  control::IbvsController c(o);
  double t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c.step(f.obs, {}, t += 0.05));
}
BENCHMARK(BM_IbvsControllerStep)->Unit(benchmark::kMicrosecond);

void BM_EpipolarRotation(benchmark::State& state) {
  const StepFixture f;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        learning::epipolar_rotation(scenario().camera.intrinsics, f.goal_px, f.current_px));
}
BENCHMARK(BM_EpipolarRotation)->Unit(benchmark::kMicrosecond);

}  // namespace
