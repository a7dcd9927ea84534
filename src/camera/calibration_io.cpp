#include "visnav/camera/calibration_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <vector>

#include "opencv_matrix.hpp"
#include "visnav/camera/file_storage.hpp"
#include "visnav/core/config.hpp"
#include "visnav/core/error.hpp"

namespace visnav::camera {
namespace {

void require_readable(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail("{}: no such calibration file", path);
  if (std::filesystem::is_directory(path, ec))
    fail("{}: is a directory, expected a calibration file", path);
  std::ifstream in(path);
  if (!in) fail("{}: calibration file cannot be read", path);
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Checks and converts the raw fields common to both formats. `K` is row-major 3x3.
CameraCalibration assemble(const std::string& path, const std::vector<double>& K,
                           const std::vector<double>& d, int width, int height,
                           std::string camera_name) {
  for (std::size_t i = 0; i < K.size(); ++i)
    require(std::isfinite(K[i]), "{}: 'camera_matrix' entry ({}, {}) is not finite ({})", path,
            i / 3, i % 3, K[i]);
  for (std::size_t i = 0; i < d.size(); ++i)
    require(std::isfinite(d[i]), "{}: 'distortion_coefficients' entry {} is not finite ({})", path,
            i, d[i]);
  // A camera matrix must be [fx s cx; 0 fy cy; 0 0 1]; we model no skew.
  require(K[3] == 0.0 && K[6] == 0.0 && K[7] == 0.0 && std::abs(K[8] - 1.0) < 1e-12,
          "{}: 'camera_matrix' must have the form [fx 0 cx; 0 fy cy; 0 0 1], got bottom rows "
          "[{} {} {}; {} {} {}]",
          path, K[3], K[4], K[5], K[6], K[7], K[8]);
  require(std::abs(K[1]) <= 1e-9 * std::abs(K[0]),
          "{}: 'camera_matrix' has skew {} (entry (0, 1)); skewed cameras are not supported", path,
          K[1]);
  require(d.size() == 4 || d.size() == 5 || d.size() == 8,
          "{}: 'distortion_coefficients' has {} entries, expected 4 (k1 k2 p1 p2), 5 (plumb_bob: "
          "k1 k2 p1 p2 k3) or 8 (rational: ... k4 k5 k6)",
          path, d.size());
  if (d.size() == 8)
    require(d[5] == 0.0 && d[6] == 0.0 && d[7] == 0.0,
            "{}: 'distortion_coefficients' has nonzero rational terms k4={} k5={} k6={}; only the "
            "5-coefficient plumb_bob model is supported",
            path, d[5], d[6], d[7]);

  CameraCalibration c;
  c.intrinsics = Intrinsics{K[0], K[4], K[2], K[5], width, height};
  for (std::size_t i = 0; i < std::min<std::size_t>(5, d.size()); ++i) c.distortion.k[i] = d[i];
  c.camera_name = std::move(camera_name);
  try {
    c.intrinsics.validate();
  } catch (const Error& e) {
    fail("{}: 'camera_matrix' / 'image_width' / 'image_height': {}", path, e.what());
  }
  return c;
}

// ---- OpenCV FileStorage -------------------------------------------------------------------------

}  // namespace

void detail::check_opencv_matrix_node(const cv::FileNode& n, const std::string& path,
                                      const char* key) {
  if (!n.isMap()) fail("{}: field '{}' must be an opencv-matrix (rows, cols, dt, data)", path, key);
  for (const char* dim : {"rows", "cols"}) {
    const cv::FileNode d = n[dim];
    if (!d.isInt() || static_cast<int>(d) < 1 || static_cast<int>(d) > 64)
      fail("{}: field '{}.{}' must be an integer in 1..64", path, key, dim);
  }
  if (!n["data"].isSeq()) fail("{}: field '{}.data' must be a list of numbers", path, key);
}

namespace {

int read_cv_int(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) fail("{}: missing required field '{}'", path, key);
  if (!n.isInt()) fail("{}: field '{}' must be an integer", path, key);
  return static_cast<int>(n);
}

}  // namespace

cv::Mat detail::read_opencv_matrix(const cv::FileStorage& fs, const std::string& path,
                                   const char* key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) fail("{}: missing required field '{}'", path, key);
  detail::check_opencv_matrix_node(n, path, key);
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception& e) {
    fail("{}: field '{}' is not a valid opencv-matrix: {}", path, key, e.msg);
  } catch (const std::exception& e) {
    fail("{}: field '{}' is not a valid opencv-matrix: {}", path, key, e.what());
  }
  if (m.empty())
    fail("{}: field '{}' is not a valid opencv-matrix (rows, cols, dt, data)", path, key);
  if (m.channels() != 1) fail("{}: field '{}' must have one channel", path, key);
  cv::Mat out;
  m.convertTo(out, CV_64F);
  return out;
}

