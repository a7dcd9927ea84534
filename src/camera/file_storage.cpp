#include "visnav/camera/file_storage.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "visnav/core/error.hpp"

namespace visnav::camera {

namespace {

bool blank_or_comment(const std::string& rest) {
  const auto i = rest.find_first_not_of(" \t\r");
  return i == std::string::npos || rest[i] == '#';
}

}  // namespace

std::string opencv_reason(const cv::Exception& e) {
  std::string r = e.err.empty() ? e.msg : e.err;
  std::replace(r.begin(), r.end(), '\n', ' ');
  return r;
}

void check_file_storage_layout(const std::string& text, const std::string& path) {
  // OpenCV reads line by line into C strings: after a NUL byte its YAML parser lost its place
  // and looped (fuzz_calibration: "%YAML:1.0\0\nimage_width: 1\n   - a\n,\n").
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    fail("{}: line {}: a NUL byte; not a text file", path,
         1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] == '<' || text[first] == '{') return;
  std::istringstream in(text);
  std::string line;
  bool document_start = true;  // the next line of content is a document's top level
  for (int number = 1; std::getline(in, line); ++number) {
    const auto column = line.find_first_not_of(" \t\r");
    if (column == std::string::npos || line[column] == '#') continue;
    if (column == 0 && line[0] == '%') continue;  // a directive: %YAML:1.0
    const std::string content = line.substr(column);
    if (content.rfind("---", 0) == 0 || content.rfind("...", 0) == 0) {
      if (!blank_or_comment(content.substr(3)))
        fail("{}: line {}: content after '{}' on the same line; OpenCV's YAML reader needs the "
             "document on the lines after it",
             path, number, content.substr(0, 3));
      document_start = true;
      continue;
    }
    if (document_start && column != 0)
      fail("{}: line {}: the top level starts in column {}; OpenCV's YAML reader needs it in "
           "column 1",
           path, number, column + 1);
    document_start = false;
  }
}

cv::FileStorage open_file_storage(const std::string& path, const std::string& what) {
  std::error_code ec;
  require(std::filesystem::is_regular_file(path, ec), "{}: no such file (expected {})", path,
          what);
  std::ifstream in(path, std::ios::binary);
  require(static_cast<bool>(in), "{}: cannot be read (expected {})", path, what);
  std::ostringstream text;
  text << in.rdbuf();
  check_file_storage_layout(text.str(), path);
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      fail("{}: cannot be opened as {} (OpenCV FileStorage YAML or XML)", path, what);
  } catch (const cv::Exception& e) {
    fail("{}: malformed {}: {}", path, what, opencv_reason(e));
  } catch (const std::exception& e) {  // OpenCV's parser throws std::length_error on some input
    fail("{}: malformed {}: {}", path, what, e.what());
  }
  if (!fs.root().isMap()) fail("{}: not {}: the top level must be a map of fields", path, what);
  return fs;
}

}  // namespace visnav::camera
