// controller.model: *.onnx selects the network trained elsewhere (learning::OnnxGoalRegressor):
// the path resolves against the scenario file as an ANN_MLP model's does, the pipeline assembles
// and runs a few steps with it, and a broken ONNX file is the loader's one-line error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "systems/learned_servo/learned_servo.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::systems;
namespace fs = std::filesystem;

namespace {

const std::string kScenario = std::string(VISNAV_SOURCE_DIR) + "/scenarios/learned-servo.yaml";
const std::string kTiny = std::string(VISNAV_SOURCE_DIR) + "/data/models/tiny_servo.onnx";

nlohmann::json run(const std::vector<std::string>& overrides) {
  RunScenarioOptions o;
  o.write_outputs = false;
  return run_scenario(load_scenario(kScenario, overrides), o).metrics;
}

class LearnedServoOnnx : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("visnav_learned_onnx_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(LearnedServoOnnx, ModelPathResolvesAgainstTheScenarioFile) {
  fs::copy_file(kTiny, dir_ / "net.onnx");
  std::ifstream in(kScenario);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string mine =
      std::regex_replace(text, std::regex(R"(\n  model: "")"), "\n  model: net.onnx");
  ASSERT_NE(mine, text);
  std::ofstream(dir_ / "scenario.yaml") << mine;
  const Scenario s = load_scenario((dir_ / "scenario.yaml").string(), {});
  EXPECT_EQ(system_config<LearnedServoConfig>(s).model, (dir_ / "net.onnx").string());
}

TEST_F(LearnedServoOnnx, TinyModelAssemblesAndDrives) {
  // 3 s: the alignment turns on the spot for 1.8 s, then the network's estimate drives the
  // posture law.
  const nlohmann::json m = run({"run.video=false", "run.max_time=3", "controller.model=" + kTiny});
  EXPECT_EQ(m["learned_servo"]["model"], kTiny);
  EXPECT_EQ(m["learned_servo"]["controller"], "learned");
  EXPECT_EQ(m["steps"].get<int>(), 61) << m.dump(2);
  EXPECT_EQ(m["status"], "timed_out") << m.dump(2);
  EXPECT_GT(m["path_length_m"].get<double>(), 0.05) << m.dump(2);  // it moved
  // It moved towards the goal (1.8, 0) from the start (0.8, 0.2).
  EXPECT_GT(m["final"]["pose"]["x"].get<double>(), 0.85) << m.dump(2);
}

TEST_F(LearnedServoOnnx, BrokenOnnxFileIsTheLoadersError) {
  const std::string bad = (dir_ / "bad.onnx").string();
  std::ofstream(bad) << "garbage";
  try {
    run({"run.video=false", "controller.model=" + bad});
    FAIL() << "no error";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ": not a readable ONNX model"), std::string::npos)
        << e.what();
  }
  // Control: the same bytes named .yml go to the ANN_MLP loader, whose message differs.
  const std::string yml = (dir_ / "bad.yml").string();
  std::ofstream(yml) << "garbage";
  try {
    run({"run.video=false", "controller.model=" + yml});
    FAIL() << "no error";
  } catch (const visnav::Error& e) {
    EXPECT_EQ(std::string(e.what()).find("ONNX"), std::string::npos) << e.what();
  }
}
