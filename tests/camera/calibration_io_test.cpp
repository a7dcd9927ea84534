#include "visnav/camera/calibration_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "visnav/core/error.hpp"

namespace fs = std::filesystem;
using namespace visnav::camera;

namespace {

class CalibrationIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("visnav_calib_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string path(const std::string& name) { return (dir_ / name).string(); }

  fs::path dir_;
};

CameraCalibration sample() {
  CameraCalibration c;
  c.intrinsics = Intrinsics{
      535.91573396163199, 531.123456789012345, 342.28315473308373, 235.57082909788173, 640, 480};
  c.distortion.k = {-0.26637260909660682, -0.038588898922304653, 0.0017831947042852964,
                    -0.00028122100441115472, 0.23839153080878486};
  c.camera_name = "left_cam";
  return c;
}

void expect_same(const CameraCalibration& a, const CameraCalibration& b, bool name = true) {
  EXPECT_EQ(a.intrinsics.fx, b.intrinsics.fx);
  EXPECT_EQ(a.intrinsics.fy, b.intrinsics.fy);
  EXPECT_EQ(a.intrinsics.cx, b.intrinsics.cx);
  EXPECT_EQ(a.intrinsics.cy, b.intrinsics.cy);
  EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
  EXPECT_EQ(a.intrinsics.height, b.intrinsics.height);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.distortion.k[i], b.distortion.k[i]) << "k" << i;
  if (name) {
    EXPECT_EQ(a.camera_name, b.camera_name);
  }
}

// Expects read_calibration(p) to throw a visnav::Error whose message names the file and `field`.
void expect_error(const std::string& p, const std::string& field) {
  try {
    read_calibration(p);
    ADD_FAILURE() << "no error for " << p << " (expected one about '" << field << "')";
  } catch (const visnav::Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
  }
}

// An OpenCV-calibration-sample-style file (same layout as OpenCV's samples/data/*_intrinsics.yml:
// extra keys, opencv-matrix tags, wrapped data lists); the values are our own.
const char* kOpenCvSampleYaml = R"(%YAML:1.0
---
nframes: 11
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5e-02
aspectRatio: 1.
flags: 2
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.2012345678901234e+02, 0., 3.2150000000000000e+02, 0.,
       5.2012345678901234e+02, 2.4025000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.5e-01, -4.0e-02,
       1.5e-03, -3.0e-04,
       2.0e-01 ]
avg_reprojection_error: 3.9e-01
)";

std::string ros_yaml(const std::string& camera_matrix_rows = "3", const std::string& extra = "") {
  return "image_width: 752\n"
         "image_height: 480\n"
         "camera_name: narrow_stereo/left\n"
         "camera_matrix:\n"
         "  rows: " +
         camera_matrix_rows +
         "\n"
         "  cols: 3\n"
         "  data: [430.21, 0, 373.5, 0, 429.87, 241.25, 0, 0, 1]\n"
         "distortion_model: plumb_bob\n"
         "distortion_coefficients:\n"
         "  rows: 1\n"
         "  cols: 5\n"
         "  data: [-0.29, 0.07, 0.0011, -0.0004, 0]\n"
         "rectification_matrix:\n"
         "  rows: 3\n"
         "  cols: 3\n"
         "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
         "projection_matrix:\n"
         "  rows: 3\n"
         "  cols: 4\n"
         "  data: [430.21, 0, 373.5, 0, 0, 429.87, 241.25, 0, 0, 0, 1, 0]\n" +
         extra;
}

}  // namespace

TEST_F(CalibrationIo, OpenCvYamlRoundTrip) {
  const CameraCalibration c = sample();
  for (const char* name : {"cam.yml", "cam.yaml", "cam.xml"}) {
    const std::string p = path(name);
    write_opencv_calibration(p, c);
    EXPECT_EQ(detect_calibration_format(p), std::string(name).ends_with(".xml")
                                                ? CalibrationFormat::kOpenCvXml
                                                : CalibrationFormat::kOpenCvYaml)
        << name;
    expect_same(read_calibration(p), c);
  }
}

