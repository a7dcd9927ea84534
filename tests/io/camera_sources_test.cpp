#include "visnav/io/camera_sources.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/camera/calibration_io.hpp"
#include "visnav/core/error.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/video.hpp"

#include "../support/temp_dir_test.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

class CameraSourcesTest : public test::TempDirTest {
 protected:
  CameraSourcesTest() : TempDirTest("visnav_io_cam_") {}
};

cv::Mat image(int i) {
  cv::Mat m(40, 50, CV_8UC3, cv::Scalar(10 * i, 255 - 10 * i, 7 * i));
  cv::putText(m, std::to_string(i), {5, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {255, 255, 255});
  return m;
}

bool equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST_F(CameraSourcesTest, ImageFolderInNaturalOrderWithStamps) {
  const std::vector<int> numbers = {10, 2, 1};
  for (int n : numbers)
    cv::imwrite((dir_ / ("img" + std::to_string(n) + ".png")).string(), image(n));
  write_text_file_atomic((dir_ / "notes.txt").string(), "not an image");
  fs::create_directories(dir_ / "sub.png");  // a folder with an image-like name is skipped

  ImageFolderCamera::Options o;
  o.fps = 4.0;
  ImageFolderCamera cam(dir_.string(), o);
  ASSERT_EQ(cam.files().size(), 3u);
  EXPECT_EQ(fs::path(cam.files()[0]).filename(), "img1.png");
  EXPECT_EQ(fs::path(cam.files()[1]).filename(), "img2.png");
  EXPECT_EQ(fs::path(cam.files()[2]).filename(), "img10.png");
  const std::vector<int> expected = {1, 2, 10};
  for (int k = 0; k < 3; ++k) {
    const auto f = cam.grab();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->index, k);
    EXPECT_DOUBLE_EQ(f->stamp, k / 4.0);
    EXPECT_TRUE(equal(f->image, image(expected[k]))) << k;
  }
  EXPECT_FALSE(cam.grab().has_value());

  o.loop = true;
  o.grey = true;
  ImageFolderCamera looping(dir_.string(), o);
  for (int k = 0; k < 7; ++k) {
    const auto f = looping.grab();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->image.channels(), 1);
    EXPECT_EQ(f->index, k);  // the index keeps counting across the loop
  }
}

TEST_F(CameraSourcesTest, ImageFolderErrors) {
  EXPECT_THROW(ImageFolderCamera((dir_ / "missing").string()), visnav::Error);
  EXPECT_THROW(ImageFolderCamera(dir_.string()), visnav::Error);  // empty
  write_text_file_atomic((dir_ / "a.txt").string(), "x");
  EXPECT_THROW(ImageFolderCamera(dir_.string()), visnav::Error);              // no images
  EXPECT_THROW(ImageFolderCamera((dir_ / "a.txt").string()), visnav::Error);  // not a folder

  cv::imwrite((dir_ / "frame_000.png").string(), image(0));
  write_text_file_atomic((dir_ / "frame_001.png").string(), "this is not a PNG");
  ImageFolderCamera cam(dir_.string());
  ASSERT_TRUE(cam.grab().has_value());
  try {
    cam.grab();
    FAIL() << "corrupt image accepted";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_001.png"), std::string::npos) << e.what();
  }
  ImageFolderCamera::Options bad;
  bad.fps = 0;
  EXPECT_THROW(ImageFolderCamera(dir_.string(), bad), visnav::Error);
}

TEST_F(CameraSourcesTest, VideoFilePlaysBackWithStamps) {
  std::string file;
  {
    VideoRecorder::Options o;
    o.fps = 8.0;
    VideoRecorder rec((dir_ / "clip").string(), cv::Size(50, 40), o);
    for (int i = 0; i < 6; ++i) rec.write(image(i));
    file = rec.path();
  }
  VideoFileCamera cam(file);
  EXPECT_NEAR(cam.fps(), 8.0, 1e-6);
  int n = 0;
  while (auto f = cam.grab()) {
    EXPECT_EQ(f->index, n);
    EXPECT_NEAR(f->stamp, n / 8.0, 1e-9);
    EXPECT_EQ(f->image.size(), cv::Size(50, 40));
    ++n;
  }
  EXPECT_EQ(n, 6);

  VideoFileCamera::Options loop;
  loop.loop = true;
  loop.fps = 2.0;
  VideoFileCamera looping(file, loop);
  for (int k = 0; k < 9; ++k) {
    const auto f = looping.grab();
    ASSERT_TRUE(f.has_value()) << k;
    EXPECT_DOUBLE_EQ(f->stamp, k / 2.0);
  }

  EXPECT_THROW(VideoFileCamera((dir_ / "missing.webm").string()), visnav::Error);
  write_text_file_atomic((dir_ / "fake.avi").string(), "definitely not a video");
  EXPECT_THROW(VideoFileCamera((dir_ / "fake.avi").string()), visnav::Error);
}

