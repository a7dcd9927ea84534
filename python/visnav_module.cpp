// The `visnav` Python module: the CLI's commands as functions on numpy arrays, each calling the
// same library code as its command (epipolar, calibrate, stereo, run, sweep), and the simulation
// stepped from Python (simulation.cpp). visnav::Error becomes ValueError with the same one-line
// message.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <opencv2/imgproc.hpp>

#include "convert.hpp"
#include "simulation.hpp"
#include "visnav/camera/calibration.hpp"
#include "visnav/camera/calibration_report.hpp"
#include "visnav/core/error.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/two_view_report.hpp"

namespace visnav::python {
namespace {

// The C++ work runs without the GIL, so Python threads can run meanwhile.
template <typename F>
auto without_gil(F&& f) {
  py::gil_scoped_release release;
  return f();
}

cv::Mat read_grey_image(const std::string& path) { return camera::load_grey_images({path})[0]; }

py::array_t<bool> mask_array(const std::vector<std::uint8_t>& mask) {
  py::array_t<bool> a(static_cast<py::ssize_t>(mask.size()));
  for (std::size_t i = 0; i < mask.size(); ++i) a.mutable_at(i) = mask[i] != 0;
  return a;
}

py::array_t<double> points_array(const std::vector<Eigen::Vector2d>& x) {
  py::array_t<double> a({static_cast<py::ssize_t>(x.size()), py::ssize_t{2}});
  for (std::size_t i = 0; i < x.size(); ++i) {
    a.mutable_at(i, 0) = x[i].x();
    a.mutable_at(i, 1) = x[i].y();
  }
  return a;
}

py::dict two_view(const py::object& img1, const py::object& img2, const std::string& features,
                  const std::string& estimator, int max_features) {
  vision::ImagePairOptions o;
  o.features = features;
  o.estimator = estimator;
  o.max_features = max_features;
  const Image a = to_image(img1, "img1", vision::read_colour_image);
  const Image b = to_image(img2, "img2", vision::read_colour_image);
  const vision::ImagePairResult r =
      without_gil([&] { return vision::analyse_image_pair(a.mat, b.mat, o); });
  py::dict d = to_python(vision::image_pair_json(r, o));
  const vision::TwoViewResult& g = r.geometry;
  d["F"] = py::cast(Eigen::Matrix3d(g.fundamental.model));
  d["H"] = g.homography.ok ? py::cast(Eigen::Matrix3d(g.homography.model)) : py::object(py::none());
  d["inlier_mask_F"] = mask_array(g.fundamental.inlier_mask);
  d["inlier_mask_H"] = mask_array(g.homography.inlier_mask);
  d["inlier_mask"] = r.homography_model() ? d["inlier_mask_H"] : d["inlier_mask_F"];
  py::array_t<int> idx({static_cast<py::ssize_t>(r.matches.size()), py::ssize_t{2}});
  for (std::size_t i = 0; i < r.matches.size(); ++i) {
    idx.mutable_at(i, 0) = r.matches[i].index1;
    idx.mutable_at(i, 1) = r.matches[i].index2;
  }
  d["match_indices"] = idx;
  d["x1"] = points_array(r.x1);
  d["x2"] = points_array(r.x2);
  return d;
}

camera::BoardSpec board_of(const py::object& board, double square) {
  if (py::isinstance<py::str>(board)) return camera::parse_board(board.cast<std::string>(), square);
  const auto cr = board.cast<std::pair<int, int>>();
  camera::BoardSpec b;
  b.cols = cr.first;
  b.rows = cr.second;
  b.square_m = square;
  return b;
}

py::dict calibrate(const py::list& images, const py::object& board, double square,
                   bool fix_aspect_ratio, const py::object& names) {
  const camera::CalibrationOptions o =
      camera::calibration_options(board_of(board, square), fix_aspect_ratio);
  std::vector<cv::Mat> mats;
  std::vector<Image> keep;
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string what = fmt::format("images[{}]", i);
    Image im = to_image(images[i], what.c_str(), read_grey_image);
    cv::Mat grey = im.mat;
    if (grey.channels() == 3) cv::cvtColor(im.mat, grey, cv::COLOR_BGR2GRAY);
    mats.push_back(grey);
    keep.push_back(std::move(im));
    labels.push_back(py::isinstance<py::str>(images[i]) ? images[i].cast<std::string>() : what);
  }
  if (!names.is_none()) {
    labels = names.cast<std::vector<std::string>>();
    require(labels.size() == mats.size(), "calibrate: {} names for {} images", labels.size(),
            mats.size());
  }
  const camera::CalibrationResult r =
      without_gil([&] { return camera::calibrate_camera(mats, labels, o); });
  py::dict d = to_python(camera::calibration_json(r));
  d["K"] = py::cast(r.calibration.intrinsics.matrix());
  py::array_t<double> dist(5);
  for (int i = 0; i < 5; ++i) dist.mutable_at(i) = r.calibration.distortion.k[i];
  d["distortion"] = dist;
  py::array_t<double> errors(static_cast<py::ssize_t>(r.views.size()));
  for (std::size_t i = 0; i < r.views.size(); ++i) errors.mutable_at(i) = r.views[i].rms_px;
  d["per_view_errors"] = errors;
  return d;
}

py::dict disparity(const py::object& left, const py::object& right, int max_disparity, bool wls,
                   int block_size, bool plain) {
  vision::DisparityOptions o;
  o.max_disparity = max_disparity;
  o.wls_filter = wls;
  o.dense = !plain && !wls;  // as `visnav stereo`: dense unless --plain or --wls
  o.block_size = block_size;
  const Image l = to_image(left, "left", vision::read_colour_image);
  const Image r = to_image(right, "right", vision::read_colour_image);
  const vision::DisparityResult res =
      without_gil([&] { return vision::compute_disparity(l.mat, r.mat, o); });
  py::dict d;
  d["disparity"] = to_numpy_float(res.disparity);
  if (!res.confidence.empty()) d["confidence"] = to_numpy_float(res.confidence);
  d["density"] = res.density;
  d["width"] = res.disparity.cols;
  d["height"] = res.disparity.rows;
  d["max_disparity"] = max_disparity;
  return d;
}

py::array_t<std::uint8_t> imread(const std::string& path, bool grey) {
  const cv::Mat m = grey ? read_grey_image(path) : vision::read_colour_image(path);
  std::vector<py::ssize_t> shape{m.rows, m.cols};
  if (m.channels() == 3) shape.push_back(3);
  py::array_t<std::uint8_t> a(shape);
  const std::size_t row = m.cols * m.elemSize();
  for (int r = 0; r < m.rows; ++r) std::memcpy(a.mutable_data(r), m.ptr(r), row);
  return a;
}

}  // namespace
}  // namespace visnav::python