TEST_F(CalibrationIo, RosCameraInfoRoundTrip) {
  const CameraCalibration c = sample();
  const std::string p = path("camera_info.yaml");
  write_ros_camera_info(p, c);
  EXPECT_EQ(detect_calibration_format(p), CalibrationFormat::kRosCameraInfo);
  expect_same(read_calibration(p), c);
  // Cross-format: ROS -> OpenCV XML -> read.
  const std::string x = path("cam.xml");
  write_opencv_calibration(x, read_calibration(p));
  expect_same(read_calibration(x), c);
}

TEST_F(CalibrationIo, ReadsOpenCvSampleStyleYaml) {
  const CameraCalibration c = read_calibration(write("left_intrinsics.yml", kOpenCvSampleYaml));
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 520.12345678901234);
  EXPECT_DOUBLE_EQ(c.intrinsics.fy, 520.12345678901234);
  EXPECT_DOUBLE_EQ(c.intrinsics.cx, 321.5);
  EXPECT_DOUBLE_EQ(c.intrinsics.cy, 240.25);
  EXPECT_EQ(c.intrinsics.width, 640);
  EXPECT_EQ(c.intrinsics.height, 480);
  EXPECT_DOUBLE_EQ(c.distortion.k[0], -0.25);
  EXPECT_DOUBLE_EQ(c.distortion.k[1], -0.04);
  EXPECT_DOUBLE_EQ(c.distortion.k[2], 0.0015);
  EXPECT_DOUBLE_EQ(c.distortion.k[3], -0.0003);
  EXPECT_DOUBLE_EQ(c.distortion.k[4], 0.2);
  EXPECT_TRUE(c.camera_name.empty());
}

TEST_F(CalibrationIo, ReadsHandWrittenRosCameraInfo) {
  const CameraCalibration c = read_calibration(write("ost.yaml", ros_yaml()));
  EXPECT_EQ(c.camera_name, "narrow_stereo/left");
  EXPECT_EQ(c.intrinsics.width, 752);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 430.21);
  EXPECT_DOUBLE_EQ(c.intrinsics.cy, 241.25);
  EXPECT_DOUBLE_EQ(c.distortion.k[0], -0.29);
  EXPECT_DOUBLE_EQ(c.distortion.k[4], 0.0);
}

TEST_F(CalibrationIo, DistortionCoefficientCounts) {
  auto with_dist = [&](const std::string& name, int n, const std::string& data) {
    std::string text = kOpenCvSampleYaml;
    const auto at = text.find("distortion_coefficients");
    text = text.substr(0, at) +
           "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " + std::to_string(n) +
           "\n   dt: d\n   data: [ " + data + " ]\n";
    return write(name, text);
  };
  const CameraCalibration four = read_calibration(with_dist("d4.yml", 4, "0.1, 0.2, 0.3, 0.4"));
  EXPECT_EQ(four.distortion.k, (std::array<double, 5>{0.1, 0.2, 0.3, 0.4, 0.0}));
  const CameraCalibration eight =
      read_calibration(with_dist("d8.yml", 8, "0.1, 0.2, 0.3, 0.4, 0.5, 0., 0., 0."));
  EXPECT_EQ(eight.distortion.k, (std::array<double, 5>{0.1, 0.2, 0.3, 0.4, 0.5}));
  expect_error(with_dist("d8bad.yml", 8, "0.1, 0.2, 0.3, 0.4, 0.5, 0.01, 0., 0."),
               "rational terms");
  expect_error(with_dist("d6.yml", 6, "0.1, 0.2, 0.3, 0.4, 0.5, 0.6"), "distortion_coefficients");
  expect_error(with_dist("dnan.yml", 5, "0.1, .Nan, 0.3, 0.4, 0.5"), "distortion_coefficients");
}

