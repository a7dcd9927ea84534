#include "visnav/io/video.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::io {

namespace fs = std::filesystem;

const std::vector<VideoFormat>& default_video_formats() {
  // VP8 first: every browser plays it and it encodes ~2x faster than VP9 here. OpenCV warns on
  // stderr that the webm muxer has no tag for the fourcc, then uses the codec anyway.
  static const std::vector<VideoFormat> formats = {
      {"VP8/WebM", ".webm", {'V', 'P', '8', '0'}},
      {"VP9/WebM", ".webm", {'V', 'P', '9', '0'}},
      {"MJPG/AVI", ".avi", {'M', 'J', 'P', 'G'}},
  };
  return formats;
}

VideoRecorder::VideoRecorder(std::string path, cv::Size size, Options options)
    : requested_path_(std::move(path)), size_(size), options_(std::move(options)) {
  require(!requested_path_.empty(), "VideoRecorder: empty path");
  require(options_.fps > 0.0 && std::isfinite(options_.fps),
          "VideoRecorder: fps must be > 0, got {}", options_.fps);
  require(!options_.formats.empty(), "VideoRecorder: no video formats to try");
  require(size_.width >= 0 && size_.height >= 0, "VideoRecorder: invalid size {}x{}", size_.width,
          size_.height);
  if (size_.area() > 0) open();
}

VideoRecorder::~VideoRecorder() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; the file is as complete as it can be.
  }
}

namespace {

// OpenCV's FFmpeg backend prints a harmless warning to stderr when it opens a WebM file
// ("tag 'VP80' is not supported ... webm"); it cannot be turned off, and a CLI whose errors are
// one line on stderr must not print it. Silence fd 2 while the writer opens.
class StderrSilencer {
 public:
  StderrSilencer() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null_fd >= 0) ::dup2(null_fd, 2);
    if (null_fd >= 0) ::close(null_fd);
  }
  ~StderrSilencer() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  StderrSilencer(const StderrSilencer&) = delete;
  StderrSilencer& operator=(const StderrSilencer&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace

void VideoRecorder::open() {
  std::vector<std::string> tried;
  for (const auto& f : options_.formats) {
    const std::string file = fs::path(requested_path_).replace_extension(f.extension).string();
    const int fourcc = cv::VideoWriter::fourcc(f.fourcc[0], f.fourcc[1], f.fourcc[2], f.fourcc[3]);
    bool ok = false;
    try {
      const StderrSilencer quiet;
      ok = writer_.open(file, cv::CAP_FFMPEG, fourcc, options_.fps, size_, true);
      // OpenCV's own MJPEG writer works even where OpenCV was built without FFmpeg.
      if (!ok && fourcc == cv::VideoWriter::fourcc('M', 'J', 'P', 'G')) {
        ok = writer_.open(file, cv::CAP_OPENCV_MJPEG, fourcc, options_.fps, size_, true);
      }
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (ok && writer_.isOpened()) {
      path_ = file;
      format_name_ = f.name;
      return;
    }
    tried.push_back(f.name);
    std::error_code ec;
    fs::remove(file, ec);  // a failed attempt may leave an empty file behind
  }
  fail("VideoRecorder: cannot open '{}' with any of the formats [{}] at {}x{}", requested_path_,
       fmt::join(tried, ", "), size_.width, size_.height);
}

void VideoRecorder::write(const cv::Mat& frame) {
  require(!closed_, "VideoRecorder: write after close ('{}')", path_);
  require(!frame.empty(), "VideoRecorder: empty frame");
  require(frame.depth() == CV_8U && (frame.channels() == 3 || frame.channels() == 1),
          "VideoRecorder: frames must be 8-bit BGR or grey, got depth {} with {} channels",
          frame.depth(), frame.channels());
  if (!writer_.isOpened()) {
    if (size_.area() == 0) size_ = frame.size();
    open();
  }
  require(frame.size() == size_, "VideoRecorder: frame {} is {}x{}, the video is {}x{}", frames_,
          frame.cols, frame.rows, size_.width, size_.height);
  if (frame.channels() == 1) {
    cv::cvtColor(frame, bgr_, cv::COLOR_GRAY2BGR);
    writer_.write(bgr_);
  } else {
    writer_.write(frame);
  }
  ++frames_;
}

void VideoRecorder::close() {
  if (closed_) return;
  closed_ = true;
  if (writer_.isOpened()) writer_.release();
}

}  // namespace visnav::io
