#include "visnav/io/camera_sources.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/csv.hpp"
#include "visnav/io/frame_writer.hpp"

namespace visnav::io {

namespace fs = std::filesystem;

// ---- DeviceCamera -------------------------------------------------------------------------

DeviceCamera::DeviceCamera(int index, Options options)
    : name_("camera device " + std::to_string(index)), options_(options) {
  if (!capture_.open(index, options_.api)) fail("cannot open {}", name_);
  configure();
}

DeviceCamera::DeviceCamera(const std::string& device, Options options)
    : name_("camera device '" + device + "'"), options_(options) {
  if (!capture_.open(device, options_.api)) fail("cannot open {}", name_);
  configure();
}

void DeviceCamera::configure() {
  require(options_.width >= 0 && options_.height >= 0 && options_.fps >= 0.0,
          "{}: invalid requested size {}x{} or fps {}", name_, options_.width, options_.height,
          options_.fps);
  if (options_.width > 0) capture_.set(cv::CAP_PROP_FRAME_WIDTH, options_.width);
  if (options_.height > 0) capture_.set(cv::CAP_PROP_FRAME_HEIGHT, options_.height);
  if (options_.fps > 0) capture_.set(cv::CAP_PROP_FPS, options_.fps);
  opened_ = std::chrono::steady_clock::now();
}

std::optional<camera::Frame> DeviceCamera::grab() {
  camera::Frame f;
  if (!capture_.read(f.image) || f.image.empty()) return std::nullopt;
  f.stamp = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  f.index = index_++;
  return f;
}

cv::Size DeviceCamera::size() const {
  return {static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)),
          static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT))};
}

// ---- VideoFileCamera ----------------------------------------------------------------------

VideoFileCamera::VideoFileCamera(const std::string& path, Options options)
    : path_(path), options_(options) {
  std::error_code ec;
  require(fs::is_regular_file(path_, ec), "video file '{}' does not exist", path_);
  require(options_.fps >= 0.0 && std::isfinite(options_.fps), "video file '{}': invalid fps {}",
          path_, options_.fps);
  if (!capture_.open(path_, cv::CAP_ANY)) fail("cannot decode video file '{}'", path_);
  const double file_fps = capture_.get(cv::CAP_PROP_FPS);
  fps_ =
      options_.fps > 0 ? options_.fps : (std::isfinite(file_fps) && file_fps > 0 ? file_fps : 30.0);
  const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  frame_count_ = std::isfinite(n) && n > 0 ? static_cast<std::int64_t>(n) : 0;
}

std::optional<camera::Frame> VideoFileCamera::grab() {
  camera::Frame f;
  if (!capture_.read(f.image) || f.image.empty()) {
    if (!options_.loop || index_ == 0) return std::nullopt;
    capture_.release();
    if (!capture_.open(path_, cv::CAP_ANY) || !capture_.read(f.image) || f.image.empty()) {
      return std::nullopt;
    }
  }
  f.stamp = static_cast<double>(index_) / fps_;
  f.index = index_++;
  return f;
}

// ---- ImageFolderCamera --------------------------------------------------------------------

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      // Compare numerically without overflow: skip leading zeros, then by length, then digits.
      std::size_t ia = i, jb = j;
      while (ia + 1 < i2 && a[ia] == '0') ++ia;
      while (jb + 1 < j2 && b[jb] == '0') ++jb;
      const std::string_view na(a.data() + ia, i2 - ia), nb(b.data() + jb, j2 - jb);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      if (i2 - i != j2 - j) return i2 - i < j2 - j;  // "01" before "1"? keep it total
      i = i2;
      j = j2;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

namespace {
std::string lower_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool is_image_file(const fs::path& p) {
  const std::string ext = lower_extension(p);
  static const char* kExt[] = {".png",  ".jpg", ".jpeg", ".bmp", ".tif",
                               ".tiff", ".ppm", ".pgm",  ".webp"};
  return std::any_of(std::begin(kExt), std::end(kExt), [&](const char* e) { return ext == e; });
}
}  // namespace

