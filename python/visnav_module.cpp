// The `visnav` Python module: the CLI's commands as functions on numpy arrays, each calling the
// same library code as its command (epipolar, calibrate, stereo, systems, scenarios, fov-path,
// plan, run, sweep), and the simulation stepped from Python (simulation.cpp). visnav::Error
// becomes ValueError with the same one-line message.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "convert.hpp"
#include "simulation.hpp"
#include "visnav/camera/calibration.hpp"
#include "visnav/camera/calibration_report.hpp"
#include "visnav/core/error.hpp"
#include "visnav/planning/fov_path_report.hpp"
#include "visnav/planning/map_plan.hpp"
#include "visnav/runtime/system.hpp"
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

/// An N x C float64 array whose row i is row(xs[i]) (C numbers).
template <std::size_t C, class T, class Row>
py::array_t<double> rows_array(const std::vector<T>& xs, Row row) {
  py::array_t<double> a({static_cast<py::ssize_t>(xs.size()), static_cast<py::ssize_t>(C)});
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::array<double, C> r = row(xs[i]);
    for (std::size_t k = 0; k < C; ++k) a.mutable_at(i, k) = r[k];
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

py::list systems_list() {
  return to_python(without_gil([] { return runtime::systems_json(); }));
}

py::list scenarios_list() {
  return to_python(without_gil([] { return runtime::builtin_scenarios_json(); }));
}

py::dict fov_path(const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double half_fov_deg,
                  const Eigen::Vector2d& landmark) {
  const auto [path, json] = without_gil([&] {
    planning::FovPathOptions o = planning::fov_path_options(half_fov_deg);
    o.landmark = landmark;
    planning::FovPath p = planning::shortest_fov_path(start, goal, o);
    nlohmann::json j = planning::fov_path_json(p, o);
    return std::pair{std::move(p), std::move(j)};
  });
  py::dict d = to_python(json);
  d["samples"] = rows_array<3>(path.samples, [](const Eigen::Vector3d& s) {
    return std::array{s.x(), s.y(), s.z()};
  });
  return d;
}

py::dict plan(const std::string& map_yaml, const Eigen::Vector2d& start,
              const Eigen::Vector2d& goal, double clearance, double clearance_weight,
              double cost_decay, const std::string& unknown, double unknown_cost) {
  planning::MapPlanOptions o;
  o.clearance = clearance;
  o.clearance_weight = clearance_weight;
  o.cost_decay = cost_decay;
  o.unknown = unknown;
  o.unknown_cost = unknown_cost;
  const auto [result, json] = without_gil([&] {
    planning::MapPlan r = planning::plan_on_map(map_yaml, start, goal, o);
    nlohmann::json j = planning::map_plan_json(r);
    return std::pair{std::move(r), std::move(j)};
  });
  py::dict d = to_python(json);
  if (result.found()) {
    d["path"] = points_array(result.path.points);
    py::dict smoothed = d["smoothed"];
    smoothed["samples"] = rows_array<3>(result.smoothed.samples, [](const geometry::Pose2& p) {
      return std::array{p.x, p.y, p.theta};
    });
  }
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
  m.doc() =
      "visnav: vision-based navigation (two-view geometry, calibration, stereo, FOV-constrained "
      "and map paths, simulation)";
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
  m.def("systems", &systems_list,
        "The registered systems, as `visnav systems --json`: a list of {'name', 'description', "
        "'docs' (its method note), 'drive' (True if `visnav drive` can run it on a real robot), "
        "'builtin_scenarios' (how many built-in scenarios run it)}.");
  m.def("scenarios", &scenarios_list,
        "The built-in scenarios, as `visnav scenarios --json`: a list of {'name', 'system', "
        "'description'}; a name is what visnav.run(), visnav.sweep() and visnav.Simulation() "
        "take.");
  m.def("fov_path", &fov_path, "start"_a, "goal"_a, "half_fov_deg"_a,
        py::arg_v("landmark", visnav::planning::FovPathOptions{}.landmark, "(0.0, 0.0)"),
        "The shortest path of a unicycle whose camera keeps the landmark within +-half_fov_deg "
        "of its heading (docs/fov-optimal-paths.md), as `visnav fov-path --json`: {'word' (e.g. "
        "'SL-T1_P'), 'region' (of the optimal-path partition), 'length_m', 'half_fov_deg', "
        "'max_bearing_deg', 'arcs' (each {'kind': SL | T1 | T2, 'from', 'to', 'length_m', "
        "'forward'}), 'samples'}, samples an N x 3 array of (x m, y m, heading rad) at most 5 mm "
        "apart, with rotations on the spot sampled in heading.\n"
        "start, goal, landmark: (x, y) in metres; half_fov_deg in (0, 90). Start and final "
        "headings are free (rotations cost nothing).");
  const visnav::planning::MapPlanOptions plan_defaults;  // the CLI's defaults
  m.def("plan", &plan, "map_yaml"_a, "start"_a, "goal"_a, "clearance"_a = plan_defaults.clearance,
        "clearance_weight"_a = plan_defaults.clearance_weight,
        "cost_decay"_a = plan_defaults.cost_decay, "unknown"_a = plan_defaults.unknown,
        "unknown_cost"_a = plan_defaults.unknown_cost,
        "A safe shortest path (A* with clearance, then a B-spline) on a ROS map_server map, as "
        "`visnav plan MAP_YAML --json`: {'status' (found | no-path | start-blocked | "
        "goal-blocked: a status, not an error), 'map', 'start', 'goal', 'clearance_m', "
        "'clearance_weight', 'expanded' (A* cells) and, when found, 'length_m' and 'cost' of "
        "the grid path, 'min_clearance_m', 'path' (N x 2 array of cell centres, m) and "
        "'smoothed' {'length_m', 'spline' (False: the pruned polyline), 'min_clearance_m', "
        "'samples' (M x 3 array of (x m, y m, heading rad), 2 cm apart)}}.\n"
        "start, goal: (x, y) in metres, map frame. clearance (m): cells nearer to an obstacle "
        "are forbidden; clearance_weight: weight of the soft inflation cost 252 exp(-cost_decay "
        "(d - clearance)) (0: the shortest path); unknown: 'allow' or 'forbid' unknown cells; "
        "unknown_cost: extra cost per metre through unknown cells.");
  m.def("disparity", &disparity, "left"_a, "right"_a, "max_disparity"_a = 64, "wls"_a = false,
        "block_size"_a = 5, "plain"_a = false,
        "Disparity of a rectified pair (paths or uint8 arrays), as `visnav stereo LEFT RIGHT` "
        "(dense post-processing unless plain or wls): {'disparity': float32 HxW (pixels, inf "
        "where invalid), 'confidence': float32 HxW in [0, 1], 'density', 'width', 'height', "
        "'max_disparity'}.");
}
