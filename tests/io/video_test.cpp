#include "visnav/io/video.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "visnav/core/error.hpp"

#include "../support/temp_dir_test.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

class VideoTest : public test::TempDirTest {
 protected:
  VideoTest() : TempDirTest("visnav_io_video_") {}
};

cv::Mat test_frame(int i, cv::Size size) {
  cv::Mat m(size, CV_8UC3, cv::Scalar(40 + 15 * i, 90, 200 - 10 * i));
  cv::circle(m, {10 + 12 * i, size.height / 2}, 12, cv::Scalar(0, 0, 255), -1);
  return m;
}

struct ReadBack {
  int frames = 0;
  cv::Size size;
  std::vector<cv::Scalar> means;
};

ReadBack read_back(const std::string& file) {
  ReadBack r;
  cv::VideoCapture cap(file);
  cv::Mat f;
  while (cap.read(f)) {
    ++r.frames;
    r.size = f.size();
    r.means.push_back(cv::mean(f));
  }
  return r;
}

TEST_F(VideoTest, DefaultFormatRoundTrips) {
  const cv::Size size(160, 120);
  std::string written;
  {
    VideoRecorder rec((dir_ / "camera").string(), size);
    ASSERT_TRUE(rec.is_open());
    for (int i = 0; i < 10; ++i) rec.write(test_frame(i, size));
    EXPECT_EQ(rec.frames_written(), 10);
    written = rec.path();
    // The extension names the format actually used.
    const auto& formats = default_video_formats();
    const auto it = std::find_if(formats.begin(), formats.end(),
                                 [&](const VideoFormat& f) { return f.name == rec.format_name(); });
    ASSERT_NE(it, formats.end()) << rec.format_name();
    EXPECT_EQ(fs::path(written).extension(), it->extension);
    std::cout << "video format used: " << rec.format_name() << " -> " << written << "\n";
  }
  ASSERT_TRUE(fs::exists(written));
  const ReadBack r = read_back(written);
  EXPECT_EQ(r.frames, 10);
  EXPECT_EQ(r.size, size);
  // Lossy, but the colours must survive: frame 5's blue channel mean is near what was written.
  ASSERT_EQ(r.means.size(), 10u);
  const cv::Scalar expected = cv::mean(test_frame(5, size));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.means[5][c], expected[c], 12.0) << c;
}

TEST_F(VideoTest, WrongFrameSizeOrTypeIsAnError) {
  VideoRecorder rec((dir_ / "camera.webm").string(), cv::Size(64, 48));
  rec.write(test_frame(0, {64, 48}));
  EXPECT_THROW(rec.write(test_frame(0, {65, 48})), visnav::Error);
  EXPECT_THROW(rec.write(cv::Mat(48, 64, CV_32FC3, cv::Scalar(0))), visnav::Error);
  EXPECT_THROW(rec.write(cv::Mat()), visnav::Error);
  rec.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(128)));  // grey is converted
  EXPECT_EQ(rec.frames_written(), 2);
  rec.close();
  EXPECT_THROW(rec.write(test_frame(0, {64, 48})), visnav::Error);
  EXPECT_EQ(read_back(rec.path()).frames, 2);
}

TEST_F(VideoTest, SizeFromFirstFrameAndFallback) {
  VideoRecorder::Options o;
  o.fps = 5;
  // An unusable first format (unknown container): the recorder must fall back to the next.
  o.formats = {{"bogus", ".zzz-unknown", {'Z', 'Z', 'Z', 'Z'}},
               {"MJPG/AVI", ".avi", {'M', 'J', 'P', 'G'}}};
  std::string written;
  {
    VideoRecorder rec((dir_ / "view.webm").string(), cv::Size(), o);
    EXPECT_FALSE(rec.is_open());
    for (int i = 0; i < 4; ++i) rec.write(test_frame(i, {96, 64}));
    EXPECT_EQ(rec.format_name(), "MJPG/AVI");
    EXPECT_EQ(rec.frame_size(), cv::Size(96, 64));
    written = rec.path();
  }
  EXPECT_EQ(fs::path(written).filename(), "view.avi");
  EXPECT_FALSE(fs::exists(dir_ / "view.zzz-unknown"));
  const ReadBack r = read_back(written);
  EXPECT_EQ(r.frames, 4);
  EXPECT_EQ(r.size, cv::Size(96, 64));

  VideoRecorder::Options none;
  none.formats = {{"bogus", ".zzz-unknown", {'Z', 'Z', 'Z', 'Z'}}};
  EXPECT_THROW(VideoRecorder((dir_ / "x").string(), cv::Size(32, 32), none), visnav::Error);
  VideoRecorder::Options bad_fps;
  bad_fps.fps = 0;
  EXPECT_THROW(VideoRecorder((dir_ / "y").string(), cv::Size(32, 32), bad_fps), visnav::Error);
}

}  // namespace
}  // namespace visnav::io
