#include "visnav/camera/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "opencv_matrix.hpp"
#include "visnav/camera/file_storage.hpp"
#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"

namespace visnav::camera {
namespace {

cv::Mat to_cv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

cv::Mat camera_matrix(const Intrinsics& K) { return to_cv(K.matrix()); }

cv::Mat dist_coeffs(const Distortion& D) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = D.k[static_cast<std::size_t>(i)];
  return d;
}

CameraCalibration from_cv(const cv::Mat& K, const cv::Mat& d, cv::Size size) {
  CameraCalibration c;
  c.intrinsics = Intrinsics{K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
                            K.at<double>(1, 2), size.width,         size.height};
  const cv::Mat dd = d.reshape(1, 1);
  for (int i = 0; i < std::min(5, dd.cols); ++i)
    c.distortion.k[static_cast<std::size_t>(i)] = dd.at<double>(0, i);
  return c;
}

int calib_flags(const CalibrationOptions& o) {
  int flags = 0;
  if (o.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (o.zero_tangent) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (o.fix_k3) flags |= cv::CALIB_FIX_K3;
  return flags;
}

cv::Size common_size(const std::vector<cv::Mat>& images, const std::vector<std::string>& names) {
  require(!images.empty(), "calibration: no images given");
  const cv::Size size = images[0].size();
  for (std::size_t i = 0; i < images.size(); ++i) {
    require(!images[i].empty(), "calibration: image '{}' is empty",
            i < names.size() ? names[i] : std::to_string(i));
    require(images[i].size() == size, "calibration: image '{}' is {}x{}, the first is {}x{}",
            i < names.size() ? names[i] : std::to_string(i), images[i].cols, images[i].rows,
            size.width, size.height);
  }
  return size;
}

}  // namespace

std::vector<cv::Point3f> BoardSpec::object_points() const {
  std::vector<cv::Point3f> pts;
  pts.reserve(static_cast<std::size_t>(cols * rows));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      pts.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.0f);
  return pts;
}

void BoardSpec::validate() const {
  require(cols >= 2 && rows >= 2, "board: needs at least 2x2 inner corners, got {}x{}", cols, rows);
  require(cols != rows,
          "board: {}x{} is square; use a board with different numbers of corners "
          "along its sides so that its orientation is unambiguous",
          cols, rows);
  require(std::isfinite(square_m) && square_m > 0.0, "board: square size must be > 0, got {}",
          square_m);
}

BoardSpec parse_board(const std::string& text, double square_m) {
  BoardSpec b;
  b.square_m = square_m;
  const auto x = text.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= text.size())
    fail("board: '{}' is not COLSxROWS (e.g. 9x6)", text);
  try {
    std::size_t n1 = 0, n2 = 0;
    b.cols = std::stoi(text.substr(0, x), &n1);
    b.rows = std::stoi(text.substr(x + 1), &n2);
    if (n1 != x || n2 != text.size() - x - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    fail("board: '{}' is not COLSxROWS (e.g. 9x6)", text);
  }
  b.validate();
  return b;
}

