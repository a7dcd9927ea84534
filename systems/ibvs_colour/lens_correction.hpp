#pragma once
// Lens distortion corrected from a `visnav calibrate` file, as the colour-target report's
// pipeline did (its section 2.3: Zhang's calibration, then every frame undistorted before
// segmenting). The simulator renders with the scenario's true camera (`camera.distortion`); the
// system sees only undistorted frames and the calibrated intrinsics, as `visnav drive --calib`
// does on a real camera. Also renders the chessboard views that such a file is made from.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "systems/runtime_names.hpp"
#include "visnav/camera/calibration_io.hpp"
#include "visnav/camera/frame.hpp"

namespace visnav::systems {

/// A file named in a scenario: absolute paths as they are, relative ones from the scenario
/// file's folder. A built-in scenario (embedded, no folder) names its files from the repository's
/// scenarios/ folder, e.g. `../data/calibration/colour-webcam.yaml`: any path ending in
/// data/calibration/NAME.yaml that is not on disk is read from the copy embedded in the binary,
/// so built-ins, and scenario files written from them elsewhere, run from any directory.
camera::CameraCalibration read_scenario_calibration(const Scenario& scenario,
                                                    const std::string& path);

/// The correction a pipeline applies; without a calibration it changes nothing (the system then
/// uses the scenario's own camera model, the simulator's truth).
class LensCorrection {
 public:
  LensCorrection() = default;
  /// visnav::Error if the calibration's image size differs from `camera`'s (`source` names the
  /// file in the message).
  LensCorrection(const std::optional<camera::CameraCalibration>& calibration,
                 const CameraConfig& camera, const std::string& source = "");

  bool active() const { return calibration_.has_value(); }
  /// The scenario as the system sees it: camera = the calibrated K without distortion.
  Scenario system_scenario(const Scenario& scenario) const;
  /// The camera model of the frames the system sees (`truth` when inactive).
  camera::PinholeCamera system_camera(const camera::PinholeCamera& truth) const;
  /// Undistorts one image (the goal image) exactly as wrap()'s frames are.
  cv::Mat undistort(const cv::Mat& image) const;
  /// A source whose frames are undistorted with maps built once (`source` itself when inactive).
  std::unique_ptr<camera::CameraSource> wrap(std::unique_ptr<camera::CameraSource> source) const;

 private:
  std::optional<camera::CameraCalibration> calibration_;
};

struct ChessboardViewOptions {
  // Few large squares: at 320x240 cornerSubPix's 23 x 23 px window (visnav calibrate's, as
  // OpenCV's sample) needs squares of about 25 px.
  int cols = 6;            ///< inner corners per row
  int rows = 4;            ///< inner corners per column
  double square_m = 0.07;  ///< side of one square
  double min_distance_m = 0.6, max_distance_m = 0.9;
  int views = 20;
  std::uint64_t seed = 1;  ///< pixel noise
};

/// Chessboard images rendered with the scenario's true camera (size, intrinsics, distortion,
/// supersampling, noise): the board at min..max_distance_m, shifted to reach the image's corners
/// and tilted by up to 30 deg, for `visnav calibrate --board COLSxROWS --square M`.
std::vector<cv::Mat> render_chessboard_views(const Scenario& scenario,
                                             const ChessboardViewOptions& options = {});

}  // namespace visnav::systems
