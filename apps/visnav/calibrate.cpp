// `visnav calibrate IMAGES... --board COLSxROWS --square M [--out FILE] [--json]` and
// `visnav calibrate-stereo LEFT... --right RIGHT... --board COLSxROWS --square M [--out FILE]`.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "visnav/camera/calibration.hpp"
#include "visnav/camera/calibration_report.hpp"
#include "visnav/core/error.hpp"

namespace visnav::cli {
namespace {

struct CalibArgs {
  std::vector<std::string> images, right;
  std::string board = "9x6";
  double square = 0.0;
  std::string out;
  bool json = false;
  bool fix_aspect = false;
  bool fix_k3 = false;
};

std::string ros_path(const std::string& out) {
  std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + "_camera_info.yaml")).string();
}

camera::CalibrationOptions options_of(const CalibArgs& a) {
  require(a.square > 0.0, "--square must be > 0 (metres), got {}", a.square);
  camera::CalibrationOptions o =
      camera::calibration_options(camera::parse_board(a.board, a.square), a.fix_aspect);
  o.fix_k3 = a.fix_k3;
  return o;
}

int calibrate_command(const CalibArgs& a) {
  const camera::CalibrationOptions o = options_of(a);
  const auto images = camera::load_grey_images(a.images);
  const camera::CalibrationResult r = camera::calibrate_camera(images, a.images, o);
  if (!a.out.empty()) {
    camera::write_opencv_calibration(a.out, r.calibration);
    camera::write_ros_camera_info(ros_path(a.out), r.calibration);
  }
  nlohmann::json j = camera::calibration_json(r);
  if (!a.out.empty()) j["files"] = {a.out, ros_path(a.out)};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    const auto& K = r.calibration.intrinsics;
    std::cout << fmt::format(
        "calibrated {}x{} from {} of {} views: RMS {:.3f} px\n  fx {:.2f} fy {:.2f} cx {:.2f} "
        "cy {:.2f}\n  distortion [{:.5f}, {:.5f}, {:.5f}, {:.5f}, {:.5f}]\n",
        K.width, K.height, r.views_used, r.views.size(), r.rms_px, K.fx, K.fy, K.cx, K.cy,
        r.calibration.distortion.k[0], r.calibration.distortion.k[1],
        r.calibration.distortion.k[2], r.calibration.distortion.k[3],
        r.calibration.distortion.k[4]);
    for (const auto& v : r.views)
      std::cout << fmt::format("  {}: {}\n", v.name,
                               !v.found ? std::string("board not found")
                                        : fmt::format("{:.3f} px{}", v.rms_px,
                                                      v.used ? "" : " (rejected)"));
    if (!a.out.empty()) std::cout << "  wrote " << a.out << " and " << ros_path(a.out) << "\n";
  }
  return 0;
}

int calibrate_stereo_command(const CalibArgs& a) {
  const camera::CalibrationOptions o = options_of(a);
  require(a.images.size() == a.right.size(),
          "calibrate-stereo: {} left images but {} right images (give them in pairs)",
          a.images.size(), a.right.size());
  const auto left = camera::load_grey_images(a.images);
  const auto right = camera::load_grey_images(a.right);
  const auto r = camera::calibrate_stereo(left, right, a.images, o);
  const auto rect = camera::rectify_stereo(r.rig);
  if (!a.out.empty()) camera::write_stereo_calibration(a.out, r.rig, rect);
  nlohmann::json j = {{"rms_px", r.rms_px},
                      {"pairs_used", r.pairs_used},
                      {"views_used", r.pairs_used},
                      {"baseline_m", r.rig.baseline_m()},
                      {"left", camera::calibration_json(r.left)},
                      {"right", camera::calibration_json(r.right)},
                      {"fx", r.rig.left.intrinsics.fx},
                      {"fy", r.rig.left.intrinsics.fy},
                      {"cx", r.rig.left.intrinsics.cx},
                      {"cy", r.rig.left.intrinsics.cy},
                      {"distortion", r.rig.left.distortion.k},
                      {"rectified_focal_px", rect.rectified.fx}};
  j["R"] = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) j["R"].push_back({r.rig.R(i, 0), r.rig.R(i, 1), r.rig.R(i, 2)});
  j["T"] = {r.rig.T.x(), r.rig.T.y(), r.rig.T.z()};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format(
        "stereo rig from {} pairs: RMS {:.3f} px, baseline {:.4f} m, T = [{:.4f}, {:.4f}, "
        "{:.4f}]\n  left RMS {:.3f} px, right RMS {:.3f} px, rectified focal {:.2f} px\n",
        r.pairs_used, r.rms_px, r.rig.baseline_m(), r.rig.T.x(), r.rig.T.y(), r.rig.T.z(),
        r.left.rms_px, r.right.rms_px, rect.rectified.fx);
    if (!a.out.empty()) std::cout << "  wrote " << a.out << "\n";
  }
  return 0;
}

const bool registered_calibrate = register_command(30, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<CalibArgs>();
  auto* sub = app.add_subcommand("calibrate", "Calibrate one camera from chessboard images");
  sub->add_option("images", a->images, "Chessboard images")->required();
  sub->add_option("--board", a->board, "Inner corners COLSxROWS (e.g. 9x6)")->required();
  sub->add_option("--square", a->square, "Square size in metres")->required();
  sub->add_option("--out", a->out, "Write OpenCV YAML here (and <stem>_camera_info.yaml for ROS)");
  sub->add_flag("--fix-aspect-ratio", a->fix_aspect, "Keep fx = fy");
  sub->add_flag("--fix-k3", a->fix_k3, "Keep k3 = 0 (a narrow lens: k2 and k3 trade off)");
  sub->add_flag("--json", a->json, "Print JSON");
  return [a] { return calibrate_command(*a); };
});

const bool registered_calibrate_stereo = register_command(31, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<CalibArgs>();
  auto* sub = app.add_subcommand("calibrate-stereo", "Calibrate and rectify a stereo rig");
  sub->add_option("left", a->images, "Left chessboard images")->required();
  sub->add_option("--right", a->right, "Right chessboard images, same order")->required();
  sub->add_option("--board", a->board, "Inner corners COLSxROWS (e.g. 9x6)")->required();
  sub->add_option("--square", a->square, "Square size in metres")->required();
  sub->add_option("--out", a->out, "Write the rig (OpenCV YAML/XML: M1 D1 M2 D2 R T R1 R2 P1 P2 Q)");
  sub->add_flag("--fix-aspect-ratio", a->fix_aspect, "Keep fx = fy");
  sub->add_flag("--json", a->json, "Print JSON");
  return [a] { return calibrate_stereo_command(*a); };
});

}  // namespace
}  // namespace visnav::cli