bool detect_chessboard(const cv::Mat& image, const BoardSpec& board,
                       std::vector<cv::Point2f>& corners, int subpixel_window) {
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  corners.clear();
  const bool found =
      cv::findChessboardCorners(grey, cv::Size(board.cols, board.rows), corners,
                                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found) {
    corners.clear();
    return false;
  }
  cv::cornerSubPix(grey, corners, cv::Size(subpixel_window, subpixel_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  return true;
}

std::vector<cv::Mat> load_grey_images(const std::vector<std::string>& paths) {
  std::vector<cv::Mat> images;
  images.reserve(paths.size());
  for (const auto& p : paths) {
    std::error_code ec;
    require(std::filesystem::is_regular_file(p, ec), "{}: no such image file", p);
    cv::Mat img = cv::imread(p, cv::IMREAD_GRAYSCALE);
    require(!img.empty(), "{}: cannot be read as an image", p);
    if (!images.empty())
      require(img.size() == images[0].size(), "{}: image is {}x{}, but {} is {}x{}", p, img.cols,
              img.rows, paths[0], images[0].cols, images[0].rows);
    images.push_back(std::move(img));
  }
  return images;
}

CalibrationResult calibrate_camera(const std::vector<cv::Mat>& images,
                                   const std::vector<std::string>& names,
                                   const CalibrationOptions& options) {
  options.board.validate();
  const cv::Size size = common_size(images, names);
  CalibrationResult result;
  result.views.resize(images.size());
  result.corners.resize(images.size());
  std::vector<int> used;
  for (std::size_t i = 0; i < images.size(); ++i) {
    result.views[i].name = i < names.size() ? names[i] : std::to_string(i);
    result.views[i].found =
        detect_chessboard(images[i], options.board, result.corners[i], options.subpixel_window);
    if (result.views[i].found) used.push_back(static_cast<int>(i));
  }
  const int min_views = std::max(options.min_views, 1);
  require(static_cast<int>(used.size()) >= min_views,
          "calibration: the {}x{} board was found in {} of {} images, need at least {}",
          options.board.cols, options.board.rows, used.size(), images.size(), min_views);

  const std::vector<cv::Point3f> board_pts = options.board.object_points();
  cv::Mat K, d;
  for (int round = 0;; ++round) {
    std::vector<std::vector<cv::Point3f>> obj(used.size(), board_pts);
    std::vector<std::vector<cv::Point2f>> img;
    for (int i : used) img.push_back(result.corners[static_cast<std::size_t>(i)]);
    K = cv::Mat::eye(3, 3, CV_64F);
    d = cv::Mat::zeros(1, 5, CV_64F);
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat std_in, std_ex, per_view;
    result.rms_px = cv::calibrateCamera(obj, img, size, K, d, rvecs, tvecs, std_in, std_ex,
                                        per_view, calib_flags(options));
    std::vector<double> errs;
    for (std::size_t k = 0; k < used.size(); ++k) {
      const double e = per_view.at<double>(static_cast<int>(k));
      result.views[static_cast<std::size_t>(used[k])].rms_px = e;
      errs.push_back(e);
    }
    if (round >= options.max_rejection_rounds) break;
    const double limit = std::max(options.outlier_factor * median(errs), options.outlier_min_px);
    std::vector<int> kept;
    for (std::size_t k = 0; k < used.size(); ++k)
      if (errs[k] <= limit) kept.push_back(used[k]);
    if (kept.size() == used.size() || static_cast<int>(kept.size()) < min_views) break;
    for (std::size_t k = 0; k < used.size(); ++k)
      if (errs[k] > limit) result.views[static_cast<std::size_t>(used[k])].used = false;
    used = kept;
  }
  for (int i : used) result.views[static_cast<std::size_t>(i)].used = true;
  // Rejected views keep the error they had when they were rejected; recompute with the final
  // model so the report is consistent.
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (!result.views[i].found || result.views[i].used) continue;
    cv::Mat rvec, tvec;
    cv::solvePnP(board_pts, result.corners[i], K, d, rvec, tvec);
    std::vector<cv::Point2f> proj;
    cv::projectPoints(board_pts, rvec, tvec, K, d, proj);
    double s = 0.0;
    for (std::size_t k = 0; k < proj.size(); ++k) {
      const cv::Point2f e = proj[k] - result.corners[i][k];
      s += e.dot(e);
    }
    result.views[i].rms_px = std::sqrt(s / static_cast<double>(proj.size()));
  }
  result.views_used = static_cast<int>(used.size());
  result.calibration = from_cv(K, d, size);
  return result;
}

StereoCalibrationResult calibrate_stereo(const std::vector<cv::Mat>& left,
                                         const std::vector<cv::Mat>& right,
                                         const std::vector<std::string>& names,
                                         const CalibrationOptions& options) {
  require(left.size() == right.size(), "calibrate-stereo: {} left images but {} right images",
          left.size(), right.size());
  const cv::Size size = common_size(left, names);
  const cv::Size rsize = common_size(right, names);
  require(size == rsize, "calibrate-stereo: left images are {}x{}, right images {}x{}", size.width,
          size.height, rsize.width, rsize.height);
  StereoCalibrationResult out;
  out.left = calibrate_camera(left, names, options);
  out.right = calibrate_camera(right, names, options);

  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> pl, pr;
  const auto board_pts = options.board.object_points();
  for (std::size_t i = 0; i < left.size(); ++i) {
    if (!out.left.views[i].used || !out.right.views[i].used) continue;
    obj.push_back(board_pts);
    pl.push_back(out.left.corners[i]);
    pr.push_back(out.right.corners[i]);
  }
  require(obj.size() >= 2,
          "calibrate-stereo: the board was found in both images of only {} "
          "pairs, need at least 2",
          obj.size());
  out.pairs_used = static_cast<int>(obj.size());
  cv::Mat K1 = camera_matrix(out.left.calibration.intrinsics);
  cv::Mat D1 = dist_coeffs(out.left.calibration.distortion);
  cv::Mat K2 = camera_matrix(out.right.calibration.intrinsics);
  cv::Mat D2 = dist_coeffs(out.right.calibration.distortion);
  cv::Mat R, T, E, F;
  out.rms_px = cv::stereoCalibrate(
      obj, pl, pr, K1, D1, K2, D2, size, R, T, E, F, cv::CALIB_FIX_INTRINSIC,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
  out.rig.left = out.left.calibration;
  out.rig.right = out.right.calibration;
  for (int r = 0; r < 3; ++r) {
    out.rig.T(r) = T.at<double>(r);
    for (int c = 0; c < 3; ++c) out.rig.R(r, c) = R.at<double>(r, c);
  }
  return out;
}

StereoRectification rectify_stereo(const StereoCalibration& rig, double alpha) {
  const Intrinsics& KL = rig.left.intrinsics;
  const Intrinsics& KR = rig.right.intrinsics;
  require(KL.width == KR.width && KL.height == KR.height,
          "stereo rig: left camera is {}x{}, right {}x{}", KL.width, KL.height, KR.width,
          KR.height);
  require(rig.baseline_m() > 0.0, "stereo rig: baseline is zero");
  StereoRectification s;
  s.size = cv::Size(KL.width, KL.height);
  cv::Mat T(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) T.at<double>(i) = rig.T(i);
  cv::stereoRectify(camera_matrix(KL), dist_coeffs(rig.left.distortion), camera_matrix(KR),
                    dist_coeffs(rig.right.distortion), s.size, to_cv(rig.R), T, s.R1, s.R2, s.P1,
                    s.P2, s.Q, cv::CALIB_ZERO_DISPARITY, alpha, s.size);
  cv::initUndistortRectifyMap(camera_matrix(KL), dist_coeffs(rig.left.distortion), s.R1, s.P1,
                              s.size, CV_16SC2, s.map1x, s.map1y);
  cv::initUndistortRectifyMap(camera_matrix(KR), dist_coeffs(rig.right.distortion), s.R2, s.P2,
                              s.size, CV_16SC2, s.map2x, s.map2y);
  s.rectified = Intrinsics{s.P1.at<double>(0, 0), s.P1.at<double>(1, 1), s.P1.at<double>(0, 2),
                           s.P1.at<double>(1, 2), s.size.width,          s.size.height};
  // P2(0, 3) = -f * b for a horizontal rig.
  s.baseline_m = std::abs(s.P2.at<double>(0, 3) / s.P2.at<double>(0, 0));
  if (std::abs(s.P2.at<double>(1, 3)) > std::abs(s.P2.at<double>(0, 3)))
    fail(
        "stereo rig: the baseline is mostly vertical (T = [{}, {}, {}]); only horizontal rigs "
        "are supported",
        rig.T.x(), rig.T.y(), rig.T.z());
  return s;
}

void rectify_pair(const StereoRectification& rect, const cv::Mat& left, const cv::Mat& right,
                  cv::Mat& left_out, cv::Mat& right_out) {
  require(left.size() == rect.size && right.size() == rect.size,
          "rectify: images are {}x{} and {}x{}, the calibration is for {}x{}", left.cols, left.rows,
          right.cols, right.rows, rect.size.width, rect.size.height);
  cv::remap(left, left_out, rect.map1x, rect.map1y, cv::INTER_LINEAR);
  cv::remap(right, right_out, rect.map2x, rect.map2y, cv::INTER_LINEAR);
}

void write_stereo_calibration(const std::string& path, const StereoCalibration& rig,
                              const StereoRectification& rect) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception& e) {
    fail("{}: cannot write stereo calibration ({})", path, e.what());
  }
  require(fs.isOpened(), "{}: cannot write stereo calibration", path);
  fs << "image_width" << rig.left.intrinsics.width;
  fs << "image_height" << rig.left.intrinsics.height;
  fs << "M1" << camera_matrix(rig.left.intrinsics) << "D1" << dist_coeffs(rig.left.distortion);
  fs << "M2" << camera_matrix(rig.right.intrinsics) << "D2" << dist_coeffs(rig.right.distortion);
  cv::Mat T(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) T.at<double>(i) = rig.T(i);
  fs << "R" << to_cv(rig.R) << "T" << T << "baseline_m" << rig.baseline_m();
  fs << "R1" << rect.R1 << "R2" << rect.R2 << "P1" << rect.P1 << "P2" << rect.P2 << "Q" << rect.Q;
}

