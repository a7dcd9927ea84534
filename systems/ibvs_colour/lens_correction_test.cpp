// The colour scenarios' lens correction: the committed calibration (made by
// scripts/make-colour-calibration from rendered chessboards) is close to the simulator's true
// camera; undistorting with it removes the corner bias that the distortion puts into the colour
// target's corners (a pinhole model without distortion keeps it); bad files are errors.
#include "systems/ibvs_colour/lens_correction.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "systems/ibvs_colour/ibvs_colour.hpp"
#include "visnav/camera/calibration.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/vision/colour_target.hpp"

using namespace visnav;

namespace {

const std::string kScenario = std::string(VISNAV_SOURCE_DIR) + "/scenarios/ibvs-colour-left.yaml";

systems::Scenario load(std::vector<std::string> overrides = {}) {
  return systems::load_scenario(kScenario, overrides);
}

camera::CameraCalibration committed() {
  return systems::system_config<systems::IbvsConfig>(load()).perception.calibration.value();
}

struct ModelDifference {
  double max_px = 0.0, rms_px = 0.0;
};

/// Pixel distance, over a grid of the image, between where two camera models put the same ray
/// (the undistorted normalised point of `a` at each pixel, projected by `b`).
ModelDifference model_difference(const camera::PinholeCamera& a, const camera::PinholeCamera& b) {
  ModelDifference d;
  int n = 0;
  for (int v = 0; v < a.height(); v += 8)
    for (int u = 0; u < a.width(); u += 8) {
      const Eigen::Vector2d px(u, v);
      const double e = (b.normalized_to_pixel(a.pixel_to_normalized(px)) - px).norm();
      d.max_px = std::max(d.max_px, e);
      d.rms_px += e * e;
      ++n;
    }
  d.rms_px = std::sqrt(d.rms_px / n);
  return d;
}

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST(LensCorrection, CommittedCalibrationIsCloseToTheTrueCamera) {
  const systems::Scenario s = load();
  ASSERT_FALSE(s.camera.distortion.is_zero());  // the scenarios' camera is distorted
  const camera::CameraCalibration c = committed();
  const camera::Intrinsics& t = s.camera.intrinsics;
  EXPECT_NEAR(c.intrinsics.fx, t.fx, 0.005 * t.fx);
  EXPECT_NEAR(c.intrinsics.fy, t.fy, 0.005 * t.fy);
  EXPECT_NEAR(c.intrinsics.cx, t.cx, 1.0);
  EXPECT_NEAR(c.intrinsics.cy, t.cy, 1.0);
  EXPECT_NEAR(c.distortion.k[0], s.camera.distortion.k[0], 0.01);
  EXPECT_NEAR(c.distortion.k[1], s.camera.distortion.k[1], 0.02);
  const camera::PinholeCamera truth(t, s.camera.distortion);
  const ModelDifference calibrated = model_difference(truth, {c.intrinsics, c.distortion});
  const ModelDifference pinhole = model_difference(truth, camera::PinholeCamera(t));
  std::printf(
      "calibrated model vs truth: RMS %.3f px, max %.3f px; distortion ignored: RMS %.2f "
      "px, max %.2f px\n",
      calibrated.rms_px, calibrated.max_px, pinhole.rms_px, pinhole.max_px);
  // The largest differences are in the image's extreme corners, which no board reached.
  EXPECT_LT(calibrated.rms_px, 0.5);
  EXPECT_LT(calibrated.max_px, 1.2);
  EXPECT_GT(pinhole.rms_px, 5.0);  // control: the distortion is large enough to matter
}

TEST(LensCorrection, RecalibratingRenderedBoardsRecoversTheCamera) {
  // What scripts/make-colour-calibration does, on half its 40 views: the file is reproducible.
  systems::ChessboardViewOptions o;
  o.views = 20;
  const std::vector<cv::Mat> views = systems::render_chessboard_views(load(), o);
  std::vector<cv::Mat> grey(views.size());
  for (std::size_t i = 0; i < views.size(); ++i)
    cv::cvtColor(views[i], grey[i], cv::COLOR_BGR2GRAY);
  camera::CalibrationOptions co;
  co.board = camera::parse_board("6x4", 0.07);
  co.fix_k3 = true;
  const camera::CalibrationResult r =
      camera::calibrate_camera(grey, std::vector<std::string>(grey.size(), "view"), co);
  EXPECT_GE(r.views_used, 18);
  EXPECT_LT(r.rms_px, 0.15);
  const systems::Scenario s = load();
  const ModelDifference d = model_difference({s.camera.intrinsics, s.camera.distortion},
                                             {r.calibration.intrinsics, r.calibration.distortion});
  std::printf("20-view calibration vs truth: RMS %.3f px, max %.3f px\n", d.rms_px, d.max_px);
  EXPECT_LT(d.rms_px, 0.8);
  EXPECT_LT(d.max_px, 1.2);
}

TEST(LensCorrection, UndistortingRemovesTheCornerBias) {
  // The target off the optical axis, where barrel distortion moves it most: its corners, turned
  // into normalised coordinates by the system's camera model, against the true ones.
  const systems::Scenario s = load();
  const camera::CameraCalibration calib = committed();
  const sim::World world = systems::build_world(s.world);
  const sim::Poster& poster = world.posters().front();
  const camera::PinholeCamera truth(s.camera.intrinsics, s.camera.distortion);
  sim::Renderer renderer(truth, systems::render_options(s.camera));
  const systems::LensCorrection lens(calib, s.camera);
  const systems::LensCorrection none;
  const camera::PinholeCamera corrected = lens.system_camera(truth);
  const camera::PinholeCamera pinhole(s.camera.intrinsics);  // distortion ignored
  double worst_corrected = 0.0, mean_corrected = 0.0, mean_pinhole = 0.0;
  int n = 0;
  // Robot poses from which the poster at (3, 0.9) is seen left or right of the centre.
  for (const geometry::Pose2 robot :
       {geometry::Pose2{0.0, 0.0, 0.0}, geometry::Pose2{0.0, 0.0, 0.5},
        geometry::Pose2{1.0, 0.4, 0.05}, geometry::Pose2{1.0, 0.4, 0.6},
        geometry::Pose2{0.5, 0.0, 0.2}}) {
    const Eigen::Isometry3d world_T_camera =
        geometry::to_isometry(robot) * s.camera.mount.robot_T_camera();
    cv::Mat raw;
    Rng rng(5);
    renderer.render(world, world_T_camera, raw, &rng);
    const vision::ColourTargetResult a = vision::detect_colour_target(lens.undistort(raw));
    const vision::ColourTargetResult b = vision::detect_colour_target(none.undistort(raw));
    ASSERT_TRUE(a.found && b.found) << a.status << " / " << b.status << " at " << robot.x << ", "
                                    << robot.y << ", " << robot.theta;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p = world_T_camera.inverse() * poster.corners[k];
      const Eigen::Vector2d xn = p.head<2>() / p.z();
      const double fx = s.camera.intrinsics.fx;
      const double e = fx * (corrected.pixel_to_normalized(a.corners[k]) - xn).norm();
      worst_corrected = std::max(worst_corrected, e);
      mean_corrected += e;
      mean_pinhole += fx * (pinhole.pixel_to_normalized(b.corners[k]) - xn).norm();
      ++n;
    }
  }
  mean_corrected /= n;
  mean_pinhole /= n;
  std::printf(
      "corner error (pixels at fx): undistorted mean %.3f, max %.3f; distortion ignored "
      "mean %.2f\n",
      mean_corrected, worst_corrected, mean_pinhole);
  EXPECT_LT(mean_corrected, 0.4);
  EXPECT_LT(worst_corrected, 0.8);
  EXPECT_GT(mean_pinhole, 3.0 * mean_corrected);  // control: ignoring the lens biases them
}

