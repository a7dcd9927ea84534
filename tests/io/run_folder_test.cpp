#include "visnav/io/run_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "visnav/core/error.hpp"
#include "visnav/io/json_io.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

TEST(RunFolder, NamesAreStampedAndUnique) {
  const fs::path base = fs::temp_directory_path() / "visnav_io_runs" / "nested";
  fs::remove_all(base.parent_path());
  std::set<std::string> seen;
  const std::regex pattern(R"(set-point_ibvs-\d{8}-\d{6}(-\d+)?)");
  for (int i = 0; i < 5; ++i) {
    const std::string folder = make_run_folder(base.string(), "set-point ibvs");
    EXPECT_TRUE(fs::is_directory(folder)) << folder;
    EXPECT_TRUE(fs::is_empty(folder));
    EXPECT_EQ(fs::path(folder).parent_path(), base);
    EXPECT_TRUE(std::regex_match(fs::path(folder).filename().string(), pattern)) << folder;
    EXPECT_TRUE(seen.insert(folder).second) << "reused " << folder;
    // Leave something inside: a later call must never hand this folder out again.
    write_text_file_atomic(folder + "/marker.txt", std::to_string(i));
  }
  fs::remove_all(base.parent_path());
}

TEST(RunFolder, UnwritablePlaceIsAnError) {
  const fs::path dir = fs::temp_directory_path() / "visnav_io_runs_err";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "a_file").string();
  write_text_file_atomic(file, "x");
  EXPECT_THROW(make_run_folder(file, "demo"), visnav::Error);
  EXPECT_THROW(make_run_folder(file + "/sub", "demo"), visnav::Error);
  fs::remove_all(dir);
}

TEST(RunFolder, SanitizesNames) {
  EXPECT_EQ(sanitize_file_name("a/b c"), "a_b_c");
  EXPECT_EQ(sanitize_file_name("../etc"), "_etc");
  EXPECT_EQ(sanitize_file_name(""), "run");
  EXPECT_EQ(sanitize_file_name("epipolar-homing_2.v1"), "epipolar-homing_2.v1");
}

}  // namespace
}  // namespace visnav::io