namespace {

cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& path, const char* key, int rows,
                    int cols) {
  cv::Mat m = detail::read_opencv_matrix(fs, path, key);
  if (cols == 0) {  // distortion: 1xN or Nx1 with N one of OpenCV's 4, 5, 8, 12, 14
    require(m.rows == 1 || m.cols == 1, "{}: field '{}' is {}x{}, expected a vector", path, key,
            m.rows, m.cols);
    m = m.reshape(1, 1);
    require(m.cols == 4 || m.cols == 5 || m.cols == 8 || m.cols == 12 || m.cols == 14,
            "{}: field '{}' has {} coefficients, expected 4, 5, 8, 12 or 14", path, key, m.cols);
    // We model plumb_bob (k1 k2 p1 p2 k3): the rational (k4-k6), thin-prism (s1-s4) and tilt
    // (tx, ty) terms must be zero rather than silently dropped.
    for (int i = 5; i < m.cols; ++i)
      require(m.at<double>(0, i) == 0.0,
              "{}: field '{}' coefficient {} is {}; only the 5-coefficient plumb_bob model (k1 k2 "
              "p1 p2 k3) is supported, the rational / thin-prism / tilt terms must be zero",
              path, key, i, m.at<double>(0, i));
    cv::Mat d = cv::Mat::zeros(1, 5, CV_64F);
    for (int i = 0; i < std::min(5, m.cols); ++i) d.at<double>(0, i) = m.at<double>(0, i);
    m = d;
  } else {
    if (rows == 3 && cols == 1) m = m.reshape(1, 3);
    require(m.rows == rows && m.cols == cols, "{}: field '{}' is {}x{}, expected {}x{}", path, key,
            m.rows, m.cols, rows, cols);
  }
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      require(std::isfinite(m.at<double>(r, c)), "{}: field '{}' has a non-finite entry", path,
              key);
  return m;
}