ImageFolderCamera::ImageFolderCamera(const std::string& folder, Options options)
    : folder_(folder), options_(options) {
  require(options_.fps > 0.0 && std::isfinite(options_.fps), "image folder '{}': fps must be > 0",
          folder_);
  std::error_code ec;
  require(fs::exists(folder_, ec), "image folder '{}' does not exist", folder_);
  require(fs::is_directory(folder_, ec), "'{}' is not a folder", folder_);
  const fs::path csv = fs::path(folder_) / kFramesCsv;
  if (options_.use_frames_csv && fs::is_regular_file(csv, ec)) {
    read_frames_csv(csv.string());
    return;
  }
  for (const auto& entry : fs::directory_iterator(folder_, ec)) {
    if (entry.is_regular_file(ec) && is_image_file(entry.path())) {
      files_.push_back(entry.path().string());
    }
  }
  if (ec) fail("cannot list image folder '{}': {}", folder_, ec.message());
  require(!files_.empty(),
          "image folder '{}' has no image files (png, jpg, jpeg, bmp, tif, tiff, ppm, pgm, webp)",
          folder_);
  std::sort(files_.begin(), files_.end(), [](const std::string& a, const std::string& b) {
    return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
}

void ImageFolderCamera::read_frames_csv(const std::string& csv) {
  const CsvTable table = read_csv(csv);
  std::size_t c_index = 0, c_stamp = 0, c_file = 0;
  try {
    c_index = table.column("index");
    c_stamp = table.column("stamp");
    c_file = table.column("file");
  } catch (const Error& e) {
    fail("'{}': {} (expected index, stamp, file[, right] as io::FrameWriter writes)", csv,
         e.what());
  }
  const auto it = std::find(table.header.begin(), table.header.end(), "right");
  const bool has_right = it != table.header.end();
  const std::size_t c_right = has_right ? static_cast<std::size_t>(it - table.header.begin()) : 0;
  require(!table.rows.empty(), "'{}' lists no frames", csv);
  std::error_code ec;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const int line = static_cast<int>(r) + 2;
    double stamp = 0.0;
    std::int64_t index = 0;
    try {
      stamp = parse_double(row[c_stamp]);
    } catch (const Error&) {
      fail("'{}' line {}: stamp '{}' is not a number", csv, line, row[c_stamp]);
    }
    const std::string& idx = row[c_index];
    const auto res = std::from_chars(idx.data(), idx.data() + idx.size(), index);
    require(!idx.empty() && res.ec == std::errc() && res.ptr == idx.data() + idx.size(),
            "'{}' line {}: index '{}' is not an integer", csv, line, idx);
    require(std::isfinite(stamp), "'{}' line {}: stamp {} is not finite", csv, line, stamp);
    // Not one require(): its message arguments are evaluated first, and back() of the empty
    // vector on the first row is undefined (found by fuzz_frames_csv under UBSan).
    if (!stamps_.empty() && stamp < stamps_.back())
      fail("'{}' line {}: stamp {} is before {}", csv, line, stamp, stamps_.back());
    const fs::path file = fs::path(folder_) / row[c_file];
    require(!row[c_file].empty() && fs::is_regular_file(file, ec),
            "'{}' line {}: image '{}' does not exist", csv, line, file.string());
    std::string right;
    if (has_right && !row[c_right].empty()) {
      right = (fs::path(folder_) / row[c_right]).string();
      require(fs::is_regular_file(right, ec), "'{}' line {}: right image '{}' does not exist", csv,
              line, right);
    }
    files_.push_back(file.string());
    right_.push_back(std::move(right));
    stamps_.push_back(stamp);
    indices_.push_back(index);
  }
}

cv::Mat ImageFolderCamera::read_image(const std::string& file) const {
  cv::Mat image;
  try {
    // IMREAD_UNCHANGED would keep alpha / 16 bits; the loop expects 8-bit BGR or grey.
    image = cv::imread(file, options_.grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    fail("cannot read image '{}': {}", file, e.what());
  }
  require(!image.empty(), "cannot read image '{}' (not a valid image file?)", file);
  return image;
}

std::optional<camera::Frame> ImageFolderCamera::grab() {
  if (next_ >= files_.size()) {
    if (!options_.loop) return std::nullopt;
    next_ = 0;
    ++lap_;
  }
  const std::size_t k = next_++;
  camera::Frame f;
  f.image = read_image(files_[k]);
  if (from_frames_csv()) {
    const std::size_t n = stamps_.size();
    const double span = stamps_.back() - stamps_.front();
    const double period = n > 1 ? span + span / static_cast<double>(n - 1) : 1.0 / options_.fps;
    f.stamp = stamps_[k] + static_cast<double>(lap_) * period;
    f.index = indices_[k] + lap_ * static_cast<std::int64_t>(n);
    if (!right_[k].empty()) f.right = read_image(right_[k]);
  } else {
    f.stamp = static_cast<double>(index_) / options_.fps;
    f.index = index_;
  }
  ++index_;
  return f;
}

// ---- open_camera_source -------------------------------------------------------------------

namespace {

constexpr const char* kVideoExtensions[] = {".mp4", ".avi",  ".mkv", ".webm", ".mov", ".m4v",
                                            ".mpg", ".mpeg", ".ogv", ".wmv",  ".flv", ".mjpeg"};

bool is_video_file(const fs::path& p) {
  const std::string ext = lower_extension(p);
  return std::any_of(std::begin(kVideoExtensions), std::end(kVideoExtensions),
                     [&](const char* e) { return ext == e; });
}

// A V4L2 index: /dev/videoN with N small enough for an int.
bool is_integer(const std::string& s) {
  return !s.empty() && s.size() < 6 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

bool is_device_spec(const std::string& spec) {
  std::error_code ec;
  return is_integer(spec) || (!spec.empty() && fs::is_character_file(spec, ec));
}

std::unique_ptr<camera::CameraSource> open_camera_source(const std::string& spec,
                                                         const CameraSourceOptions& options) {
  require(std::isfinite(options.fps) && options.fps >= 0.0,
          "camera source '{}': fps {} must be >= 0", spec, options.fps);
  require(!spec.empty(), "empty camera source (a /dev/videoN device, a folder or a video file)");
  DeviceCamera::Options device;
  device.width = options.width;
  device.height = options.height;
  device.fps = options.fps;
  device.api = cv::CAP_V4L2;
  std::error_code ec;
  if (is_integer(spec)) {
    const std::string path = "/dev/video" + spec;
    require(fs::exists(path, ec), "camera source '{}' ({}): no such file, folder or device", spec,
            path);
    return std::make_unique<DeviceCamera>(std::stoi(spec), device);
  }
  require(fs::exists(spec, ec), "camera source '{}': no such file, folder or device", spec);
  if (fs::is_character_file(spec, ec)) return std::make_unique<DeviceCamera>(spec, device);
  if (fs::is_directory(spec, ec)) {
    ImageFolderCamera::Options folder;
    if (options.fps > 0) folder.fps = options.fps;
    folder.loop = options.loop;
    folder.grey = options.grey;
    return std::make_unique<ImageFolderCamera>(spec, folder);
  }
  if (fs::is_regular_file(spec, ec) && is_video_file(spec)) {
    VideoFileCamera::Options video;
    video.fps = options.fps;
    video.loop = options.loop;
    return std::make_unique<VideoFileCamera>(spec, video);
  }
  fail(
      "camera source '{}' is neither a camera device, a folder of images nor a video file "
      "(mp4, avi, mkv, webm, mov, m4v, mpg, mpeg, ogv, wmv, flv, mjpeg)",
      spec);
}

// ---- UndistortedSource --------------------------------------------------------------------

namespace {
cv::Mat camera_matrix(const camera::Intrinsics& k) {
  cv::Mat m;
  cv::eigen2cv(k.matrix(), m);
  return m;
}

/// The output intrinsics and the maps, shared by UndistortedSource and undistort_image().
camera::Intrinsics undistortion_maps(const camera::CameraCalibration& calibration,
                                     const UndistortedSourceOptions& options, cv::Mat& map1,
                                     cv::Mat& map2) {
  const camera::Intrinsics& k = calibration.intrinsics;
  k.validate();
  const camera::Intrinsics output = options.new_intrinsics.value_or(k);
  output.validate();
  require(output.width == k.width && output.height == k.height,
          "undistortion: new intrinsics are for {}x{}, the calibration for {}x{}", output.width,
          output.height, k.width, k.height);
  const std::vector<double> dist(calibration.distortion.k.begin(), calibration.distortion.k.end());
  // CV_16SC2 fixed-point maps: what cv::undistort uses internally, and faster to remap.
  cv::initUndistortRectifyMap(camera_matrix(k), dist, cv::Mat(), camera_matrix(output),
                              cv::Size(k.width, k.height), CV_16SC2, map1, map2);
  return output;
}
}  // namespace

cv::Mat undistort_image(const cv::Mat& image, const camera::CameraCalibration& calibration,
                        const UndistortedSourceOptions& options) {
  const camera::Intrinsics& k = calibration.intrinsics;
  require(!image.empty(), "undistort: empty image");
  require(image.cols == k.width && image.rows == k.height,
          "undistort: the image is {}x{} but the calibration is for {}x{} images", image.cols,
          image.rows, k.width, k.height);
  cv::Mat map1, map2, out;
  undistortion_maps(calibration, options, map1, map2);
  cv::remap(image, out, map1, map2, options.interpolation, cv::BORDER_CONSTANT);
  return out;
}

UndistortedSource::UndistortedSource(std::unique_ptr<camera::CameraSource> source,
                                     const camera::CameraCalibration& calibration, Options options)
    : source_(std::move(source)),
      size_(calibration.intrinsics.width, calibration.intrinsics.height),
      interpolation_(options.interpolation) {
  require(source_ != nullptr, "UndistortedSource: no source");
  output_ = undistortion_maps(calibration, options, map1_, map2_);
}

std::optional<camera::Frame> UndistortedSource::grab() {
  std::optional<camera::Frame> frame = source_->grab();
  if (!frame) return frame;
  require(frame->image.size() == size_,
          "frame {} is {}x{} but the calibration is for {}x{} images (wrong --calib file, or "
          "a camera delivering another size?)",
          frame->index, frame->image.cols, frame->image.rows, size_.width, size_.height);
  require(frame->right.empty(),
          "frame {} is a stereo pair: undistortion with one camera's calibration is for mono "
          "sources (stereo pairs arrive rectified)",
          frame->index);
  cv::Mat out;
  cv::remap(frame->image, out, map1_, map2_, interpolation_, cv::BORDER_CONSTANT);
  frame->image = out;
  return frame;
}

}  // namespace visnav::io
