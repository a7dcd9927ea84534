#pragma once
// numpy / Python <-> OpenCV, Eigen and JSON conversions for the visnav module.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace visnav::python {

namespace py = pybind11;

/// An 8-bit image given as a path or as a uint8 HxW (grey) or HxWx3 (BGR) array. For an array the
/// Mat shares its memory, so `owner` keeps the (contiguous) array alive.
struct Image {
  cv::Mat mat;
  py::object owner;
};

/// `what` names the argument in errors. Paths are read with `read` (the CLI's loader).
Image to_image(const py::handle& value, const char* what, cv::Mat (*read)(const std::string&));

/// A copy of a single-channel CV_32F matrix as a float32 HxW array.
py::array_t<float> to_numpy_float(const cv::Mat& m);

/// Pixels (or any 2-vectors) as an N x 2 float64 array.
py::array_t<double> points_array(const std::vector<Eigen::Vector2d>& points);

/// nlohmann::json -> Python (dict, list, float, int, bool, str, None).
py::object to_python(const nlohmann::json& j);

/// {"a.b": 1, "c": True} -> {"a.b=1", "c=true"} (the CLI's --set syntax).
std::vector<std::string> to_overrides(const py::dict& overrides);

}  // namespace visnav::python
