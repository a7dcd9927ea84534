// Closed loop of the learned visual servo (KSU-IMR paper, sections IV-V) on rendered images: a
// model trained inside the test drives the robot to the goal from several starts; the analytic
// IBVS law on the same points and perception stalls from a lateral start (the control case); a
// bad model file is a visnav::Error and, through the CLI, exit code 2 with one line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "systems/learned_servo/learned_servo.hpp"
#include "tests/cli/cli_helpers.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/run_scenario.hpp"

using namespace visnav::systems;
namespace fs = std::filesystem;

namespace {

const std::string kScenario = std::string(VISNAV_SOURCE_DIR) + "/scenarios/learned-servo.yaml";
const std::string kMoving = std::string(VISNAV_SOURCE_DIR) + "/scenarios/learned-servo-moving.yaml";

class LearnedServo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("visnav_learned_servo_test_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    model_ = new std::string((*dir_ / "model.yml").string());
    const Scenario s = load_scenario(kScenario, {});
    training_ = new LearnedTraining(train_learned_servo(s, {}));
    training_->mlp.save(*model_);
    validation_rms_ = training_->result.validation_rms;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete model_;
    delete training_;
  }
  static nlohmann::json run(std::vector<std::string> overrides,
                            const std::string& scenario = kScenario) {
    overrides.insert(overrides.begin(), {"run.video=false", "controller.model=" + *model_});
    RunScenarioOptions o;
    o.write_outputs = false;
    return run_scenario(load_scenario(scenario, overrides), o).metrics;
  }
  static fs::path* dir_;
  static std::string* model_;
  static std::vector<double> validation_rms_;
  static LearnedTraining* training_;
};
LearnedTraining* LearnedServo::training_ = nullptr;
fs::path* LearnedServo::dir_ = nullptr;
std::string* LearnedServo::model_ = nullptr;
std::vector<double> LearnedServo::validation_rms_;

struct Start {
  double x, y, theta_deg;
};

std::vector<std::string> start(const Start& s) {
  return {"robot.start.x=" + std::to_string(s.x), "robot.start.y=" + std::to_string(s.y),
          "robot.start.theta_deg=" + std::to_string(s.theta_deg)};
}

}  // namespace

TEST_F(LearnedServo, TheNetworkLearnsThePostureDifference) {
  ASSERT_EQ(validation_rms_.size(), 3u);
  EXPECT_LT(validation_rms_[0], 0.03);  // dx, m
  EXPECT_LT(validation_rms_[1], 0.03);  // dy, m
  EXPECT_LT(validation_rms_[2], 0.03);  // dtheta, rad
}

