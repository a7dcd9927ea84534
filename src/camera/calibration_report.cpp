#include "visnav/camera/calibration_report.hpp"

namespace visnav::camera {

CalibrationOptions calibration_options(const BoardSpec& board, bool fix_aspect_ratio) {
  board.validate();
  CalibrationOptions o;
  o.board = board;
  o.fix_aspect_ratio = fix_aspect_ratio;
  return o;
}

nlohmann::json calibration_json(const CalibrationResult& r) {
  const auto& K = r.calibration.intrinsics;
  nlohmann::json views = nlohmann::json::array();
  for (const auto& v : r.views)
    views.push_back({{"image", v.name}, {"found", v.found}, {"used", v.used},
                     {"rms_px", v.rms_px}});
  return {{"rms_px", r.rms_px},
          {"views_used", r.views_used},
          {"views", views},
          {"width", K.width},
          {"height", K.height},
          {"fx", K.fx},
          {"fy", K.fy},
          {"cx", K.cx},
          {"cy", K.cy},
          {"distortion", r.calibration.distortion.k}};
}

}  // namespace visnav::camera