int read_int(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) fail("{}: missing required field '{}'", path, key);
  require(n.isInt() || n.isReal(), "{}: field '{}' is not a number", path, key);
  const double v = n.real();  // range-checked before the cast (NaN or 1e30 would be undefined)
  require(v >= 1.0 && v <= 1e6 && v == std::floor(v),
          "{}: field '{}' must be an integer in "
          "1..1000000, got {}",
          path, key, v);
  return static_cast<int>(v);
}

cv::FileStorage open_read(const std::string& path) {
  return open_file_storage(path, "a stereo calibration");
}

}  // namespace

bool is_stereo_calibration_file(const std::string& path) {
  try {
    cv::FileStorage fs = open_read(path);
    return !fs["M1"].empty() || !fs["T"].empty();
  } catch (const Error&) {
    return false;
  }
}

StereoCalibration read_stereo_calibration(const std::string& path) {
  cv::FileStorage fs = open_read(path);
  const int w = read_int(fs, path, "image_width");
  const int h = read_int(fs, path, "image_height");
  StereoCalibration rig;
  const cv::Size size(w, h);
  const cv::Mat M1 = read_matrix(fs, path, "M1", 3, 3);  // in field order, for the error message
  const cv::Mat D1 = read_matrix(fs, path, "D1", 0, 0);
  const cv::Mat M2 = read_matrix(fs, path, "M2", 3, 3);
  const cv::Mat D2 = read_matrix(fs, path, "D2", 0, 0);
  rig.left = from_cv(M1, D1, size);
  rig.right = from_cv(M2, D2, size);
  const cv::Mat R = read_matrix(fs, path, "R", 3, 3);
  const cv::Mat T = read_matrix(fs, path, "T", 3, 1);
  for (int r = 0; r < 3; ++r) {
    rig.T(r) = T.at<double>(r);
    for (int c = 0; c < 3; ++c) rig.R(r, c) = R.at<double>(r, c);
  }
  try {
    rig.left.intrinsics.validate();
    rig.right.intrinsics.validate();
  } catch (const Error& e) {
    fail("{}: 'M1' / 'M2' / 'image_width' / 'image_height': {}", path, e.what());
  }
  require(rig.baseline_m() > 0.0, "{}: field 'T' is zero (no baseline)", path);
  require((rig.R.transpose() * rig.R - Eigen::Matrix3d::Identity()).norm() < 1e-4,
          "{}: field 'R' is not a rotation matrix", path);
  return rig;
}

}  // namespace visnav::camera
