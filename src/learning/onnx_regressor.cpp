#include "visnav/learning/onnx_regressor.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <regex>

#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/learning/servo_data.hpp"

namespace visnav::learning {
namespace {

/// OpenCV's error text on one line, without its source locations ("OpenCV(4.6.0) file:line:
/// error: (-2:...)", "in function '...'") and the "> " of nested errors.
std::string cv_reason(const cv::Exception& e, const std::string& path, std::size_t max_size) {
  std::string s = e.err.empty() ? e.what() : e.err;
  if (const auto at = s.find(": " + path); at != std::string::npos) s.erase(at, path.size() + 2);
  s = std::regex_replace(s, std::regex(R"(OpenCV\([^)]*\) \S+:\d+: error: \([^)]*\) ?)"), "");
  s = std::regex_replace(s, std::regex(R"( ?in function '[^']*')"), "");
  s = std::regex_replace(s, std::regex(R"((^|\n)[> ]*)"), " ");
  s = std::regex_replace(s, std::regex(R"(\s+)"), " ");
  s.erase(0, s.find_first_not_of(' '));
  s.erase(s.find_last_not_of(' ') + 1);
  if (s.size() > max_size) s = s.substr(0, max_size - 3) + "...";
  return s;
}

/// Silences OpenCV's own log lines (the importer prints an [ERROR] line before it throws) while
/// alive: the error reaches the user once, as our one-line visnav::Error.
class QuietOpenCv {
 public:
  QuietOpenCv() : level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(level_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel level_;
};

}  // namespace

struct OnnxGoalRegressor::Impl {
  cv::dnn::Net net;
  std::mutex mutex;  // Net::forward changes the net's buffers: one forward at a time
  // Not braces: cv::Mat{1, 24, CV_32F} is the initializer-list constructor (a 3 x 1 matrix).
  cv::Mat input = cv::Mat(1, kServoInputs, CV_32F);
};

OnnxGoalRegressor::OnnxGoalRegressor(const std::string& path)
    : impl_(std::make_unique<Impl>()), path_(path) {
  require(std::filesystem::is_regular_file(path), "cannot read ONNX model '{}': no such file",
          path);
  {
    const QuietOpenCv quiet;
    try {
      impl_->net = cv::dnn::readNetFromONNX(path);
    } catch (const cv::Exception& e) {
      // A parsed file that fails in a node is an operator (or a type) OpenCV 4.6 does not read.
      const std::string reason = cv_reason(e, path, 200);
      const bool parsed = reason.rfind("Failed to parse", 0) == std::string::npos &&
                          reason.rfind("Can't read", 0) == std::string::npos;
      fail("{}: not a readable ONNX model ({}){}", path, reason,
           parsed ? "; OpenCV 4.6 reads float32 graphs of the operators in "
                    "docs/learned-servoing.md"
                  : "");
    }
  }
  require(!impl_->net.empty(), "{}: not a readable ONNX model (no layers)", path);
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  // A zero input shows the output size and a graph that cannot take 24 values now, not in the
  // loop; its values must be finite too (a zero feature vector is far from any real view, but a
  // network that gives NaN or inf there is broken, e.g. a division by a zero scale).
  const QuietOpenCv quiet;
  cv::Mat out;
  try {
    impl_->input.setTo(0.0f);
    impl_->net.setInput(impl_->input);
    out = impl_->net.forward();
  } catch (const cv::Exception& e) {
    fail(
        "{}: the network does not run on the learned servo's {} inputs (float32 [1, {}], "
        "servo_features): {}",
        path, kServoInputs, kServoInputs, cv_reason(e, path, 100));
  }
  require(out.total() == static_cast<std::size_t>(kServoOutputs),
          "{}: the network gives {} outputs, the learned servo needs {} (dx, dy, dtheta)", path,
          out.total(), kServoOutputs);
  require(out.depth() == CV_32F, "{}: the network's output is not float32", path);
  const float* y = out.ptr<float>();
  require(std::all_of(y, y + kServoOutputs, [](float v) { return std::isfinite(v); }),
          "{}: the network gives non-finite outputs ({}, {}, {}) on a zero input", path, y[0], y[1],
          y[2]);
}

OnnxGoalRegressor::~OnnxGoalRegressor() = default;

Eigen::Vector3d OnnxGoalRegressor::predict(const Eigen::VectorXd& x) const {
  require(x.size() == kServoInputs, "{}: input has {} values, the network takes {}", path_,
          x.size(), kServoInputs);
  Eigen::Vector3d y;
  {
    const std::lock_guard lock(impl_->mutex);
    float* in = impl_->input.ptr<float>();
    for (int i = 0; i < kServoInputs; ++i) in[i] = static_cast<float>(x[i]);
    impl_->net.setInput(impl_->input);
    const cv::Mat out = impl_->net.forward();
    const float* o = out.ptr<float>();
    y << o[0], o[1], o[2];
  }
  require(y.allFinite(), "{}: the network gives non-finite outputs ({}, {}, {})", path_, y[0], y[1],
          y[2]);
  return y;
}

geometry::Pose2 OnnxGoalRegressor::goal_in_robot(std::span<const Eigen::Vector2d> pixels) const {
  const Eigen::Vector3d y = predict(servo_features(pixels));
  return {y[0], y[1], geometry::wrap_angle(y[2])};
}

bool is_onnx_model_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".onnx";
}

}  // namespace visnav::learning
