#include "visnav/io/camera_sources.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/video.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

class CameraSourcesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("visnav_io_cam_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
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