TEST(LensCorrection, BadFilesAreOneLineErrors) {
  // A calibration of another camera (640x480) and a corrupt file: visnav::Error (exit 2).
  camera::CameraCalibration other = committed();
  other.intrinsics = other.intrinsics.scaled(640, 480);
  const std::string other_path =
      (std::filesystem::temp_directory_path() / "visnav-lens-other.yaml").string();
  camera::write_opencv_calibration(other_path, other);
  try {
    load({"perception.calibration=" + other_path});
    FAIL() << "a 640x480 calibration was accepted for a 320x240 camera";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  const std::string corrupt =
      write_file("visnav-lens-corrupt.yaml", "%YAML:1.0\n---\nimage_width: [\n");
  EXPECT_THROW(load({"perception.calibration=" + corrupt}), Error);
  EXPECT_THROW(load({"perception.calibration=/nonexistent/calib.yaml"}), Error);
  EXPECT_THROW(load({"perception.calibration=/dev/zero"}), Error);  // never a hang
  // An empty name: no correction (the system uses the true camera).
  EXPECT_FALSE(systems::system_config<systems::IbvsConfig>(load({"perception.calibration="}))
                   .perception.calibration.has_value());
}

TEST(LensCorrection, BuiltInScenariosUseTheEmbeddedFile) {
  const systems::Scenario s = systems::load_scenario("ibvs-colour-left", {});
  const auto& c = systems::system_config<systems::IbvsConfig>(s).perception.calibration;
  ASSERT_TRUE(c.has_value());
  EXPECT_DOUBLE_EQ(c->intrinsics.fx, committed().intrinsics.fx);
}
