#include "visnav/io/json_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "visnav/core/error.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

TEST(JsonIo, AtomicWriteRoundTripsAndLeavesNoTemporaries) {
  const fs::path dir = fs::temp_directory_path() / "visnav_io_json_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "metrics.json").string();
  nlohmann::json j = {{"converged", true},
                      {"final_error_px", 0.25},
                      {"nested", {{"list", {1, 2, 3}}, {"name", "set-point"}}}};
  write_json_file(file, j);
  EXPECT_EQ(read_json_file(file), j);
  const std::string text = read_file_bytes(file);
  EXPECT_NE(text.find("\n  \"converged\": true"), std::string::npos) << text;  // pretty
  EXPECT_EQ(text.back(), '\n');

  // Overwrite with shorter content: the file is replaced, not patched.
  write_json_file(file, nlohmann::json{{"a", 1}});
  EXPECT_EQ(read_json_file(file), (nlohmann::json{{"a", 1}}));

  // NaN cannot be JSON: it becomes null rather than breaking the file.
  write_json_file(file, nlohmann::json{{"x", std::numeric_limits<double>::quiet_NaN()}});
  EXPECT_TRUE(read_json_file(file)["x"].is_null());

  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "metrics.json");
  }
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(JsonIo, ErrorsNameTheFile) {
  const fs::path dir = fs::temp_directory_path() / "visnav_io_json_err";
  fs::remove_all(dir);
  fs::create_directories(dir);
  try {
    write_json_file((dir / "no_such_dir" / "m.json").string(), nlohmann::json::object());
    FAIL() << "write into a missing folder succeeded";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_dir"), std::string::npos);
  }
  EXPECT_THROW(read_json_file((dir / "missing.json").string()), visnav::Error);
  write_text_file_atomic((dir / "bad.json").string(), "{\"a\": ");
  try {
    read_json_file((dir / "bad.json").string());
    FAIL() << "bad JSON parsed";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace visnav::io
