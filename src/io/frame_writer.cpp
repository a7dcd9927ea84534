#include "visnav/io/frame_writer.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/csv.hpp"

namespace visnav::io {

namespace fs = std::filesystem;

FrameWriter::FrameWriter(const std::string& folder, Options options)
    : folder_(folder), options_(options) {
  require(options_.png_compression >= 0 && options_.png_compression <= 9,
          "frame writer: PNG compression {} is not in 0-9", options_.png_compression);
  std::error_code ec;
  fs::create_directories(folder_, ec);
  require(!ec && fs::is_directory(folder_, ec), "frame writer: cannot create folder '{}': {}",
          folder_, ec ? ec.message() : "not a folder");
  csv_ = std::make_unique<CsvWriter>((fs::path(folder_) / kFramesCsv).string(),
                                     std::vector<std::string>{"index", "stamp", "file", "right"});
}

FrameWriter::~FrameWriter() {
  try {
    close();
  } catch (const Error&) {  // a destructor must not throw; close() explicitly to see errors
  }
}

namespace {
void write_png(const fs::path& file, const cv::Mat& image, int compression) {
  require(!image.empty(), "frame writer: empty image for '{}'", file.string());
  // imwrite would silently convert other depths to 8 bits (lossy), and the replay reads 8-bit
  // BGR or grey: accept exactly what a Frame holds.
  require(image.type() == CV_8UC3 || image.type() == CV_8UC1,
          "frame writer: '{}' would be {}x{} with {} channels of depth {}; frames must be 8-bit "
          "BGR or grey",
          file.string(), image.cols, image.rows, image.channels(), image.depth());
  bool ok = false;
  try {
    ok = cv::imwrite(file.string(), image, {cv::IMWRITE_PNG_COMPRESSION, compression});
  } catch (const cv::Exception& e) {
    fail("frame writer: cannot write '{}' ({}x{}, type {}): {}", file.string(), image.cols,
         image.rows, image.type(), e.what());
  }
  require(ok, "frame writer: cannot write '{}'", file.string());
}
}  // namespace

void FrameWriter::write(const camera::Frame& frame) {
  require(csv_ != nullptr, "frame writer '{}': write() after close()", folder_);
  const std::string name = fmt::format("frame_{:06d}.png", written_);
  write_png(fs::path(folder_) / name, frame.image, options_.png_compression);
  std::string right;
  if (!frame.right.empty()) {
    const fs::path dir = fs::path(folder_) / kRightFramesFolder;
    std::error_code ec;
    fs::create_directories(dir, ec);
    require(!ec, "frame writer: cannot create folder '{}': {}", dir.string(), ec.message());
    right = (fs::path(kRightFramesFolder) / name).string();
    write_png(fs::path(folder_) / right, frame.right, options_.png_compression);
  }
  csv_->row(std::vector<CsvCell>{frame.index, frame.stamp, name, right});
  csv_->flush();
  ++written_;
}

void FrameWriter::close() {
  if (!csv_) return;
  auto csv = std::move(csv_);
  csv->close();
}

}  // namespace visnav::io
