#include "visnav/io/frame_writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/camera_sources.hpp"
#include "visnav/io/csv.hpp"
#include "visnav/io/json_io.hpp"

#include "../support/temp_dir_test.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

class FrameWriterTest : public test::TempDirTest {
 protected:
  FrameWriterTest() : TempDirTest("visnav_io_frames_", false) {}
};

// Noise-like content, so any lossy step would change pixels.
camera::Frame frame(int i, bool stereo) {
  camera::Frame f;
  f.image = cv::Mat(24, 32, CV_8UC3);
  cv::randu(f.image, cv::Scalar::all(0), cv::Scalar::all(256));
  f.image.at<cv::Vec3b>(0, 0) = cv::Vec3b(static_cast<uchar>(i), 0, 0);
  if (stereo) {
    f.right = cv::Mat(24, 32, CV_8UC3);
    cv::randu(f.right, cv::Scalar::all(0), cv::Scalar::all(256));
  }
  // Simulated stamps: multiples of a dt that is not exact in binary, offset from zero.
  f.stamp = 0.3 + i * 0.033333333333333333;
  f.index = 7 + i;
  return f;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST_F(FrameWriterTest, MonoRoundTripGivesIdenticalPixelsAndStamps) {
  std::vector<camera::Frame> written;
  {
    FrameWriter w((dir_ / "run" / "frames").string());  // parents are created
    for (int i = 0; i < 12; ++i) {
      written.push_back(frame(i, false));
      w.write(written.back());
    }
    EXPECT_EQ(w.frames_written(), 12u);
  }
  const fs::path folder = dir_ / "run" / "frames";
  EXPECT_TRUE(fs::exists(folder / "frame_000000.png"));
  EXPECT_TRUE(fs::exists(folder / "frame_000011.png"));
  EXPECT_FALSE(fs::exists(folder / kRightFramesFolder));
  const CsvTable csv = read_csv((folder / kFramesCsv).string());
  EXPECT_EQ(csv.header, (std::vector<std::string>{"index", "stamp", "file", "right"}));
  ASSERT_EQ(csv.rows.size(), 12u);
  EXPECT_EQ(csv.rows[3][2], "frame_000003.png");

  auto source = open_camera_source(folder.string());
  for (const camera::Frame& w : written) {
    const auto f = source->grab();
    ASSERT_TRUE(f.has_value());
    EXPECT_TRUE(identical(f->image, w.image)) << w.index;
    EXPECT_EQ(f->stamp, w.stamp) << w.index;  // bit-identical, not just close
    EXPECT_EQ(f->index, w.index);
    EXPECT_TRUE(f->right.empty());
  }
  EXPECT_FALSE(source->grab().has_value());

  // Control: without frames.csv the same folder plays at index / fps, so the stamps differ.
  ImageFolderCamera::Options plain;
  plain.use_frames_csv = false;
  ImageFolderCamera by_name(folder.string(), plain);
  EXPECT_EQ(by_name.files().size(), 12u);
  EXPECT_FALSE(by_name.from_frames_csv());
  EXPECT_NE(by_name.grab()->stamp, written[0].stamp);
}

TEST_F(FrameWriterTest, StereoRightImagesInASubfolder) {
  std::vector<camera::Frame> written;
  {
    FrameWriter w(dir_.string());
    for (int i = 0; i < 3; ++i) {
      written.push_back(frame(i, true));
      w.write(written.back());
    }
  }
  EXPECT_TRUE(fs::exists(dir_ / kRightFramesFolder / "frame_000002.png"));
  ImageFolderCamera replay(dir_.string());
  ASSERT_TRUE(replay.from_frames_csv());
  for (const camera::Frame& w : written) {
    const auto f = replay.grab();
    ASSERT_TRUE(f.has_value());
    EXPECT_TRUE(identical(f->image, w.image));
    EXPECT_TRUE(identical(f->right, w.right));
    EXPECT_EQ(f->stamp, w.stamp);
  }
  // The folder by name alone lists only the left images, and right/ is the right camera.
  ImageFolderCamera::Options plain;
  plain.use_frames_csv = false;
  EXPECT_EQ(ImageFolderCamera(dir_.string(), plain).files().size(), 3u);
  ImageFolderCamera right_camera((dir_ / kRightFramesFolder).string());
  EXPECT_TRUE(identical(right_camera.grab()->image, written[0].right));
}

TEST_F(FrameWriterTest, LoopingReplayKeepsStampsIncreasing) {
  {
    FrameWriter w(dir_.string());
    for (int i = 0; i < 3; ++i) w.write(frame(i, false));  // stamps 0.3 + k / 30
  }
  ImageFolderCamera::Options o;
  o.loop = true;
  ImageFolderCamera replay(dir_.string(), o);
  std::vector<double> stamps;
  std::vector<std::int64_t> indices;
  for (int k = 0; k < 7; ++k) {
    const auto f = replay.grab();
    ASSERT_TRUE(f.has_value());
    stamps.push_back(f->stamp);
    indices.push_back(f->index);
  }
  const double dt = 0.033333333333333333;
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(stamps[k], 0.3 + k * dt, 1e-12) << k;  // period = span + mean interval = 3 dt
    EXPECT_EQ(indices[k], 7 + k);
  }
}

TEST_F(FrameWriterTest, Errors) {
  FrameWriter w(dir_.string());
  camera::Frame empty;
  EXPECT_THROW(w.write(empty), visnav::Error);
  camera::Frame f = frame(0, false);
  f.image.convertTo(f.image, CV_32FC3);  // PNG cannot hold float pixels
  EXPECT_THROW(w.write(f), visnav::Error);
  w.close();
  EXPECT_THROW(w.write(frame(0, false)), visnav::Error);
  FrameWriter::Options bad;
  bad.png_compression = 10;
  EXPECT_THROW(FrameWriter(dir_.string(), bad), visnav::Error);
  write_text_file_atomic((dir_ / "file").string(), "x");
  EXPECT_THROW(FrameWriter((dir_ / "file").string()), visnav::Error);
}

TEST_F(FrameWriterTest, BrokenFramesCsvIsAnErrorNamingTheRow) {
  {
    FrameWriter w(dir_.string());
    for (int i = 0; i < 2; ++i) w.write(frame(i, false));
  }
  const std::string csv = (dir_ / kFramesCsv).string();
  const auto message = [&](const std::string& content) {
    write_text_file_atomic(csv, content);
    try {
      ImageFolderCamera cam(dir_.string());
    } catch (const visnav::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("index,stamp,file,right\n0,0.1,frame_000009.png,\n").find("frame_000009.png"),
            std::string::npos);
  EXPECT_NE(message("index,stamp,file,right\n0,abc,frame_000000.png,\n").find("line 2"),
            std::string::npos);
  EXPECT_NE(message("index,stamp,file,right\n0,0.2,frame_000000.png,\n1,0.1,frame_000001.png,\n")
                .find("line 3"),
            std::string::npos);
  EXPECT_NE(message("index,stamp,file,right\nx,0.1,frame_000000.png,\n").find("index 'x'"),
            std::string::npos);
  EXPECT_NE(message("index,time,file\n0,0.1,frame_000000.png\n").find("stamp"), std::string::npos);
  EXPECT_NE(message("index,stamp,file,right\n").find("no frames"), std::string::npos);
  // Control: a valid file without the optional right column.
  EXPECT_EQ(message("index,stamp,file\n0,0.5,frame_000000.png\n"), "no error");
}

}  // namespace
}  // namespace visnav::io