namespace {

CameraCalibration read_opencv(const std::string& path) {
  const cv::FileStorage fs = open_file_storage(path, "an OpenCV calibration");
  const int width = read_cv_int(fs, path, "image_width");
  const int height = read_cv_int(fs, path, "image_height");
  const cv::Mat K = detail::read_opencv_matrix(fs, path, "camera_matrix");
  if (K.rows != 3 || K.cols != 3)
    fail("{}: field 'camera_matrix' is {}x{}, expected 3x3", path, K.rows, K.cols);
  const cv::Mat D = detail::read_opencv_matrix(fs, path, "distortion_coefficients");
  if (D.rows != 1 && D.cols != 1)
    fail("{}: field 'distortion_coefficients' is {}x{}, expected a vector", path, D.rows, D.cols);
  std::string name;
  const cv::FileNode name_node = fs["camera_name"];
  if (name_node.isString()) name = static_cast<std::string>(name_node);
  std::vector<double> k(K.begin<double>(), K.end<double>());
  std::vector<double> d(D.begin<double>(), D.end<double>());
  return assemble(path, k, d, width, height, std::move(name));
}

// ---- ROS camera_info ----------------------------------------------------------------------------

// A {rows, cols, data} matrix of the expected size; returns data row-major.
std::vector<double> read_ros_matrix(const ConfigNode& root, const std::string& key, int rows,
                                    int cols, bool size_flexible = false) {
  if (!root.has(key)) fail("{}: missing required field '{}'", root.file(), key);
  const ConfigNode m = root.child(key);
  if (!m.is_map()) fail("{}: field '{}' must be a map with rows, cols and data", m.where(), key);
  const int r = m.require<int>("rows");
  const int c = m.require<int>("cols");
  if (!size_flexible && (r != rows || c != cols))
    fail("{}: field '{}' is {}x{}, expected {}x{}", m.where(), key, r, c, rows, cols);
  if (r < 0 || c < 0 || r > 64 || c > 64)
    fail("{}: field '{}' has an impossible size {}x{}", m.where(), key, r, c);
  if (!m.has("data")) fail("{}: missing required field '{}.data'", m.where(), key);
  const YAML::Node data = m.yaml()["data"];
  if (!data.IsSequence() || data.size() != static_cast<std::size_t>(r * c))
    fail("{}: field '{}.data' must be a list of {} numbers (rows x cols)", m.where("data"), key,
         r * c);
  std::vector<double> out;
  for (std::size_t i = 0; i < data.size(); ++i) {
    double v;
    try {
      v = data[i].as<double>();
    } catch (const YAML::Exception&) {
      fail("{}: field '{}.data' entry {} is not a number", m.where("data"), key, i);
    }
    if (!std::isfinite(v))
      fail("{}: field '{}.data' entry {} is not finite ({})", m.where("data"), key, i, v);
    out.push_back(v);
  }
  return out;
}

CameraCalibration read_ros(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  if (!root.has("image_width")) fail("{}: missing required field 'image_width'", path);
  if (!root.has("image_height")) fail("{}: missing required field 'image_height'", path);
  const int width = root.require<int>("image_width");
  const int height = root.require<int>("image_height");
  const std::string name = root.get<std::string>("camera_name", "");
  const std::vector<double> K = read_ros_matrix(root, "camera_matrix", 3, 3);
  std::vector<double> d = read_ros_matrix(root, "distortion_coefficients", 1, 0, true);
  const ConfigNode dc = root.child("distortion_coefficients");
  if (dc.require<int>("rows") != 1 && dc.require<int>("cols") != 1)
    fail("{}: field 'distortion_coefficients' must be a vector (rows: 1 or cols: 1)", dc.where());
  // Monocular files carry these too; we check them when present but keep only K and D.
  if (root.has("rectification_matrix")) read_ros_matrix(root, "rectification_matrix", 3, 3);
  if (root.has("projection_matrix")) read_ros_matrix(root, "projection_matrix", 3, 4);
  return calibration_from_camera_info(path, K, d,
                                      root.get<std::string>("distortion_model", "plumb_bob"),
                                      width, height, name);
}

}  // namespace

