#include "visnav/camera/file_storage.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "visnav/core/error.hpp"

namespace visnav::camera {
namespace {

using namespace std::string_literals;

// The visnav::Error message of `f()`, or "" if it returns.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string layout_error(const std::string& text) {
  return error_of([&] { check_file_storage_layout(text, "f.yml"); });
}

// Each of these made OpenCV 4.6's YAML parser loop forever (checked by hand with a bare
// cv::FileStorage::open; the first is the fuzzer's find, minimised): the top level is indented
// and a later, less indented key holds a block sequence.
TEST(FileStorageLayout, RefusesTheLayoutsOnWhichOpenCvHangs) {
  EXPECT_EQ(layout_error("%YAML:1.0\n---p: 0\ns:\n-\n"),
            "f.yml: line 2: content after '---' on the same line; OpenCV's YAML reader needs the "
            "document on the lines after it");
  EXPECT_NE(layout_error("%YAML:1.0\n--- p: 0\ns:\n-\n").find("line 2: content after '---'"),
            std::string::npos);
  EXPECT_EQ(layout_error("%YAML:1.0\n---\n  p: 0\ns:\n-\n"),
            "f.yml: line 3: the top level starts in column 3; OpenCV's YAML reader needs it in "
            "column 1");
  EXPECT_NE(layout_error("%YAML:1.0\n  p: 0\ns:\n-\n").find("line 2: the top level"),
            std::string::npos);
  EXPECT_NE(layout_error("%YAML:1.0\n  ---p: 0\ns:\n-\n").find("line 2: content after"),
            std::string::npos);
  // A NUL byte (fuzz_calibration's find, minimised by hand).
  EXPECT_EQ(layout_error("%YAML:1.0\0\nimage_width: 1\n   - a\n,\n"s),
            "f.yml: line 1: a NUL byte; not a text file");
  EXPECT_EQ(layout_error("<?xml?>\n<a>\0</a>\n"s),
            "f.yml: line 2: a NUL byte; not a text file");
}

TEST(FileStorageLayout, AcceptsWhatOpenCvWritesAndCommonHandWrittenFiles) {
  EXPECT_EQ(layout_error("%YAML:1.0\n---\nimage_width: 640\ncamera_matrix: !!opencv-matrix\n"
                         "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 2. ]\n"),
            "");
  EXPECT_EQ(layout_error("# a comment\n\n%YAML:1.0\n--- # the document\n  # indented comment\n"
                         "a: 1\nb:\n  - 1\n...\n---\nc: [1,\n  2]\n"),
            "");
  EXPECT_EQ(layout_error("%YAML:1.0\r\n---\r\na: 1\r\n"), "");  // CRLF line ends
  EXPECT_EQ(layout_error(""), "");
  // XML and JSON are not YAML: their indentation means nothing to the check.
  EXPECT_EQ(layout_error("  <?xml version=\"1.0\"?>\n<opencv_storage>\n</opencv_storage>\n"), "");
  EXPECT_EQ(layout_error("{\n    \"a\": 1\n}\n"), "");
}

class FileStorageOpen : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("visnav_fs_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string open_error(const std::string& path) {
    return error_of([&] { open_file_storage(path, "a test file"); });
  }
  std::filesystem::path dir_;
};

TEST_F(FileStorageOpen, ReadsAMapAndNamesEveryProblem) {
  const std::string good = write("good.yml", "%YAML:1.0\n---\na: 3\n");
  EXPECT_EQ(static_cast<int>(open_file_storage(good, "a test file")["a"]), 3);

  const std::string missing = (dir_ / "missing.yml").string();
  EXPECT_EQ(open_error(missing), missing + ": no such file (expected a test file)");
  EXPECT_EQ(open_error(dir_.string()), dir_.string() + ": no such file (expected a test file)");
  const std::string hang = write("hang.yml", "%YAML:1.0\n--- p: 0\ns:\n  - 1\n");
  EXPECT_NE(open_error(hang).find(hang + ": line 2: content after '---'"), std::string::npos);
  const std::string seq = write("seq.yml", "%YAML:1.0\n---\n- 1\n- 2\n");
  EXPECT_EQ(open_error(seq), seq + ": not a test file: the top level must be a map of fields");
  const std::string bad = write("bad.yml", "%YAML:1.0\n---\na: [1, 2\n");
  EXPECT_EQ(open_error(bad).rfind(bad + ": malformed a test file: ", 0), 0u) << open_error(bad);
  EXPECT_EQ(open_error(bad).find('\n'), std::string::npos);
}

}  // namespace
}  // namespace visnav::camera
