// `visnav drive` on recorded frames: a simulated run saves its raw frames (run.save_frames), and
// replaying them through `visnav drive` gives the commands the simulation computed for the same
// frames — the same perception, controller and safety filter, only the camera and robot differ.
// Also a video file as the source, and the bad-input cases of the command.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "../cli/cli_helpers.hpp"
#include "visnav/io/camera_sources.hpp"
#include "visnav/io/video.hpp"

using namespace visnav;
using visnav::test::run_cli;

namespace {

namespace fs = std::filesystem;

struct Command {
  double t, v, omega;
  std::string phase;
};

std::vector<Command> read_trajectory(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // t,x,y,theta,odom_x,odom_y,odom_theta,v_desired,omega_desired,v,omega,..
  std::vector<Command> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() < 14) continue;
    out.push_back({std::stod(cells[0]), std::stod(cells[9]), std::stod(cells[10]), cells[13]});
  }
  return out;
}

std::vector<nlohmann::json> read_jsonl(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("visnav_replay_" + std::to_string(::getpid())) /
                     name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// No range finder on a real robot: the desired depths from the target's apparent size; and
// IBVS alone (the PBVS phase localises with the simulator's odometry), from straight ahead,
// where it converges.
const std::string kScenario =
    "ibvs-colour-ahead --set controller.type=ibvs --set controller.depth=apparent_size";

}  // namespace

TEST(Replay, SavedFramesGiveTheSimulatedCommands) {
  const fs::path dir = fresh_dir("sim");
  const auto sim = run_cli("run " + kScenario + " --set run.save_frames=true --set run.video=false" +
                           " --quiet --out " + dir.string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  ASSERT_TRUE(fs::exists(dir / "goal.png"));
  ASSERT_TRUE(fs::is_directory(dir / "frames"));
  const std::vector<Command> simulated = read_trajectory((dir / "trajectory.csv").string());
  ASSERT_GT(simulated.size(), 50u);

  const std::string jsonl = (dir / "commands.jsonl").string();
  const auto drive = run_cli("drive " + kScenario + " --camera " + (dir / "frames").string() +
                             " --goal-image " + (dir / "goal.png").string() + " --robot jsonl:" +
                             jsonl + " --json");
  EXPECT_EQ(drive.code, 0) << drive.err;
  const std::vector<nlohmann::json> replayed = read_jsonl(jsonl);
  // Until convergence the two runs took the same steps; the simulation then settles (zero
  // commands) while the drive ends at convergence.
  std::size_t converged = 0;
  while (converged < simulated.size() && simulated[converged].phase != "converged") ++converged;
  ASSERT_LT(converged, simulated.size());
  ASSERT_GE(replayed.size(), converged + 1) << drive.err;
  for (std::size_t i = 0; i <= converged; ++i) {
    SCOPED_TRACE(i);
    const auto& r = replayed[i];
    EXPECT_NEAR(r["t"].get<double>(), simulated[i].t, 1e-9);
    EXPECT_NEAR(r["v"].get<double>(), simulated[i].v, 1e-6);
    EXPECT_NEAR(r["omega"].get<double>(), simulated[i].omega, 1e-6);
    EXPECT_EQ(r["phase"].get<std::string>(), simulated[i].phase);
    for (const char* key : {"wheel_left", "wheel_right", "status"}) EXPECT_TRUE(r.contains(key));
  }
  // The control case: the commands are not all alike (a replay of zeros would match nothing).
  double max_v = 0;
  for (std::size_t i = 0; i <= converged; ++i) max_v = std::max(max_v, std::abs(simulated[i].v));
  EXPECT_GT(max_v, 0.05);
  const auto summary = nlohmann::json::parse(drive.err.substr(drive.err.find('{')));
  EXPECT_EQ(summary["status"], "converged") << drive.err;
}

TEST(Replay, VideoFileSourceWritesJsonLines) {
  const fs::path dir = fresh_dir("video");
  const auto sim = run_cli("run " + kScenario + " --set run.save_frames=true --set run.video=false" +
                           " --set run.max_time=3 --quiet --out " + dir.string());
  ASSERT_LE(sim.code, 1) << sim.err;  // 3 s is too short to converge: only the frames matter
  auto folder = io::ImageFolderCamera((dir / "frames").string());
  std::string video_path;
  int frames = 0;
  {
    io::VideoRecorder video((dir / "camera_raw").string(), {}, {20.0, io::default_video_formats()});
    while (auto f = folder.grab()) {
      video.write(f->image);
      ++frames;
    }
    video.close();
    video_path = video.path();
  }
  ASSERT_GT(frames, 40);
  const std::string jsonl = (dir / "commands.jsonl").string();
  const auto drive = run_cli("drive " + kScenario + " --camera " + video_path + " --goal-image " +
                             (dir / "goal.png").string() + " --robot jsonl:" + jsonl);
  EXPECT_LE(drive.code, 1) << drive.err;
  const auto lines = read_jsonl(jsonl);
  // One line per frame (a lossy codec may drop none): commands keep coming while frames do.
  EXPECT_GE(static_cast<int>(lines.size()), frames - 1) << drive.err;
  bool moved = false;
  for (const auto& l : lines) {
    ASSERT_TRUE(l.contains("v") && l.contains("omega") && l.contains("phase"));
    moved = moved || std::abs(l["v"].get<double>()) > 0.01;
  }
  EXPECT_TRUE(moved);
}

TEST(Replay, DriveBadInputs) {
  auto expect_bad = [](const visnav::test::CliResult& r, const std::string& needle) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(visnav::test::line_count(r.err), 1u) << r.err;
  };
  expect_bad(run_cli("drive ibvs-colour-left --camera /nonexistent/frames"), "/nonexistent/frames");
  const fs::path dir = fresh_dir("bad");
  cv::imwrite((dir / "a.png").string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90)));
  expect_bad(run_cli("drive ibvs-colour-left --camera " + dir.string() + " --goal-image " +
                     (dir / "a.png").string()),
             "range finder");  // depth: measured is the simulator's sensor
  expect_bad(run_cli("drive epipolar-homing-points --camera " + dir.string() + " --goal-image " +
                     (dir / "a.png").string()),
             "points");
  expect_bad(run_cli("drive " + kScenario + " --camera " + dir.string() + " --goal-image " +
                     (dir / "missing.png").string()),
             "missing.png");
  expect_bad(run_cli("drive " + kScenario + " --camera " + dir.string() + " --goal-image " +
                     (dir / "a.png").string()),
             "colour target");  // a grey goal image shows no target
  expect_bad(run_cli("drive " + kScenario + " --camera " + dir.string() + " --goal-image " +
                     (dir / "a.png").string() + " --robot serial:/dev/ttyUSB0"),
             "serial:/dev/ttyUSB0");
}