TEST_F(LearnedServo, ReachesTheGoalFromSeveralStarts) {
  for (const Start& s :
       {Start{0.8, 0.2, 12}, Start{0.7, -0.1, -8}, Start{1.2, -0.15, -8}, Start{1.0, -0.24, -7}}) {
    const nlohmann::json m = run(start(s));
    EXPECT_EQ(m["status"], "converged") << s.x << " " << s.y << " " << s.theta_deg;
    EXPECT_LE(m["final"]["position_error_m"].get<double>(), 0.04) << m["final"].dump(2);
    EXPECT_LE(m["final"]["heading_error_deg"].get<double>(), 2.0) << m["final"].dump(2);
  }
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST_F(LearnedServo, TrainingReportWritesTheLossCurveAndTheCommandScatter) {
  const auto paths = write_training_report(*training_, (*dir_ / "report").string());
  ASSERT_EQ(paths.size(), 2u);
  const std::string loss = slurp(paths[0]), scatter = slurp(paths[1]);
  EXPECT_EQ(loss.rfind("<svg", 0), 0u);
  EXPECT_NE(loss.find("validation"), std::string::npos);
  EXPECT_NE(loss.find(fmt::format("best epoch {}", training_->result.best_epoch)),
            std::string::npos);
  EXPECT_NE(scatter.find(fmt::format("{:.3f} rad/s", training_->wheel_rms)), std::string::npos);
  EXPECT_GE(training_->result.curve.size(), 5u);
  EXPECT_EQ(scatter.rfind("<svg", 0), 0u);
  // Every comparison sample is a left and a right point (1200 samples: validation split size).
  const std::size_t n = training_->wheels_true.size();
  EXPECT_EQ(n, training_->wheels_learned.size());
  EXPECT_GE(n, 1000u);
  EXPECT_GE(count(scatter, "<circle"), static_cast<int>(2 * n));
  // The CLI writes the same two files with --report (a small, quick training).
  const fs::path cli_dir = *dir_ / "cli-report";
  const std::string cmd = std::string(VISNAV_CLI) + " train learned-servo --samples 300 --out " +
                          (*dir_ / "small.yml").string() + " --report " + cli_dir.string() +
                          " --json > " + (*dir_ / "train.json").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const nlohmann::json j = nlohmann::json::parse(slurp((*dir_ / "train.json").string()));
  ASSERT_EQ(j["report"].size(), 2u);
  for (const auto& p : j["report"]) EXPECT_EQ(slurp(p.get<std::string>()).rfind("<svg", 0), 0u);
  EXPECT_TRUE(fs::exists(cli_dir / "training-loss.svg"));
  EXPECT_TRUE(fs::exists(cli_dir / "command-scatter.svg"));
}

TEST_F(LearnedServo, AssumedMountIsWhatTheAnalyticLawBelieves) {
  const Scenario off =
      load_scenario(kScenario, {"camera.mount.position=[0.1,0.05,0.3]", "camera.mount.yaw_deg=-5",
                                "perception.assumed.mount.position=[0.1,0,0.3]"});
  const LearnedServoConfig& c = system_config<LearnedServoConfig>(off);
  EXPECT_EQ(c.assumed_mount.position, Eigen::Vector3d(0.1, 0.0, 0.3));
  EXPECT_EQ(c.assumed_mount.yaw, 0.0);
  EXPECT_NEAR(off.camera.mount.yaw, -5 * M_PI / 180, 1e-12);
  // The network is trained on the true mount: another cache key than the centred camera's.
  EXPECT_NE(default_learned_model_path(off),
            default_learned_model_path(load_scenario(kScenario, {})));
  // Control: without perception.assumed.mount the analytic law believes the true mount.
  const Scenario same = load_scenario(kScenario, {"camera.mount.position=[0.1,0.05,0.3]"});
  EXPECT_EQ(system_config<LearnedServoConfig>(same).assumed_mount.position,
            Eigen::Vector3d(0.1, 0.05, 0.3));
  EXPECT_THROW(load_scenario(kScenario, {"perception.assumed.mount.roll_deg=3"}), visnav::Error);
}

TEST_F(LearnedServo, MovingTargetSharesTheStaticModel) {
  // Same camera, goal, target (at t = 0) and training: one cached model serves both scenarios.
  EXPECT_EQ(default_learned_model_path(load_scenario(kMoving, {})),
            default_learned_model_path(load_scenario(kScenario, {})));
  // Control: a different training setting is a different model.
  EXPECT_NE(default_learned_model_path(load_scenario(kMoving, {"controller.training.seed=2"})),
            default_learned_model_path(load_scenario(kScenario, {})));
}

TEST_F(LearnedServo, FollowsAMovingTargetAndConvergesRelativeToIt) {
  const nlohmann::json m = run({}, kMoving);
  ASSERT_EQ(m["status"], "converged") << m.dump(2);
  EXPECT_TRUE(m["success"].get<bool>());
  // Final errors are relative to the target, which has moved 0.72 m away and 0.1 m sideways.
  const nlohmann::json& target = m["learned_servo"]["target"];
  EXPECT_NEAR(target["displacement_m"][0].get<double>(), 0.72, 1e-9);
  EXPECT_NEAR(target["displacement_m"][1].get<double>(), 0.096, 1e-9);
  EXPECT_LE(m["final"]["position_error_m"].get<double>(), 0.04) << m["final"].dump(2);
  EXPECT_LE(m["final"]["heading_error_deg"].get<double>(), 2.0) << m["final"].dump(2);
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 8.0);
  EXPECT_NEAR(m["goal"]["x"].get<double>(), 1.8 + 0.72, 1e-9);
  // Control: against the goal where it was at t = 0 the robot is far off (it did follow).
  const double dx = m["final"]["pose"]["x"].get<double>() - 1.8;
  const double dy = m["final"]["pose"]["y"].get<double>();
  EXPECT_GT(std::hypot(dx, dy), 0.6);
  // While the target moves the robot trails it by about speed / k_v = 6 cm (no feed-forward).
  EXPECT_LT(target["tracking_rms_m"].get<double>(), 0.08);
  EXPECT_GT(target["tracking_rms_m"].get<double>(), 0.03);
  EXPECT_LT(target["tracking_max_m"].get<double>(), 0.10);
}

TEST_F(LearnedServo, AnalyticIbvsOnTheSamePointsStallsFromALateralStart) {
  const nlohmann::json m = run([] {
    auto o = start({0.62, 0.19, 9});
    o.push_back("controller.type=ibvs");
    return o;
  }());
  EXPECT_EQ(m["status"], "failed");
  EXPECT_GT(m["final"]["position_error_m"].get<double>(), 0.1);
}

TEST_F(LearnedServo, BadModelFileIsAnErrorAndExitCode2) {
  const std::string bad = (*dir_ / "bad.yml").string();
  {
    std::ifstream in(*model_);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(bad) << text.substr(0, text.size() / 2);
  }
  EXPECT_THROW(run({"controller.model=" + bad}), visnav::Error);
  const visnav::test::CliResult r =
      visnav::test::run_cli("run learned-servo --quiet --set controller.model=" + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(visnav::test::line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("bad.yml"), std::string::npos) << r.err;
}
