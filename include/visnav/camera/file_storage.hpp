#pragma once
// The one way visnav opens an OpenCV FileStorage file (YAML or XML) for reading: the calibration
// readers and the visual map reader go through it.
#include <opencv2/core.hpp>
#include <string>

namespace visnav::camera {

/// Opens `path` for reading, its top level checked to be a map. Every failure is a
/// visnav::Error "<path>: ..." naming `what` (e.g. "an OpenCV calibration", "a visual map").
///
/// Before OpenCV parses a YAML file, its layout is checked (check_file_storage_layout()):
/// OpenCV 4.6's YAML parser never returns on some files whose top level is indented, e.g.
/// "%YAML:1.0\n--- p: 0\ns:\n  - 1\n" (found by fuzz_visual_map), so those are refused.
cv::FileStorage open_file_storage(const std::string& path, const std::string& what);

/// visnav::Error naming `path` and the line if `text` holds a NUL byte, or unless every YAML
/// document in it starts its top level in column 1 of a line of its own: no content after a
/// "---" or "..." marker, and the first line of content not indented. OpenCV writes files this
/// way; the check is what keeps its parser from looping (fuzz_visual_map and fuzz_calibration
/// found both kinds). The layout of XML and JSON files (first character '<' or '{') is not
/// checked.
void check_file_storage_layout(const std::string& text, const std::string& path);

/// OpenCV's own description of an error, on one line (its `msg` spans lines and repeats the
/// source location).
std::string opencv_reason(const cv::Exception& e);

}  // namespace visnav::camera
