#include "visnav/io/camera_sources.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/error.hpp"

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
bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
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

std::optional<camera::Frame> ImageFolderCamera::grab() {
  if (next_ >= files_.size()) {
    if (!options_.loop) return std::nullopt;
    next_ = 0;
  }
  const std::string& file = files_[next_++];
  camera::Frame f;
  try {
    f.image = cv::imread(file, options_.grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    fail("cannot read image '{}': {}", file, e.what());
  }
  require(!f.image.empty(), "cannot read image '{}' (not a valid image file?)", file);
  f.stamp = static_cast<double>(index_) / options_.fps;
  f.index = index_++;
  return f;
}

}  // namespace visnav::io
