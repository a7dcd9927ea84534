// `visnav drive SCENARIO --camera SOURCE [--robot ADAPTER] [--calib FILE] [--goal-image FILE]
//  [--set key=value ...] [--json]`: a system's perception, controller and safety filter on real
// frames (a V4L2 device, a video file or an image folder), commanding a robot adapter.
#include "visnav/runtime/drive.hpp"

#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.hpp"
#include "visnav/camera/calibration_io.hpp"
#include "visnav/core/error.hpp"
#include "visnav/io/camera_sources.hpp"
#include "visnav/io/robot_adapters.hpp"
#include "visnav/vision/two_view_report.hpp"

namespace visnav::cli {
namespace {

struct DriveArgs {
  std::string scenario, camera, robot = "jsonl", calib, goal_image;
  std::vector<std::string> sets;
  double fps = 0.0;
  bool json = false;
};

/// The calibration as scenario overrides: the frames perception sees are undistorted, so the
/// system's camera model is the calibrated K without distortion.
std::vector<std::string> calibration_overrides(const camera::CameraCalibration& c) {
  const auto& K = c.intrinsics;
  return {fmt::format("camera.width={}", K.width), fmt::format("camera.height={}", K.height),
          fmt::format("camera.fx={:.17g}", K.fx),  fmt::format("camera.fy={:.17g}", K.fy),
          fmt::format("camera.cx={:.17g}", K.cx),  fmt::format("camera.cy={:.17g}", K.cy),
          "camera.distortion=[0, 0, 0, 0, 0]"};
}

cv::Mat read_goal_image(const std::string& path,
                        const std::optional<camera::CameraCalibration>& c) {
  if (path.empty()) return {};
  cv::Mat image = vision::read_colour_image(path);
  if (c) {  // taken with the same camera: undistorted like every frame
    require(image.cols == c->intrinsics.width && image.rows == c->intrinsics.height,
            "--goal-image {}: {}x{}, but the calibration is for {}x{}", path, image.cols,
            image.rows, c->intrinsics.width, c->intrinsics.height);
    image = io::undistort_image(image, *c);
  }
  return image;
}

int drive_command(const DriveArgs& a) {
  std::optional<camera::CameraCalibration> calib;
  std::vector<std::string> overrides;
  if (!a.calib.empty()) {
    calib = camera::read_calibration(a.calib);
    overrides = calibration_overrides(*calib);
  }
  overrides.insert(overrides.end(), a.sets.begin(), a.sets.end());
  const runtime::Scenario scenario = runtime::load_scenario(a.scenario, overrides);
  stop_runs_on_signals();
  const cv::Mat goal = read_goal_image(a.goal_image, calib);

  io::CameraSourceOptions co;
  co.fps = a.fps;
  std::unique_ptr<camera::CameraSource> source = io::open_camera_source(a.camera, co);
  const bool live = io::is_device_spec(a.camera);
  if (calib) source = std::make_unique<io::UndistortedSource>(std::move(source), *calib);
  const std::unique_ptr<robot::Robot> robot = io::open_robot_adapter(a.robot, scenario.drive);

  runtime::DriveOptions options;
  options.wall_clock = live;
  options.stop_at_end_of_source = !live;
  options.status = [](const std::string& line) { std::cerr << "visnav drive: " << line << "\n"; };
  const runtime::DriveResult r = runtime::drive(scenario, *source, *robot, goal, options);
  // The commands may own stdout (jsonl): the summary goes to stderr unless --json asks for it.
  if (a.json) {
    std::cerr << r.summary.dump(2) << "\n";
  } else {
    std::cerr << fmt::format("visnav drive: {} after {} steps ({} frames, {} watchdog stops): {}\n",
                             r.summary["status"].get<std::string>(), r.run.steps, r.frames,
                             r.watchdog_trips, r.run.reason);
  }
  return r.run.status == control::Status::kConverged ? 0 : 1;
}

const bool registered = register_command(15, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<DriveArgs>();
  auto* sub = app.add_subcommand(
      "drive", "Run a system on real frames and command a robot (JSON lines or UDP)");
  sub->add_option("scenario", a->scenario, "Scenario YAML file or built-in name")->required();
  sub->add_option("--camera", a->camera,
                  "Frames: /dev/videoN or N (V4L2 device), a video file or an image folder")
      ->required();
  sub->add_option("--robot", a->robot,
                  "Robot adapter: jsonl (stdout), jsonl:PATH (file or FIFO), udp:PORT, "
                  "udp:HOST:PORT (default jsonl)");
  sub->add_option("--calib", a->calib,
                  "Camera calibration (visnav calibrate --out): frames are undistorted");
  sub->add_option("--goal-image", a->goal_image, "The image taken at the goal (teach by showing)");
  sub->add_option("--fps", a->fps, "Frame rate of a video file or image folder (default: its own)");
  sub->add_option("--set", a->sets, "Override a scenario value: key.path=value (repeatable)");
  sub->add_flag("--json", a->json, "Print the summary as JSON (on stderr)");
  return [a] { return drive_command(*a); };
});

}  // namespace
}  // namespace visnav::cli