PYBIND11_MODULE(visnav, m) {
  namespace py = pybind11;
  using namespace pybind11::literals;
  using namespace visnav::python;
  m.doc() = "visnav: vision-based navigation (two-view geometry, calibration, stereo, simulation)";
  m.attr("__version__") = VISNAV_VERSION;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const visnav::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  bind_simulation(m);
  m.def("imread", &imread, "path"_a, "grey"_a = false,
        "Reads an image as the commands do: uint8 HxWx3 BGR (or HxW with grey=True).");
  m.def("two_view", &two_view, "img1"_a, "img2"_a, "features"_a = "sift", "estimator"_a = "mapsac",
        "max_features"_a = 2000,
        "Two-view geometry of two images (paths or uint8 HxW / HxWx3 BGR arrays), as "
        "`visnav epipolar --json`, plus F and H as 3x3 arrays, inlier masks (inlier_mask: of the "
        "selected model), match_indices (N x 2) and matched pixels x1, x2 (N x 2).\n"
        "features: sift | harris-laplace | orb; estimator: mapsac | msac | ransac | opencv.");
  m.def("calibrate", &calibrate, "images"_a, "board"_a = py::make_tuple(9, 6), "square"_a = 0.025,
        "fix_aspect_ratio"_a = false, "names"_a = py::none(),
        "Chessboard calibration of one camera from images (paths or uint8 arrays), as "
        "`visnav calibrate --json`, plus K (3x3), distortion (k1 k2 p1 p2 k3) and "
        "per_view_errors (RMS px, -1 where the board was not found).\n"
        "board: (cols, rows) inner corners or 'COLSxROWS'; square: metres.");
  m.def("disparity", &disparity, "left"_a, "right"_a, "max_disparity"_a = 64, "wls"_a = false,
        "block_size"_a = 5, "plain"_a = false,
        "Disparity of a rectified pair (paths or uint8 arrays), as `visnav stereo LEFT RIGHT` "
        "(dense post-processing unless plain or wls): {'disparity': float32 HxW (pixels, inf "
        "where invalid), 'confidence': float32 HxW in [0, 1], 'density', 'width', 'height', "
        "'max_disparity'}.");
}