CameraCalibration calibration_from_camera_info(const std::string& where,
                                               const std::vector<double>& K,
                                               const std::vector<double>& d,
                                               const std::string& model, int width, int height,
                                               std::string camera_name) {
  require(K.size() == 9, "{}: 'camera_matrix' has {} entries, expected 9 (3x3)", where, K.size());
  if (model != "plumb_bob" && model != "rational_polynomial")
    fail(
        "{}: field 'distortion_model' is '{}', only plumb_bob (or rational_polynomial with zero "
        "rational terms) is supported",
        where, model);
  if (model == "plumb_bob" && d.size() != 5 && d.size() != 4)
    fail("{}: field 'distortion_coefficients' has {} entries, plumb_bob needs 5", where, d.size());
  if (model == "rational_polynomial" && d.size() != 8)
    fail("{}: field 'distortion_coefficients' has {} entries, rational_polynomial needs 8", where,
         d.size());
  return assemble(where, K, d, width, height, std::move(camera_name));
}

CalibrationFormat detect_calibration_format(const std::string& path) {
  require_readable(path);
  std::ifstream in(path, std::ios::binary);
  std::string head(256, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::size_t i = 0;
  if (head.rfind("\xEF\xBB\xBF", 0) == 0) i = 3;  // UTF-8 byte order mark
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  const std::string_view h = std::string_view(head).substr(i);
  if (h.starts_with("%YAML:1.")) return CalibrationFormat::kOpenCvYaml;
  if (h.starts_with("<?xml") || h.starts_with("<opencv_storage"))
    return CalibrationFormat::kOpenCvXml;
  return CalibrationFormat::kRosCameraInfo;
}

CameraCalibration read_calibration(const std::string& path) {
  switch (detect_calibration_format(path)) {
    case CalibrationFormat::kOpenCvYaml:
    case CalibrationFormat::kOpenCvXml:
      return read_opencv(path);
    case CalibrationFormat::kRosCameraInfo:
      return read_ros(path);
  }
  fail("{}: unknown calibration format", path);
}

void write_opencv_calibration(const std::string& path, const CameraCalibration& c) {
  const std::string ext = lower_extension(path);
  if (ext != ".yml" && ext != ".yaml" && ext != ".xml")
    fail("{}: OpenCV calibration files must end in .yml, .yaml or .xml", path);
  c.intrinsics.validate();
  cv::FileStorage fs;
  try {
    // The explicit format flag makes ".yaml" and ".yml" equivalent whatever OpenCV's guess.
    const int format = ext == ".xml" ? cv::FileStorage::FORMAT_XML : cv::FileStorage::FORMAT_YAML;
    if (!fs.open(path, cv::FileStorage::WRITE | format))
      fail("{}: cannot be opened for writing", path);
    fs << "image_width" << c.intrinsics.width;
    fs << "image_height" << c.intrinsics.height;
    if (!c.camera_name.empty()) fs << "camera_name" << c.camera_name;
    cv::Mat K(3, 3, CV_64F);
    const Eigen::Matrix3d Ke = c.intrinsics.matrix();
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) K.at<double>(r, col) = Ke(r, col);
    fs << "camera_matrix" << K;
    cv::Mat D(5, 1, CV_64F);
    for (int i = 0; i < 5; ++i) D.at<double>(i) = c.distortion.k[static_cast<std::size_t>(i)];
    fs << "distortion_coefficients" << D;
    fs.release();
  } catch (const cv::Exception& e) {
    fail("{}: writing the calibration failed: {}", path, e.msg);
  }
}

void write_ros_camera_info(const std::string& path, const CameraCalibration& c) {
  c.intrinsics.validate();
  const Intrinsics& K = c.intrinsics;
  auto matrix = [](YAML::Emitter& out, const char* key, int rows, int cols,
                   const std::vector<double>& data) {
    out << YAML::Key << key << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "rows" << YAML::Value << rows;
    out << YAML::Key << "cols" << YAML::Value << cols;
    out << YAML::Key << "data" << YAML::Value << YAML::Flow << data;
    out << YAML::EndMap;
  };
  YAML::Emitter out;
  out.SetDoublePrecision(17);  // exact round trip of doubles
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << K.width;
  out << YAML::Key << "image_height" << YAML::Value << K.height;
  out << YAML::Key << "camera_name" << YAML::Value << c.camera_name;
  matrix(out, "camera_matrix", 3, 3, {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1});
  out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  matrix(out, "distortion_coefficients", 1, 5,
         std::vector<double>(c.distortion.k.begin(), c.distortion.k.end()));
  matrix(out, "rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  matrix(out, "projection_matrix", 3, 4, {K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0});
  out << YAML::EndMap;
  if (!out.good()) fail("{}: YAML emitter failed: {}", path, out.GetLastError());
  std::ofstream f(path);
  if (!f) fail("{}: cannot be opened for writing", path);
  f << out.c_str() << "\n";
  if (!f) fail("{}: writing failed", path);
}

}  // namespace visnav::camera
