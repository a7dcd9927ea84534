// The stepped simulation is the run: stepping it with the system's own output, or through the
// loop's halves, ends where run_scenario ends; a controller given in place of the system's is run
// and judged on the truth (an own claim of convergence is no success).
#include "visnav/runtime/simulation.hpp"

#include <gtest/gtest.h>

#include "visnav/runtime/scenario.hpp"

namespace visnav::runtime {
namespace {

Scenario short_colour_run() {
  return load_scenario("ibvs-colour-ahead", {"run.max_time=3", "run.video=false"});
}

RunScenarioOptions no_outputs() {
  RunScenarioOptions o;
  o.write_outputs = false;
  return o;
}

geometry::Pose2 final_pose(const nlohmann::json& m) {
  const auto& p = m["final"]["pose"];
  return {p["x"].get<double>(), p["y"].get<double>(), p["theta_deg"].get<double>()};
}

TEST(Simulation, SteppedWithTheSystemsOwnOutputItIsTheRun) {
  const Scenario s = short_colour_run();
  const RunScenarioResult ran = run_scenario(s, no_outputs());
  Simulation sim(s, no_outputs());
  int steps = 0;
  while (sim.observe()) {
    const control::ControlOutput out = sim.system_output();  // a copy, as a caller would send
    EXPECT_EQ(&sim.system_output(), &sim.system_output());   // asked once a step
    sim.act(&out);
    ++steps;
  }
  const RunScenarioResult stepped = sim.finish();
  EXPECT_EQ(steps, ran.metrics["steps"].get<int>());
  const geometry::Pose2 a = final_pose(ran.metrics), b = final_pose(stepped.metrics);
  EXPECT_EQ(a.x, b.x);  // to the last digit
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(ran.metrics["status"], stepped.metrics["status"]);
  EXPECT_THROW(sim.finish(), Error);
}

TEST(Simulation, TheTruthIsWhereTheRobotIsAndTheTargetsProjectIntoTheImage) {
  Simulation sim(short_colour_run(), no_outputs());
  ASSERT_TRUE(sim.observe());
  const geometry::Pose2 start = sim.true_pose();
  EXPECT_EQ(start.x, 0.0);
  const std::vector<Eigen::Vector2d> truth = sim.true_image_points();
  const vision::Observation& seen = sim.stepper().observation();
  ASSERT_TRUE(seen.valid);
  ASSERT_EQ(truth.size(), seen.points.size());
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_LT((truth[i] - seen.points[i]).norm(), 1.5);
  control::ControlOutput forward;
  forward.twist = {0.3, 0.0};
  sim.act(&forward);
  for (int k = 0; k < 5 && sim.observe(); ++k) sim.act(&forward);
  EXPECT_GT(sim.true_pose().x, start.x);
  EXPECT_EQ(sim.stepper().last_record().desired.v, 0.3);
  EXPECT_LE(sim.stepper().last_record().commanded.v, 0.3);
}

/// Says it has converged at once, wherever the robot is.
class ClaimsConvergence : public control::Controller {
 public:
  control::ControlOutput step(const vision::Observation&, const estimation::Estimate&,
                              double) override {
    control::ControlOutput out;
    out.status = control::Status::kConverged;
    out.phase = "claims";
    return out;
  }
};

TEST(Simulation, AControllerInPlaceOfTheSystemsIsJudgedOnTheTruth) {
  RunScenarioOptions o = no_outputs();
  int made = 0;
  o.controller = [&made](const Scenario&, const Pipeline& p) {
    ++made;
    EXPECT_EQ(p.desired_pixels().size(), 4u);
    return std::make_unique<ClaimsConvergence>();
  };
  const RunScenarioResult r = run_scenario(short_colour_run(), o);
  EXPECT_EQ(made, 1);
  EXPECT_EQ(r.metrics["status"], "converged");
  EXPECT_FALSE(r.success);  // 2.2 m from the goal
  bool position_failed = false;
  for (const auto& c : r.metrics["checks"])
    if (c["name"] == "position_error_m") position_failed = !c["passed"].get<bool>();
  EXPECT_TRUE(position_failed);
}

TEST(LoopStepper, HalvesOutOfOrderAreAnError) {
  Simulation sim(short_colour_run(), no_outputs());
  const LoopStepper& s = sim.stepper();
  EXPECT_THROW(sim.act(), Error);  // act() before observe()
  ASSERT_TRUE(sim.observe());
  EXPECT_EQ(s.step(), 0);
  sim.act();
  ASSERT_TRUE(sim.observe());
  EXPECT_EQ(s.step(), 1);
  EXPECT_DOUBLE_EQ(s.time(), 0.05);
}

}  // namespace
}  // namespace visnav::runtime
