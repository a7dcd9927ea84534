// Closed loop of the learned servo with a network trained elsewhere: the tiny ONNX model
// (data/models/tiny_servo.onnx, fitted by scripts/make-tiny-onnx outside visnav) drives the
// robot to the goal on rendered images from the ANN_MLP test's starts, within the same bounds;
// through the CLI a model OpenCV cannot read is exit code 2 and one line on stderr (OpenCV's own
// log line silenced).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "systems/learned_servo/learned_servo.hpp"
#include "tests/cli/cli_helpers.hpp"
#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::systems;

TEST(LearnedServoOnnxLoop, TinyModelReachesTheGoalFromSeveralStarts) {
  const std::string scenario = std::string(VISNAV_SOURCE_DIR) + "/scenarios/learned-servo.yaml";
  const std::string model = std::string(VISNAV_SOURCE_DIR) + "/data/models/tiny_servo.onnx";
  struct Start {
    double x, y, theta_deg;
  };
  for (const Start& s :
       {Start{0.8, 0.2, 12}, Start{0.7, -0.1, -8}, Start{1.2, -0.15, -8}, Start{1.0, -0.24, -7}}) {
    RunScenarioOptions o;
    o.write_outputs = false;
    const nlohmann::json m =
        run_scenario(
            load_scenario(scenario, {"run.video=false", "controller.model=" + model,
                                     fmt::format("robot.start.x={}", s.x),
                                     fmt::format("robot.start.y={}", s.y),
                                     fmt::format("robot.start.theta_deg={}", s.theta_deg)}),
            o)
            .metrics;
    EXPECT_EQ(m["status"], "converged") << s.x << " " << s.y << " " << s.theta_deg;
    EXPECT_LE(m["final"]["position_error_m"].get<double>(), 0.04) << m["final"].dump(2);
    EXPECT_LE(m["final"]["heading_error_deg"].get<double>(), 2.0) << m["final"].dump(2);
  }
}

TEST(LearnedServoOnnxLoop, UnreadableModelIsExitCode2AndOneLine) {
  const std::string model =
      std::string(VISNAV_SOURCE_DIR) + "/data/models/tiny_unsupported_op.onnx";
  const visnav::test::CliResult r =
      visnav::test::run_cli("run learned-servo --quiet --set controller.model=" + model);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(visnav::test::line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("tiny_unsupported_op.onnx: not a readable ONNX model"), std::string::npos)
      << r.err;
}