TEST_F(CalibrationIo, OpenCvMissingAndBadFields) {
  const std::string base = kOpenCvSampleYaml;
  auto without_line = [&](const std::string& key) {
    std::string t = base;
    const auto at = t.find(key + ":");
    t.erase(at, t.find('\n', at) - at + 1);
    return t;
  };
  expect_error(write("no_w.yml", without_line("image_width")), "image_width");
  expect_error(write("no_h.yml", without_line("image_height")), "image_height");
  {
    std::string t = base;
    const auto at = t.find("camera_matrix");
    t.erase(at, t.find("distortion_coefficients") - at);
    expect_error(write("no_k.yml", t), "camera_matrix");
  }
  {
    std::string t = base;
    t.erase(t.find("distortion_coefficients"));
    expect_error(write("no_d.yml", t), "distortion_coefficients");
  }
  {
    std::string t = base;
    t.replace(t.find("5.2012345678901234e+02"), 22, ".Nan");
    expect_error(write("nan_k.yml", t), "camera_matrix");
  }
  {
    // 2x3 camera matrix.
    std::string t = base;
    t.replace(t.find("rows: 3"), 7, "rows: 2");
    t.replace(t.find(", 0., 0., 1. ]"), 14, " ]");
    expect_error(write("k23.yml", t), "camera_matrix");
  }
  {
    std::string t = base;
    t.replace(t.find("image_width: 640"), 16, "image_width: 0");
    expect_error(write("w0.yml", t), "image_width");
  }
  {
    // A mangled matrix header: OpenCV would allocate rows x cols (here 3 x 10^8 doubles, 2.4 GB)
    // before looking at the data; found by fuzz_calibration (an out-of-memory abort).
    std::string t = base;
    t.replace(t.find("cols: 3"), 7, "cols: 100000000");
    expect_error(write("huge_cols.yml", t), "camera_matrix.cols");
    t = base;
    t.replace(t.find("cols: 3"), 7, "cols: three");
    expect_error(write("text_cols.yml", t), "camera_matrix.cols");
  }
  // A top-level list: OpenCV's fs[key] asserted (an uncaught cv::Exception; fuzz_calibration).
  expect_error(write("list.yml", "%YAML:1.0\n---\n- row 09\n- 1\n"), "top level");
  expect_error(write("garbage.yml", "%YAML:1.0\n---\ncamera_matrix: [unclosed\n"), "garbage.yml");
  expect_error(write("garbage.xml", "<?xml version=\"1.0\"?>\n<opencv_storage><camera_matrix>"),
               "garbage.xml");
}

TEST_F(CalibrationIo, RosMissingAndBadFields) {
  auto without = [&](const std::string& key) {
    std::string t = ros_yaml();
    const auto at = t.find(key + ":");
    auto end = t.find('\n', at) + 1;
    while (end < t.size() && t[end] == ' ') end = t.find('\n', end) + 1;  // its indented block
    t.erase(at, end - at);
    return t;
  };
  expect_error(write("no_w.yaml", without("image_width")), "image_width");
  expect_error(write("no_h.yaml", without("image_height")), "image_height");
  expect_error(write("no_k.yaml", without("camera_matrix")), "camera_matrix");
  expect_error(write("no_d.yaml", without("distortion_coefficients")), "distortion_coefficients");
  expect_error(write("k4x3.yaml", ros_yaml("4")), "camera_matrix");
  {
    std::string t = ros_yaml();
    t.replace(t.find("430.21"), 6, ".nan");
    expect_error(write("nan.yaml", t), "camera_matrix");
  }
  {
    std::string t = ros_yaml();
    t.replace(t.find("plumb_bob"), 9, "equidistant");
    expect_error(write("equi.yaml", t), "distortion_model");
  }
  {
    std::string t = ros_yaml();
    t.replace(t.find("rows: 3\n  cols: 4"), 7, "rows: 4");
    expect_error(write("p44.yaml", t), "projection_matrix");
  }
  {
    std::string t = ros_yaml();
    t.replace(t.find("0, 0, 1]\ndistortion_model"), 8, "0, 0]");  // 8 entries for a 3x3
    expect_error(write("short.yaml", t), "camera_matrix");
  }
  expect_error(write("broken.yaml", "image_width: [1, 2\n"), "broken.yaml");
  expect_error(path("does_not_exist.yaml"), "does_not_exist.yaml");
  expect_error(dir_.string(), "directory");
}

