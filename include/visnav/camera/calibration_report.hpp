#pragma once
// Single-camera chessboard calibration from the user's arguments to its JSON summary: the one
// code path behind `visnav calibrate` and the Python binding visnav.calibrate().
#include <nlohmann/json.hpp>

#include "visnav/camera/calibration.hpp"

namespace visnav::camera {

/// Calibration options for a board (validated: throws visnav::Error naming a bad size/square).
CalibrationOptions calibration_options(const BoardSpec& board, bool fix_aspect_ratio);

/// The summary `visnav calibrate --json` prints: rms_px, views_used, views (image, found, used,
/// rms_px), width, height, fx, fy, cx, cy, distortion (k1 k2 p1 p2 k3).
nlohmann::json calibration_json(const CalibrationResult& result);

}  // namespace visnav::camera
