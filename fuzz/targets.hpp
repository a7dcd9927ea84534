#pragma once
// What each libFuzzer harness (fuzz_<name>.cpp) feeds its bytes to, shared with the regression
// test (tests/runtime/fuzz_regression_test.cpp) that replays the inputs kept in fuzz/regressions/.
// Bad input may only end in visnav::Error: any other exception escapes to libFuzzer and counts
// as a crash, as do the sanitizers' reports. The readers that take a path get the bytes written
// to a per-process temporary file.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "visnav/camera/calibration.hpp"
#include "visnav/camera/calibration_io.hpp"
#include "visnav/core/config.hpp"
#include "visnav/core/error.hpp"
#include "visnav/io/camera_sources.hpp"
#include "visnav/io/csv.hpp"
#include "visnav/mapping/map_file.hpp"
#include "visnav/mapping/visual_map.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/two_view_report.hpp"

namespace visnav::fuzz {

/// A path under a temporary folder unique to this process, with the given file name.
inline std::string temp_path(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("visnav-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// Writes `bytes` to `path` (truncating it) and returns the path.
inline const std::string& write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// The scenario loader: what `visnav run FILE` does with the file's text.
inline void scenario(const std::string& bytes) {
  runtime::parse_scenario(ConfigNode::load_string(bytes, "fuzz.yaml"));
}

/// The calibration readers: OpenCV FileStorage YAML / XML or ROS camera_info (detected from the
/// first bytes), then the stereo reader. Throws the first reader's Error after trying both.
inline void calibration(const std::string& bytes) {
  static const std::string path = temp_path("calibration.yaml");
  write_file(path, bytes);
  std::string first;
  try {
    camera::read_calibration(path);
  } catch (const Error& e) {
    first = e.what();
  }
  try {
    camera::read_stereo_calibration(path);
  } catch (const Error&) {
    if (!first.empty()) throw Error(first);
  }
}

/// vision::read_pfm.
inline void pfm(const std::string& bytes) {
  static const std::string path = temp_path("disparity.pfm");
  vision::read_pfm(write_file(path, bytes));
}

/// The CSV reader (io::read_csv and numbers() of every column), then the frames.csv replay of
/// io::ImageFolderCamera: the bytes are the frames.csv of a folder holding one small image,
/// a.png, that valid rows can name.
inline void frames_csv(const std::string& bytes) {
  static const std::string csv = [] {
    const std::string p = temp_path("frames.csv");
    const std::filesystem::path dir = std::filesystem::path(p).parent_path();
    cv::imwrite((dir / "a.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 20, 30)));
    return p;
  }();
  write_file(csv, bytes);
  std::string first;
  try {
    const io::CsvTable t = io::read_csv(csv);
    for (const auto& name : t.header) {
      try {
        t.numbers(name);
      } catch (const Error&) {  // a text column (file names): expected
      }
    }
  } catch (const Error& e) {
    first = e.what();
  }
  io::ImageFolderCamera camera(std::filesystem::path(csv).parent_path().string());
  for (int i = 0; i < 4 && camera.grab(); ++i) {
  }
  if (!first.empty()) throw Error(first);
}

/// The CLI's image inputs (`visnav epipolar`, `stereo`, `drive` read them with
/// vision::read_colour_image). The decoders are OpenCV's; ours are the checks around them.
inline void image(const std::string& bytes) {
  static const std::string path = temp_path("image.png");
  vision::read_colour_image(write_file(path, bytes));
}

/// The occupancy-map reader (`visnav plan --map`, ROS map_server YAML): the bytes are the YAML
/// of a folder holding one small map image, map.pgm, that valid files can name.
inline void ros_map(const std::string& bytes) {
  static const std::string yaml = [] {
    const std::string p = temp_path("map.yaml");
    cv::Mat img(12, 16, CV_8U, cv::Scalar(254));
    img(cv::Rect(4, 3, 5, 4)).setTo(0);
    cv::imwrite((std::filesystem::path(p).parent_path() / "map.pgm").string(), img);
    return p;
  }();
  mapping::read_ros_map(write_file(yaml, bytes));
}

/// The visual-map reader (`perception.map` of the visual-map system; OpenCV FileStorage).
inline void visual_map(const std::string& bytes) {
  static const std::string path = temp_path("visual-map.yaml");
  mapping::load_visual_map(write_file(path, bytes));
}

}  // namespace visnav::fuzz
