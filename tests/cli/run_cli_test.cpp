// `visnav run` from the outside: exit codes, one-line errors, the run folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"

using visnav::test::run_cli;
using visnav::test::temp_file;

namespace {

std::string scenario(const std::string& name) {
  return std::string(VISNAV_SOURCE_DIR) + "/scenarios/" + name;
}

void expect_bad_input(const visnav::test::CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(visnav::test::line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
}

}  // namespace

TEST(RunCli, HelpAndUsage) {
  auto r = run_cli("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("run"), std::string::npos);
  r = run_cli("run --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--seed"), std::string::npos);
  r = run_cli("frobnicate");
  EXPECT_EQ(r.code, 2);
  r = run_cli("run --seed -3");
  EXPECT_EQ(r.code, 2);
}

TEST(RunCli, UnknownFaultProfile) {
  expect_bad_input(run_cli("run epipolar-homing-points --quiet --set faults.profile=heavy"),
                   "faults.profile");
}

TEST(RunCli, MissingFile) { expect_bad_input(run_cli("run /nonexistent/s.yaml --quiet"), "/nonexistent/s.yaml"); }

TEST(RunCli, MalformedYaml) {
  const auto f = temp_file("malformed.yaml", "run:\n  dt: [0.05\ncamera: {\n");
  expect_bad_input(run_cli("run " + f + " --quiet"), "malformed YAML");
}

TEST(RunCli, UnknownKeyWithLineAndSuggestion) {
  const auto f = temp_file("unknown.yaml", "run:\n  dt: 0.05\ncontroler:\n  type: ibvs\n");
  const auto r = run_cli("run " + f + " --quiet");
  expect_bad_input(r, "unknown key 'controler'");
  EXPECT_NE(r.err.find(":3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("controller"), std::string::npos) << r.err;
}

TEST(RunCli, NaNNegativeDtImpossibleCamera) {
  expect_bad_input(run_cli("run --quiet --set run.dt=.nan"), "run.dt");
  expect_bad_input(run_cli("run --quiet --set run.dt=-0.1"), "run.dt");
  expect_bad_input(run_cli("run --quiet --set camera.width=0"), "camera size");
  expect_bad_input(run_cli("run --quiet --set camera.height=100000"), "camera size");
  expect_bad_input(run_cli("run --quiet --set camera.fx=nan"), "camera.fx");
  expect_bad_input(run_cli("run --quiet --set robot.start.theta_deg=abc"), "robot.start.theta_deg");
  expect_bad_input(run_cli("run --quiet --set novalue"), "key=value");
}

TEST(RunCli, UnknownSystemAndBuiltinByName) {
  expect_bad_input(run_cli("run --quiet --set system=teleport"), "system");
  expect_bad_input(run_cli("run no-such-scenario --quiet"), "no-such-scenario");
}

TEST(RunCli, DirectoryAsScenario) {
  expect_bad_input(run_cli("run /tmp --quiet"), "directory");
}

TEST(RunCli, TargetNotVisibleFromGoalIsBadInput) {
  // A goal facing away from the poster: the desired image has no target.
  expect_bad_input(run_cli("run ibvs-colour-ahead --quiet --set controller.goal.theta_deg=180"),
                   "not seen");
}

TEST(RunCli, RunFolderAndJson) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("visnav_run_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const auto r = run_cli("run " + scenario("ibvs-colour-ahead.yaml") + " --json --out " +
                         out.string());
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const auto m = nlohmann::json::parse(r.out);
  for (const char* key : {"scenario", "seed", "success", "status", "steps", "sim_time_s", "final",
                          "path_length_m", "max_abs_v", "max_abs_omega", "timing"})
    EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_TRUE(m["success"].get<bool>());
  EXPECT_LT(m["final"]["feature_error_px"].get<double>(), 1.0);
  EXPECT_TRUE(m["timing"]["stages"].contains("perceive"));
  for (const char* f : {"metrics.json", "trajectory.csv", "features.csv", "diagnostics.csv",
                        "path.svg", "image_trajectories.svg", "feature_error.svg",
                        "velocities.svg", "report.html"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  // The steps' diagnostics: a time column and at least one named value, a row per step.
  const std::string diag = visnav::test::slurp((out / "diagnostics.csv").string());
  EXPECT_EQ(diag.rfind("t,", 0), 0u) << diag.substr(0, 200);
  EXPECT_EQ(std::count(diag.begin(), diag.end(), '\n'),
            m["steps"].get<long>() + 1);  // header + one row per step
  bool video = false;
  for (const auto& e : std::filesystem::directory_iterator(out))
    video |= e.path().stem() == "camera" && std::filesystem::file_size(e.path()) > 1000;
  EXPECT_TRUE(video);
  const auto saved = nlohmann::json::parse(visnav::test::slurp((out / "metrics.json").string()));
  EXPECT_EQ(saved["steps"], m["steps"]);
  std::filesystem::remove_all(out);
}

TEST(RunCli, InterruptStopsTheRobotAndWritesAWholeRunFolder) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("visnav_interrupt_" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove_all(dir);
  // SIGINT 4 s into a run that takes much longer.
  const std::string cmd = "timeout --preserve-status -s INT 4 " + std::string(VISNAV_CLI) +
                          " run epipolar-homing --quiet --out " + dir + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const auto m = nlohmann::json::parse(visnav::test::slurp(dir + "/metrics.json"));
  EXPECT_EQ(m["status"], "interrupted");
  EXPECT_FALSE(m["success"].get<bool>());
  for (const char* f : {"report.html", "trajectory.csv", "path.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  std::filesystem::remove_all(dir);
}