TEST_F(CameraSourcesTest, MissingDeviceIsAnError) {
  EXPECT_THROW(DeviceCamera((dir_ / "video99").string()), visnav::Error);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const visnav::Error& e) {
    return e.what();
  }
  return "no error";
}

TEST_F(CameraSourcesTest, OpenCameraSourcePicksByKind) {
  // A folder of images.
  for (int i = 0; i < 3; ++i) {
    cv::imwrite((dir_ / ("img" + std::to_string(i) + ".png")).string(), image(i));
  }
  CameraSourceOptions o;
  o.fps = 5.0;
  auto folder = open_camera_source(dir_.string(), o);
  ASSERT_NE(dynamic_cast<ImageFolderCamera*>(folder.get()), nullptr);
  for (int k = 0; k < 3; ++k) {
    const auto f = folder->grab();
    ASSERT_TRUE(f.has_value());
    EXPECT_DOUBLE_EQ(f->stamp, k / 5.0);
    EXPECT_TRUE(equal(f->image, image(k)));
  }
  EXPECT_FALSE(folder->grab().has_value());
  // Default rate of a folder without frames.csv: 10 fps.
  auto folder10 = open_camera_source(dir_.string());
  folder10->grab();
  EXPECT_DOUBLE_EQ(folder10->grab()->stamp, 0.1);

  // A short video file, whatever extension the recorder chose.
  std::string file;
  {
    VideoRecorder::Options vo;
    vo.fps = 8.0;
    VideoRecorder rec((dir_ / "clip").string(), cv::Size(50, 40), vo);
    for (int i = 0; i < 4; ++i) rec.write(image(i));
    file = rec.path();
  }
  auto video = open_camera_source(file);
  ASSERT_NE(dynamic_cast<VideoFileCamera*>(video.get()), nullptr);
  int n = 0;
  while (auto f = video->grab()) {
    EXPECT_NEAR(f->stamp, n / 8.0, 1e-9);
    ++n;
  }
  EXPECT_EQ(n, 4);
  // Extension matching ignores case.
  const fs::path upper = dir_ / ("CLIP" + fs::path(file).extension().string());
  fs::copy_file(file, upper);
  std::string ext = upper.extension().string();
  for (char& c : ext) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const fs::path upper_ext = fs::path(upper).replace_extension(ext);
  fs::rename(upper, upper_ext);
  EXPECT_NE(dynamic_cast<VideoFileCamera*>(open_camera_source(upper_ext.string()).get()), nullptr);

  // Missing paths and devices.
  for (const std::string& missing : {(dir_ / "nothing.mp4").string(), (dir_ / "nodir").string(),
                                     std::string("/dev/video97"), std::string("97")}) {
    const std::string e = error_of([&] { open_camera_source(missing); });
    EXPECT_NE(e.find("no such file, folder or device"), std::string::npos) << missing << ": " << e;
    EXPECT_NE(e.find(missing), std::string::npos) << e;
  }
  // A file that is neither a video nor a folder.
  write_text_file_atomic((dir_ / "notes.txt").string(), "hello");
  const std::string e = error_of([&] { open_camera_source((dir_ / "notes.txt").string()); });
  EXPECT_NE(e.find("neither a camera device"), std::string::npos) << e;
  // A character device that is not a camera: V4L2 cannot open it.
  EXPECT_THROW(open_camera_source("/dev/null"), visnav::Error);
  EXPECT_THROW(open_camera_source(""), visnav::Error);

  EXPECT_TRUE(is_device_spec("0"));
  EXPECT_TRUE(is_device_spec("/dev/null"));  // any character device
  EXPECT_FALSE(is_device_spec(dir_.string()));
  EXPECT_FALSE(is_device_spec(file));
  EXPECT_FALSE(is_device_spec("/dev/video97"));  // missing
  EXPECT_FALSE(is_device_spec(""));
  CameraSourceOptions bad;
  bad.fps = -1;
  EXPECT_THROW(open_camera_source(dir_.string(), bad), visnav::Error);
}

