#pragma once
// Real image sources implementing camera::CameraSource: a camera device, a video file, and a
// folder of image files.
#include <chrono>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "visnav/camera/frame.hpp"

namespace visnav::io {

struct DeviceCameraOptions {
  int width = 0;  ///< requested size; 0 = device default (the device may ignore it)
  int height = 0;
  double fps = 0.0;  ///< requested rate; 0 = device default
  int api = cv::CAP_ANY;
};

/// A camera device (V4L2 index or device path / URL) read through cv::VideoCapture. Stamps are
/// seconds on a steady clock since the device was opened.
class DeviceCamera : public camera::CameraSource {
 public:
  using Options = DeviceCameraOptions;
  /// visnav::Error naming the device if it cannot be opened.
  explicit DeviceCamera(int index, Options options = {});
  explicit DeviceCamera(const std::string& device, Options options = {});

  /// The next frame; std::nullopt when the device returns none.
  std::optional<camera::Frame> grab() override;
  /// The size the device actually delivers.
  cv::Size size() const;

 private:
  void configure();

  std::string name_;
  Options options_;
  cv::VideoCapture capture_;
  std::chrono::steady_clock::time_point opened_;
  std::int64_t index_ = 0;
};

struct VideoFileCameraOptions {
  double fps = 0.0;   ///< 0 = the file's frame rate (30 if unknown)
  bool loop = false;  ///< restart at the end instead of returning std::nullopt
};

/// A video file. Stamps are index / fps (the file's rate, or Options::fps if given or if the file
/// does not say), so a replay is deterministic.
class VideoFileCamera : public camera::CameraSource {
 public:
  using Options = VideoFileCameraOptions;
  /// visnav::Error naming the file if it is missing or cannot be decoded.
  explicit VideoFileCamera(const std::string& path, Options options = {});

  std::optional<camera::Frame> grab() override;
  double fps() const { return fps_; }
  /// Frame count reported by the container (may be approximate or 0 for some formats).
  std::int64_t frame_count() const { return frame_count_; }

 private:
  std::string path_;
  Options options_;
  cv::VideoCapture capture_;
  double fps_ = 30.0;
  std::int64_t frame_count_ = 0;
  std::int64_t index_ = 0;
};

struct ImageFolderCameraOptions {
  double fps = 10.0;
  bool loop = false;
  bool grey = false;  ///< read as 8-bit grey instead of BGR
};

/// The image files of a folder (png, jpg, jpeg, bmp, tif, tiff, ppm, pgm, webp), in natural
/// name order ("img2" before "img10"). Stamps are index / fps.
class ImageFolderCamera : public camera::CameraSource {
 public:
  using Options = ImageFolderCameraOptions;
  /// visnav::Error for a missing folder, a path that is not a folder, or a folder without images.
  explicit ImageFolderCamera(const std::string& folder, Options options = {});

  /// The next image; std::nullopt after the last one (unless looping). visnav::Error naming the
  /// file if an image cannot be decoded.
  std::optional<camera::Frame> grab() override;
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::string folder_;
  Options options_;
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  std::int64_t index_ = 0;
};

/// Natural ("human") order of file names: digit runs compare as numbers.
bool natural_less(const std::string& a, const std::string& b);

}  // namespace visnav::io
