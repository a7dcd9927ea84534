#include "systems/ibvs_colour/lens_correction.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/io/camera_sources.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/texture.hpp"

namespace visnav::runtime {
// Generated from data/calibration/*.yaml (cmake/embed_scenarios.cmake), with the scenarios.
const std::vector<std::pair<std::string, std::string>>& builtin_calibration_texts();
}  // namespace visnav::runtime

namespace visnav::systems {

namespace {

namespace fs = std::filesystem;

bool is_builtin(const Scenario& s) { return s.source.empty() || s.source.front() == '<'; }

/// The embedded copy of data/calibration/NAME.yaml that `path` names (any path ending in
/// data/calibration/NAME.yaml), or nullptr.
const std::string* embedded_calibration(const std::string& path) {
  const fs::path p = fs::path(path).lexically_normal();
  if (p.extension() != ".yaml" || p.parent_path().filename() != "calibration" ||
      p.parent_path().parent_path().filename() != "data")
    return nullptr;
  for (const auto& [name, text] : builtin_calibration_texts())
    if (name == p.stem().string()) return &text;
  return nullptr;
}

}  // namespace

camera::CameraCalibration read_scenario_calibration(const Scenario& s, const std::string& path) {
  std::string file = path;
  if (!fs::path(path).is_absolute() && !is_builtin(s))
    file = (fs::path(s.source).parent_path() / path).lexically_normal().string();
  std::error_code ec;
  const bool on_disk = (fs::path(file).is_absolute() || !is_builtin(s)) && fs::exists(file, ec);
  const std::string* text = on_disk ? nullptr : embedded_calibration(path);
  // Not on disk: a built-in scenario, or a copy of one written elsewhere (a sweep's failed
  // starts), naming the repository's data/calibration/ file, which is embedded.
  if (!text) {
    require(!is_builtin(s) || fs::path(path).is_absolute(),
            "scenario '{}': perception.calibration '{}' is relative, and a built-in scenario only "
            "knows the embedded ../data/calibration/*.yaml (give an absolute path)",
            s.name, path);
    // A device or a FIFO would never end (the scenario fuzzer may name /dev/zero).
    require(!fs::exists(file, ec) || fs::is_regular_file(file, ec),
            "{}: not a regular file, expected a calibration file", file);
    return camera::read_calibration(file);
  }
  // The one reader (OpenCV FileStorage, checked and fuzzed) reads files: hand it a private copy.
  // Unique per process and call: sweeps parse scenarios on several threads at once.
  static std::atomic<std::uint64_t> calls{0};
  const fs::path tmp =
      fs::temp_directory_path() / fmt::format("visnav-calibration-{}-{}-{}", ::getpid(), calls++,
                                              fs::path(path).filename().string());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << *text;
    require(static_cast<bool>(out), "{}: cannot write the embedded calibration", tmp.string());
  }
  try {
    camera::CameraCalibration c = camera::read_calibration(tmp.string());
    fs::remove(tmp);
    return c;
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

LensCorrection::LensCorrection(const std::optional<camera::CameraCalibration>& calibration,
                               const CameraConfig& camera, const std::string& source)
    : calibration_(calibration) {
  if (!calibration_) return;
  const camera::Intrinsics& k = calibration_->intrinsics;
  require(k.width == camera.intrinsics.width && k.height == camera.intrinsics.height,
          "perception.calibration {}is for a {}x{} camera, the scenario's camera is {}x{} (a file "
          "from another camera?)",
          source.empty() ? "" : "'" + source + "' ", k.width, k.height, camera.intrinsics.width,
          camera.intrinsics.height);
}

Scenario LensCorrection::system_scenario(const Scenario& scenario) const {
  Scenario s = scenario;
  if (calibration_) {
    s.camera.intrinsics = calibration_->intrinsics;
    s.camera.distortion = {};
  }
  return s;
}

camera::PinholeCamera LensCorrection::system_camera(const camera::PinholeCamera& truth) const {
  return calibration_ ? camera::PinholeCamera(calibration_->intrinsics) : truth;
}

cv::Mat LensCorrection::undistort(const cv::Mat& image) const {
  return calibration_ ? io::undistort_image(image, *calibration_) : image;
}

std::unique_ptr<camera::CameraSource> LensCorrection::wrap(
    std::unique_ptr<camera::CameraSource> source) const {
  if (!calibration_) return source;
  return std::make_unique<io::UndistortedSource>(std::move(source), *calibration_);
}

std::vector<cv::Mat> render_chessboard_views(const Scenario& s, const ChessboardViewOptions& o) {
  require(o.cols >= 3 && o.rows >= 3 && o.cols <= 30 && o.rows <= 30,
          "chessboard: {}x{} inner corners, expected 3..30 each", o.cols, o.rows);
  require(o.square_m > 0 && o.square_m < 1, "chessboard: square {} m, expected (0, 1)", o.square_m);
  require(o.views >= 3 && o.views <= 1000, "chessboard: {} views, expected 3..1000", o.views);
  const camera::PinholeCamera cam(s.camera.intrinsics, s.camera.distortion);
  sim::Renderer renderer(cam, render_options(s.camera));
  const double w = (o.cols + 3) * o.square_m, h = (o.rows + 3) * o.square_m;
  Rng rng(o.seed);
  std::vector<cv::Mat> images;
  const double fx = s.camera.intrinsics.fx, fy = s.camera.intrinsics.fy;
  const double half_u = 0.5 * s.camera.intrinsics.width / fx;  // tan of the half FOV
  const double half_v = 0.5 * s.camera.intrinsics.height / fy;
  for (int i = 0; i < o.views; ++i) {
    // A deterministic spread: distance, a 3 x 3 pattern of shifts towards the image's corners
    // and edges, tilts alternating about both axes.
    const double d =
        o.min_distance_m + (o.max_distance_m - o.min_distance_m) * ((i * 7) % 10) / 9.0;
    const int cell = i % 9;
    const double sx = (cell % 3 - 1), sy = (cell / 3 - 1);
    // Shift so that the board's outer corners reach about 90 % of the half field of view.
    const double cx = sx * std::max(0.0, 0.9 * half_u * d - 0.5 * w * 0.8);
    const double cy = sy * std::max(0.0, 0.9 * half_v * d - 0.5 * h * 0.8);
    const double tilt_x = (i % 2 ? 1 : -1) * (0.15 + 0.35 * ((i * 5) % 7) / 6.0);
    const double tilt_y = (i % 3 ? 1 : -1) * (0.10 + 0.30 * ((i * 3) % 5) / 4.0);
    const Eigen::Matrix3d R = geometry::rot_x(tilt_x) * geometry::rot_y(tilt_y);
    // The board in the camera's optical frame (world = optical frame): squares of 32 texels and
    // a white border of one square, which findChessboardCorners needs.
    sim::World world;
    const int t = world.add_texture(sim::make_checkerboard_texture(o.cols + 1, o.rows + 1, 32, 32));
    world.add_plane({cx, cy, d}, R * Eigen::Vector3d(0, 0, -1), R * Eigen::Vector3d(0, -1, 0), w, h,
                    t);
    cv::Mat img;
    renderer.render(world, Eigen::Isometry3d::Identity(), img, &rng);
    images.push_back(img);
  }
  return images;
}

}  // namespace visnav::systems