TEST_F(CalibrationIo, WriteRejectsUnknownExtensionAndBadIntrinsics) {
  EXPECT_THROW(write_opencv_calibration(path("cam.txt"), sample()), visnav::Error);
  CameraCalibration bad = sample();
  bad.intrinsics.width = 0;
  EXPECT_THROW(write_opencv_calibration(path("cam.yml"), bad), visnav::Error);
  EXPECT_THROW(write_ros_camera_info(path("cam.yaml"), bad), visnav::Error);
  EXPECT_THROW(write_ros_camera_info((dir_ / "no_dir" / "cam.yaml").string(), sample()),
               visnav::Error);
}

TEST_F(CalibrationIo, ReadsHandWrittenOpenCvXml) {
  const std::string xml = R"(<?xml version="1.0"?>
<opencv_storage>
<image_width>320</image_width>
<image_height>240</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    260.5 0. 160.25 0. 261.75 119.5 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>4</cols>
  <dt>f</dt>
  <data>
    -0.125 0.0625 0. 0.</data></distortion_coefficients>
</opencv_storage>
)";
  const std::string p = write("calib.xml", xml);
  EXPECT_EQ(detect_calibration_format(p), CalibrationFormat::kOpenCvXml);
  const CameraCalibration c = read_calibration(p);
  EXPECT_EQ(c.intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 260.5);
  EXPECT_DOUBLE_EQ(c.intrinsics.fy, 261.75);
  EXPECT_DOUBLE_EQ(c.intrinsics.cx, 160.25);
  EXPECT_DOUBLE_EQ(c.distortion.k[0], -0.125);  // exact in float as well
  EXPECT_DOUBLE_EQ(c.distortion.k[1], 0.0625);
  EXPECT_EQ(c.distortion.k[4], 0.0);
  // Skew is rejected rather than silently dropped.
  std::string skewed = xml;
  skewed.replace(skewed.find("260.5 0."), 8, "260.5 3.");
  expect_error(write("skew.xml", skewed), "skew");
}

TEST_F(CalibrationIo, RosRationalPolynomialWithZeroRationalTerms) {
  std::string t = ros_yaml();
  t.replace(t.find("plumb_bob"), 9, "rational_polynomial");
  const std::string plumb = "cols: 5\n  data: [-0.29, 0.07, 0.0011, -0.0004, 0]";
  t.replace(t.find(plumb), plumb.size(),
            "cols: 8\n  data: [-0.29, 0.07, 0.0011, -0.0004, 0.01, 0, 0, 0]");
  EXPECT_DOUBLE_EQ(read_calibration(write("rat.yaml", t)).distortion.k[4], 0.01);
  t.replace(t.find("0.01, 0, 0, 0]"), 14, "0.01, 0.5, 0, 0]");
  expect_error(write("rat_bad.yaml", t), "rational terms");
}

TEST_F(CalibrationIo, HeaderlessOpenCvStyleYamlIsReadByTheYamlPath) {
  // Some tools strip the "%YAML:1.0" line; the yaml-cpp path still reads the same fields.
  std::string t = kOpenCvSampleYaml;
  t.erase(0, t.find("---"));
  const std::string p = write("stripped.yml", t);
  EXPECT_EQ(detect_calibration_format(p), CalibrationFormat::kRosCameraInfo);
  const CameraCalibration c = read_calibration(p);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 520.12345678901234);
  EXPECT_DOUBLE_EQ(c.distortion.k[4], 0.2);
}
