#pragma once
// Records the camera view (BGR frames of one fixed size) to a video browsers can play. Tries
// VP8 in .webm, then VP9 in .webm (both through OpenCV's FFmpeg backend), then MJPG in .avi,
// and reports the file actually written.
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

namespace visnav::io {

/// A container + codec to try, in order.
struct VideoFormat {
  std::string name;       ///< e.g. "VP8/WebM"
  std::string extension;  ///< ".webm"
  char fourcc[4];         ///< e.g. {'V','P','8','0'}
};

/// The default preference list: VP8/WebM, VP9/WebM, MJPG/AVI.
const std::vector<VideoFormat>& default_video_formats();

class VideoRecorder {
 public:
  struct Options {
    double fps = 10.0;
    std::vector<VideoFormat> formats = default_video_formats();
  };

  /// `path` is the file name with or without extension ("run/camera" or "run/camera.webm"); the
  /// extension is replaced by the chosen format's. `size` fixes the frame size; an empty size
  /// takes it from the first frame. The file is opened at the first frame (or here, if `size`
  /// is given): visnav::Error if no format can be opened.
  VideoRecorder(std::string path, cv::Size size, Options options);
  VideoRecorder(std::string path, cv::Size size)
      : VideoRecorder(std::move(path), size, Options{}) {}
  ~VideoRecorder();
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  /// Appends one 8-bit BGR (or grey, converted) frame. visnav::Error for a frame of another size
  /// or type, or after close().
  void write(const cv::Mat& frame);
  /// Finishes the file (also done by the destructor). Idempotent.
  void close();

  /// The file actually written (empty until opened).
  const std::string& path() const { return path_; }
  /// The format actually used, e.g. "VP8/WebM" (empty until opened).
  const std::string& format_name() const { return format_name_; }
  int frames_written() const { return frames_; }
  cv::Size frame_size() const { return size_; }
  bool is_open() const { return writer_.isOpened(); }

 private:
  void open();

  std::string requested_path_;
  cv::Size size_;
  Options options_;
  cv::VideoWriter writer_;
  std::string path_;
  std::string format_name_;
  int frames_ = 0;
  bool closed_ = false;
  cv::Mat bgr_;  // reused conversion buffer
};

}  // namespace visnav::io