TEST(UndistortedSource, MatchesCvUndistortOnARealImage) {
  const std::string root = VISNAV_SOURCE_DIR;
  const camera::CameraCalibration calib =
      camera::read_calibration(root + "/data/chessboard/left_intrinsics.yml");
  const cv::Mat raw = cv::imread(root + "/data/chessboard/left01.jpg", cv::IMREAD_COLOR);
  ASSERT_FALSE(raw.empty());
  ASSERT_EQ(raw.size(), cv::Size(calib.intrinsics.width, calib.intrinsics.height));

  const std::string folder = (fs::temp_directory_path() / "visnav_io_undistort").string();
  fs::remove_all(folder);
  fs::create_directories(folder);
  cv::imwrite(folder + "/a.png", raw);
  cv::imwrite(folder + "/b.png", raw);

  UndistortedSource source(std::make_unique<ImageFolderCamera>(folder), calib);
  EXPECT_DOUBLE_EQ(source.intrinsics().fx, calib.intrinsics.fx);  // K kept
  const cv::Matx33d K(calib.intrinsics.fx, 0, calib.intrinsics.cx, 0, calib.intrinsics.fy,
                      calib.intrinsics.cy, 0, 0, 1);
  const std::vector<double> D(calib.distortion.k.begin(), calib.distortion.k.end());
  cv::Mat reference;
  cv::undistort(raw, reference, K, D);
  for (int k = 0; k < 2; ++k) {  // the maps are reused for every frame
    const auto f = source.grab();
    ASSERT_TRUE(f.has_value());
    ASSERT_EQ(f->image.size(), raw.size());
    cv::Mat diff;
    cv::absdiff(f->image, reference, diff);
    EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1.0) << k;
  }
  // Control: the distortion is strong (k1 = -0.27), so the raw image is far from the reference.
  EXPECT_GT(cv::norm(raw, reference, cv::NORM_L1) / static_cast<double>(raw.total()), 10.0);
  EXPECT_FALSE(source.grab().has_value());
  // The one-shot function (goal images) gives the same pixels as the source.
  EXPECT_LE(cv::norm(undistort_image(raw, calib), reference, cv::NORM_INF), 1.0);
  const std::string e = error_of([&] { undistort_image(raw(cv::Rect(0, 0, 320, 240)), calib); });
  EXPECT_NE(e.find("320x240"), std::string::npos) << e;
  EXPECT_NE(e.find("640x480"), std::string::npos) << e;

  // Told otherwise: a new camera matrix (half the focal length shows the whole sensor).
  camera::Intrinsics wide = calib.intrinsics;
  wide.fx *= 0.5;
  wide.fy *= 0.5;
  UndistortedSource::Options o;
  o.new_intrinsics = wide;
  UndistortedSource zoomed(std::make_unique<ImageFolderCamera>(folder), calib, o);
  cv::Mat reference_wide;
  cv::undistort(raw, reference_wide, K, D,
                cv::Matx33d(wide.fx, 0, wide.cx, 0, wide.fy, wide.cy, 0, 0, 1));
  const auto fz = zoomed.grab();
  ASSERT_TRUE(fz.has_value());
  EXPECT_LE(cv::norm(fz->image, reference_wide, cv::NORM_INF), 1.0);
  EXPECT_GT(cv::norm(fz->image, reference, cv::NORM_L1) / static_cast<double>(raw.total()), 10.0);
  fs::remove_all(folder);
}

TEST_F(CameraSourcesTest, UndistortedSourceRejectsAnotherSize) {
  cv::imwrite((dir_ / "a.png").string(), image(1));  // 50x40
  camera::CameraCalibration calib;                   // 640x480
  UndistortedSource source(std::make_unique<ImageFolderCamera>(dir_.string()), calib);
  const std::string e = error_of([&] { source.grab(); });
  EXPECT_NE(e.find("50x40"), std::string::npos) << e;
  EXPECT_NE(e.find("640x480"), std::string::npos) << e;

  calib.intrinsics.width = 50;
  calib.intrinsics.height = 40;
  calib.intrinsics.cx = 24.5;
  calib.intrinsics.cy = 19.5;
  UndistortedSource right_size(std::make_unique<ImageFolderCamera>(dir_.string()), calib);
  const auto f = right_size.grab();
  ASSERT_TRUE(f.has_value());
  EXPECT_TRUE(equal(f->image, image(1)));  // zero distortion, same K: identity
  EXPECT_THROW(UndistortedSource(nullptr, calib), visnav::Error);
}

TEST(NaturalLess, DigitRunsCompareAsNumbers) {
  EXPECT_TRUE(natural_less("img2.png", "img10.png"));
  EXPECT_FALSE(natural_less("img10.png", "img2.png"));
  EXPECT_TRUE(natural_less("a", "b"));
  EXPECT_TRUE(natural_less("frame_0009", "frame_0010"));
  EXPECT_TRUE(natural_less("x1", "x1a"));
  EXPECT_FALSE(natural_less("same", "same"));
  EXPECT_TRUE(natural_less("img99999999999999999999", "img100000000000000000000"));
}

}  // namespace
}  // namespace visnav::io
