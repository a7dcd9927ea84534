#pragma once
// Real image sources implementing camera::CameraSource: a camera device, a video file, a
// folder of image files (or of frames saved by io::FrameWriter), the factory that picks one from
// a command-line spec, and a wrapper that undistorts every frame of a calibrated camera.
#include <chrono>
#include <memory>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "visnav/camera/calibration_io.hpp"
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
  double fps = 10.0;  ///< stamps are index / fps, unless a frames.csv gives them
  bool loop = false;
  bool grey = false;  ///< read as 8-bit grey instead of BGR
  /// Replay a folder written by io::FrameWriter from its frames.csv when there is one.
  bool use_frames_csv = true;
};

/// The image files of a folder (png, jpg, jpeg, bmp, tif, tiff, ppm, pgm, webp), in natural
/// name order ("img2" before "img10"). Stamps are index / fps.
///
/// A folder with a `frames.csv` (columns index, stamp, file, right; see io::FrameWriter) is
/// replayed from it instead: its files in its row order, with its indices and stamps, and the
/// `right` image (if named) in Frame::right, so a saved run replays with the stamps it was
/// recorded with. When looping such a folder, lap k adds k * rows to the index and k times the
/// recording's period (span + mean frame interval) to the stamps, so both keep increasing.
class ImageFolderCamera : public camera::CameraSource {
 public:
  using Options = ImageFolderCameraOptions;
  /// visnav::Error for a missing folder, a path that is not a folder, or a folder without images;
  /// for a frames.csv, one naming the file and row that is malformed or names a missing image.
  explicit ImageFolderCamera(const std::string& folder, Options options = {});

  /// The next image; std::nullopt after the last one (unless looping). visnav::Error naming the
  /// file if an image cannot be decoded.
  std::optional<camera::Frame> grab() override;
  const std::vector<std::string>& files() const { return files_; }
  /// True when the frames come from a frames.csv.
  bool from_frames_csv() const { return !stamps_.empty(); }

 private:
  void read_frames_csv(const std::string& csv);
  cv::Mat read_image(const std::string& file) const;

  std::string folder_;
  Options options_;
  std::vector<std::string> files_;
  // From frames.csv only (same length as files_; right_ entries may be empty).
  std::vector<std::string> right_;
  std::vector<double> stamps_;
  std::vector<std::int64_t> indices_;
  std::size_t next_ = 0;
  std::int64_t index_ = 0;
  std::int64_t lap_ = 0;
};

/// Natural ("human") order of file names: digit runs compare as numbers.
bool natural_less(const std::string& a, const std::string& b);

// ---- choosing a source from a command-line spec --------------------------------------------

struct CameraSourceOptions {
  /// 0 = the source's own rate: the device's default, the video file's rate, the image folder's
  /// frames.csv stamps or 10 fps. A positive value is requested from a device and sets the
  /// stamps (index / fps) of a video file or a folder without frames.csv.
  double fps = 0.0;
  int width = 0;  ///< devices only: requested size, 0 = device default
  int height = 0;
  bool loop = false;  ///< video files and image folders: restart at the end
  bool grey = false;  ///< image folders: read as 8-bit grey
};

/// Opens the source a spec names:
///   /dev/videoN, another character device, or a bare integer N (= /dev/videoN): DeviceCamera
///     through V4L2 (cv::CAP_V4L2);
///   a folder: ImageFolderCamera (replaying frames.csv if present);
///   a file with a video extension (mp4, avi, mkv, webm, mov, m4v, mpg, mpeg, ogv, wmv, flv,
///     mjpeg): VideoFileCamera.
/// visnav::Error: "no such file, folder or device" for a missing path; a file of another kind,
/// or a device that cannot be opened, is an error naming it.
std::unique_ptr<camera::CameraSource> open_camera_source(const std::string& spec,
                                                         const CameraSourceOptions& options = {});

/// True if open_camera_source() would open `spec` as a live device (a bare integer, or an
/// existing character device such as /dev/video0): frames arrive in real time, not on demand.
bool is_device_spec(const std::string& spec);

// ---- undistortion -------------------------------------------------------------------------

struct UndistortedSourceOptions {
  /// The camera matrix of the undistorted images; unset = keep the calibration's K (the image
  /// keeps its size and focal length; the borders that come from outside the sensor are black).
  std::optional<camera::Intrinsics> new_intrinsics;
  int interpolation = 1;  ///< cv::INTER_LINEAR, as cv::undistort
};

/// Undistorts one image taken with the calibrated camera (e.g. a goal image), exactly as
/// UndistortedSource undistorts frames. visnav::Error naming both sizes if the image's size
/// differs from the calibration's.
cv::Mat undistort_image(const cv::Mat& image, const camera::CameraCalibration& calibration,
                        const UndistortedSourceOptions& options = {});

/// Undistorts every frame of another source with maps computed once
/// (cv::initUndistortRectifyMap + cv::remap, as cv::undistort does per call).
class UndistortedSource : public camera::CameraSource {
 public:
  using Options = UndistortedSourceOptions;
  /// visnav::Error for a null source or invalid intrinsics.
  UndistortedSource(std::unique_ptr<camera::CameraSource> source,
                    const camera::CameraCalibration& calibration, Options options = {});

  /// The next undistorted frame; std::nullopt when the source has none. visnav::Error naming
  /// both sizes if the frame's size differs from the calibration's, or if the frame is stereo
  /// (a stereo source delivers rectified pairs already).
  std::optional<camera::Frame> grab() override;
  /// The pinhole camera (no distortion) of the frames grab() returns.
  const camera::Intrinsics& intrinsics() const { return output_; }

 private:
  std::unique_ptr<camera::CameraSource> source_;
  cv::Size size_;
  camera::Intrinsics output_;
  int interpolation_;
  cv::Mat map1_, map2_;
};

}  // namespace visnav::io
