// Chessboard calibration on OpenCV's real sample images (data/chessboard, see PROVENANCE.md)
// against the intrinsics OpenCV publishes for them (left_intrinsics.yml), plus bad inputs.
#include "visnav/camera/calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::camera {
namespace {

const std::string kDir = std::string(VISNAV_SOURCE_DIR) + "/data/chessboard/";

std::vector<std::string> sample_paths(const std::string& side) {
  std::vector<std::string> p;
  for (int i = 1; i <= 14; ++i) {
    const std::string f = kDir + side + (i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
    if (std::filesystem::exists(f)) p.push_back(f);
  }
  return p;
}

struct Reference {
  double fx, fy, cx, cy, rms;
};

Reference reference() {
  cv::FileStorage fs(kDir + "left_intrinsics.yml", cv::FileStorage::READ);
  EXPECT_TRUE(fs.isOpened());
  cv::Mat K;
  fs["camera_matrix"] >> K;
  return {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2),
          static_cast<double>(fs["avg_reprojection_error"])};
}

TEST(Calibration, OpenCvLeftSamplesMatchPublishedIntrinsics) {
  const auto paths = sample_paths("left");
  ASSERT_EQ(paths.size(), 13u);  // left10 is not in OpenCV's sample set
  const auto images = load_grey_images(paths);
  CalibrationOptions o;  // 9x6, default model (no fixed aspect ratio)
  const CalibrationResult r = calibrate_camera(images, paths, o);
  const Reference ref = reference();
  EXPECT_LT(r.rms_px, 0.45);
  EXPECT_GE(r.views_used, 12);
  const Intrinsics& K = r.calibration.intrinsics;
  EXPECT_NEAR(K.fx, ref.fx, 0.01 * ref.fx);
  EXPECT_NEAR(K.fy, ref.fy, 0.01 * ref.fy);
  EXPECT_NEAR(K.cx, ref.cx, 0.01 * ref.cx);
  EXPECT_NEAR(K.cy, ref.cy, 0.01 * ref.cy);
  EXPECT_EQ(K.width, 640);
  EXPECT_EQ(K.height, 480);
  // Strong barrel distortion in these images (k1 < 0 in the reference).
  EXPECT_LT(r.calibration.distortion.k[0], -0.1);
  for (const auto& v : r.views) {
    EXPECT_TRUE(v.found) << v.name;
    EXPECT_GT(v.rms_px, 0.0) << v.name;
  }
}

TEST(Calibration, FixedAspectRatioReproducesReferenceSetting) {
  // left_intrinsics.yml was made with CALIB_FIX_ASPECT_RATIO (flags: 2) on all 13 views.
  const auto paths = sample_paths("left");
  CalibrationOptions o;
  o.fix_aspect_ratio = true;
  o.max_rejection_rounds = 0;
  const CalibrationResult r = calibrate_camera(load_grey_images(paths), paths, o);
  const Reference ref = reference();
  EXPECT_EQ(r.views_used, 13);
  EXPECT_DOUBLE_EQ(r.calibration.intrinsics.fx, r.calibration.intrinsics.fy);
  EXPECT_NEAR(r.rms_px, ref.rms, 0.02);
  EXPECT_NEAR(r.calibration.intrinsics.fx, ref.fx, 0.002 * ref.fx);
}

TEST(Calibration, OutlierViewIsRejected) {
  // Bend one view sinusoidally: its corners still detect, but no pinhole + plumb_bob model
  // explains them together with the other views.
  auto paths = sample_paths("left");
  auto images = load_grey_images(paths);
  cv::Mat warped;
  cv::Mat mx(images[3].size(), CV_32F), my(images[3].size(), CV_32F);
  for (int y = 0; y < mx.rows; ++y)
    for (int x = 0; x < mx.cols; ++x) {
      mx.at<float>(y, x) = static_cast<float>(x + 6.0 * std::sin(y / 25.0));
      my.at<float>(y, x) = static_cast<float>(y + 6.0 * std::sin(x / 25.0));
    }
  cv::remap(images[3], warped, mx, my, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  images[3] = warped;
  CalibrationOptions o;
  const CalibrationResult r = calibrate_camera(images, paths, o);
  ASSERT_TRUE(r.views[3].found);
  EXPECT_FALSE(r.views[3].used);
  EXPECT_GT(r.views[3].rms_px, 1.0);
  EXPECT_LT(r.rms_px, 0.45);
}

TEST(Calibration, BoardNotFoundIsAnError) {
  cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  try {
    calibrate_camera({blank, blank, blank}, {"a", "b", "c"});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("found in 0 of 3"), std::string::npos) << e.what();
  }
  // A 7x5 board is not on these images.
  const auto paths = sample_paths("left");
  CalibrationOptions o;
  o.board = parse_board("7x4", 0.025);
  EXPECT_THROW(calibrate_camera(load_grey_images({paths[0], paths[1], paths[2]}), {}, o), Error);
}

TEST(Calibration, BadInputs) {
  EXPECT_THROW(load_grey_images({kDir + "does_not_exist.jpg"}), Error);
  const std::string bogus = ::testing::TempDir() + "/not_an_image.jpg";
  std::ofstream(bogus) << "hello";
  EXPECT_THROW(load_grey_images({bogus}), Error);
  cv::Mat a(480, 640, CV_8UC1), b(240, 320, CV_8UC1);
  EXPECT_THROW(calibrate_camera({a, b}, {"a", "b"}), Error);
  EXPECT_THROW(parse_board("9", 0.025), Error);
  EXPECT_THROW(parse_board("9x", 0.025), Error);
  EXPECT_THROW(parse_board("9x6x", 0.025), Error);
  EXPECT_THROW(parse_board("6x6", 0.025), Error);
  EXPECT_THROW(parse_board("9x6", -1.0), Error);
  EXPECT_EQ(parse_board("9x6", 0.03).rows, 6);
}

TEST(Calibration, StereoRigFromOpenCvSamplesAndRoundTrip) {
  const auto lp = sample_paths("left");
  const auto rp = sample_paths("right");
  ASSERT_EQ(lp.size(), rp.size());
  CalibrationOptions o;
  const auto r = calibrate_stereo(load_grey_images(lp), load_grey_images(rp), lp, o);
  EXPECT_GE(r.pairs_used, 10);
  EXPECT_LT(r.rms_px, 1.0);
  // The sample rig: right camera about 3.3 squares to the right of the left one (T.x < 0).
  EXPECT_LT(r.rig.T.x(), 0.0);
  EXPECT_GT(std::abs(r.rig.T.x()), 5.0 * std::hypot(r.rig.T.y(), r.rig.T.z()));
  EXPECT_NEAR(r.rig.baseline_m() / o.board.square_m, 3.3, 0.4);
  const StereoRectification rect = rectify_stereo(r.rig);
  EXPECT_NEAR(rect.baseline_m, r.rig.baseline_m(), 0.02 * r.rig.baseline_m());
  // Rectified corners of the same view share rows.
  cv::Mat li = load_grey_images({lp[0]})[0], ri = load_grey_images({rp[0]})[0], lo, ro;
  rectify_pair(rect, li, ri, lo, ro);
  std::vector<cv::Point2f> cl, cr;
  ASSERT_TRUE(detect_chessboard(lo, o.board, cl));
  ASSERT_TRUE(detect_chessboard(ro, o.board, cr));
  double max_dy = 0.0;
  for (std::size_t i = 0; i < cl.size(); ++i)
    max_dy = std::max(max_dy, static_cast<double>(std::abs(cl[i].y - cr[i].y)));
  EXPECT_LT(max_dy, 1.5);

  const std::string path = ::testing::TempDir() + "/stereo_calib.yml";
  write_stereo_calibration(path, r.rig, rect);
  EXPECT_TRUE(is_stereo_calibration_file(path));
  const StereoCalibration back = read_stereo_calibration(path);
  EXPECT_NEAR(back.left.intrinsics.fx, r.rig.left.intrinsics.fx, 1e-9);
  EXPECT_NEAR((back.T - r.rig.T).norm(), 0.0, 1e-12);

  const std::string broken = ::testing::TempDir() + "/stereo_broken.yml";
  std::ofstream(broken) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  try {
    read_stereo_calibration(broken);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'M1'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(is_stereo_calibration_file(broken));
}

// A hand-written stereo file (OpenCV FileStorage, as stereo_calib.cpp writes it) with the given
// D1 coefficients and image width.
std::string stereo_file(const std::string& name, const std::string& d1,
                        const std::string& width = "640") {
  const std::string path = ::testing::TempDir() + "/" + name;
  auto mat = [](int rows, int cols, const std::string& data) {
    return "!!opencv-matrix\n  rows: " + std::to_string(rows) + "\n  cols: " +
           std::to_string(cols) + "\n  dt: d\n  data: " + data + "\n";
  };
  const int n1 = static_cast<int>(std::count(d1.begin(), d1.end(), ',')) + 1;
  const std::string K = mat(3, 3, "[400., 0., 320., 0., 400., 240., 0., 0., 1.]");
  std::ofstream(path) << "%YAML:1.0\n---\nimage_width: " << width << "\nimage_height: 480\n"
                      << "M1: " << K << "D1: " << mat(1, n1, d1) << "M2: " << K
                      << "D2: " << mat(1, 5, "[0.1, 0.01, 0., 0., 0.]")
                      << "R: " << mat(3, 3, "[1., 0., 0., 0., 1., 0., 0., 0., 1.]")
                      << "T: " << mat(3, 1, "[-0.12, 0., 0.]");
  return path;
}

std::string error_of(const std::string& path) {
  try {
    read_stereo_calibration(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The reader kept the first five of eight coefficients and silently dropped k4-k6 of a rational
// model; every OpenCV length (4, 5, 8, 12, 14) is read now, and nonzero terms beyond plumb_bob are
// an error naming the coefficient.
TEST(Calibration, StereoReaderRejectsRationalTermsItCannotModel) {
  const std::string rational =
      stereo_file("rational.yml", "[0.1, 0.01, 0.001, 0.002, 0.0001, 0.5, 0.02, 0.003]");
  EXPECT_NE(error_of(rational).find("'D1' coefficient 5 is 0.5"), std::string::npos)
      << error_of(rational);
  const std::string tilt = stereo_file(
      "tilt.yml", "[0.1, 0.01, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0.004]");
  EXPECT_NE(error_of(tilt).find("coefficient 13"), std::string::npos) << error_of(tilt);
  EXPECT_NE(error_of(stereo_file("six.yml", "[0.1, 0.01, 0., 0., 0., 0.]")).find("6 coeff"),
            std::string::npos);
  EXPECT_NE(error_of(stereo_file("nan_w.yml", "[0.1, 0.01, 0., 0.]", ".nan")).find("image_width"),
            std::string::npos);
  EXPECT_NE(error_of(stereo_file("big_w.yml", "[0.1, 0.01, 0., 0.]", "1e30")).find("image_width"),
            std::string::npos);
  // Controls: 14 coefficients with zero extra terms, and plain plumb_bob, read as plumb_bob.
  for (const char* d1 : {"[0.1, 0.01, 0.001, 0.002, 0.0001, 0., 0., 0., 0., 0., 0., 0., 0., 0.]",
                         "[0.1, 0.01, 0.001, 0.002, 0.0001]"}) {
    const StereoCalibration rig = read_stereo_calibration(stereo_file("ok.yml", d1));
    EXPECT_DOUBLE_EQ(rig.left.distortion.k[3], 0.002) << d1;
    EXPECT_DOUBLE_EQ(rig.left.distortion.k[4], 0.0001) << d1;
    EXPECT_NEAR(rig.baseline_m(), 0.12, 1e-12);
  }
}

}  // namespace
}  // namespace visnav::camera
