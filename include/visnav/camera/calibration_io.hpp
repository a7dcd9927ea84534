#pragma once
// Reading and writing single-camera calibrations in the two formats found in the wild:
//  - OpenCV FileStorage (YAML with the "%YAML:1.0" header, or XML), as written by OpenCV's
//    calibration samples: camera_matrix, distortion_coefficients, image_width, image_height.
//  - ROS camera_info YAML (camera_calibration_parsers): image_width, image_height, camera_name,
//    camera_matrix {rows, cols, data}, distortion_model, distortion_coefficients,
//    rectification_matrix, projection_matrix.
// Every problem (unreadable file, missing field, wrong matrix size, NaN, unsupported model) is a
// visnav::Error naming the file and the field.
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"

namespace visnav::camera {

struct CameraCalibration {
  Intrinsics intrinsics;
  Distortion distortion;
  std::string camera_name;  ///< optional; empty when the file has none
};

enum class CalibrationFormat { kOpenCvYaml, kOpenCvXml, kRosCameraInfo };

/// Detects the format from the file's first bytes: "%YAML:1.0" -> OpenCV YAML, "<?xml" or
/// "<opencv_storage>" -> OpenCV XML, anything else -> ROS camera_info YAML.
CalibrationFormat detect_calibration_format(const std::string& path);

/// Reads either format (see detect_calibration_format()). Distortion coefficients may have 4, 5
/// or 8 entries; we keep the 5 of plumb_bob, so 8-entry files must have zero rational terms
/// (k4, k5, k6). The camera matrix must be a 3x3 [fx 0 cx; 0 fy cy; 0 0 1] (no skew).
CameraCalibration read_calibration(const std::string& path);

/// The calibration of a ROS camera_info's fields (a file's, or a sensor_msgs/CameraInfo's): K
/// row-major 3x3, D for distortion_model plumb_bob (4 or 5) or rational_polynomial (8, zero
/// rational terms), checked as read_calibration() checks a file; errors name `where`.
CameraCalibration calibration_from_camera_info(const std::string& where,
                                               const std::vector<double>& K,
                                               const std::vector<double>& D,
                                               const std::string& model, int width, int height,
                                               std::string camera_name = "");

/// OpenCV FileStorage; YAML for .yml / .yaml, XML for .xml (any other extension is an error).
void write_opencv_calibration(const std::string& path, const CameraCalibration& calibration);

/// ROS camera_info YAML with distortion_model plumb_bob, identity rectification and
/// projection_matrix = [K | 0] (a monocular camera).
void write_ros_camera_info(const std::string& path, const CameraCalibration& calibration);

}  // namespace visnav::camera
