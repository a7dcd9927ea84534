#include "convert.hpp"

#include <cstdint>
#include <cstring>

#include "visnav/core/error.hpp"

namespace visnav::python {

Image to_image(const py::handle& value, const char* what, cv::Mat (*read)(const std::string&)) {
  if (py::isinstance<py::str>(value)) return {read(value.cast<std::string>()), py::none()};
  require(py::isinstance<py::array>(value), "{}: expected a path or a numpy uint8 array, got {}",
          what, py::str(py::type::of(value).attr("__name__")).cast<std::string>());
  const auto a = py::reinterpret_borrow<py::array>(value);
  require(a.dtype().is(py::dtype::of<std::uint8_t>()), "{}: expected dtype uint8, got {}", what,
          py::str(a.dtype()).cast<std::string>());
  require(a.ndim() == 2 || (a.ndim() == 3 && a.shape(2) == 3),
          "{}: expected an HxW or HxWx3 (BGR) array, got {} dimensions{}", what, a.ndim(),
          a.ndim() == 3 ? fmt::format(" with {} channels", a.shape(2)) : std::string());
  require(a.shape(0) > 0 && a.shape(1) > 0, "{}: empty image", what);
  auto c = py::array_t<std::uint8_t, py::array::c_style>::ensure(a);  // copies only if strided
  const cv::Mat m(static_cast<int>(c.shape(0)), static_cast<int>(c.shape(1)),
                  a.ndim() == 2 ? CV_8UC1 : CV_8UC3, c.mutable_data());
  return {m, c};
}

py::array_t<float> to_numpy_float(const cv::Mat& m) {
  require(m.type() == CV_32FC1, "internal: expected a CV_32F matrix");
  py::array_t<float> out({m.rows, m.cols});
  for (int r = 0; r < m.rows; ++r)
    std::memcpy(out.mutable_data(r, 0), m.ptr<float>(r), sizeof(float) * m.cols);
  return out;
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    default:  // null, discarded, binary
      return py::none();
  }
}

py::array_t<double> points_array(const std::vector<Eigen::Vector2d>& points) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  for (std::size_t i = 0; i < points.size(); ++i) {
    a.mutable_at(i, 0) = points[i].x();
    a.mutable_at(i, 1) = points[i].y();
  }
  return a;
}

std::vector<std::string> to_overrides(const py::dict& overrides) {
  std::vector<std::string> out;
  for (const auto& [k, v] : overrides) {
    require(py::isinstance<py::str>(k), "overrides: keys must be strings like 'robot.start.x'");
    std::string value;
    if (py::isinstance<py::bool_>(v))  // Python's True/False are YAML's true/false
      value = v.cast<bool>() ? "true" : "false";
    else
      value = py::str(v).cast<std::string>();
    out.push_back(k.cast<std::string>() + "=" + value);
  }
  return out;
}

}  // namespace visnav::python
