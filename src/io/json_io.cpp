#include "visnav/io/json_io.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "visnav/core/error.hpp"

namespace visnav::io {

namespace fs = std::filesystem;

void write_text_file_atomic(const std::string& path, const std::string& content) {
  require(!path.empty(), "write_text_file_atomic: empty path");
  // Unique per process and call, so concurrent writers of the same target do not collide.
  static std::atomic<unsigned> counter{0};
  const std::string tmp =
      fmt::format("{}.tmp-{}-{}", path, static_cast<long>(::getpid()), counter++);
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) {
      fail("cannot write '{}': {}", path, std::strerror(errno));
    }
    const std::size_t written = std::fwrite(content.data(), 1, content.size(), f);
    const bool flushed = std::fflush(f) == 0;
    const bool closed = std::fclose(f) == 0;
    if (written != content.size() || !flushed || !closed) {
      std::remove(tmp.c_str());
      fail("cannot write '{}': write failed (disk full?)", path);
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    fail("cannot write '{}': rename from temporary file failed: {}", path, ec.message());
  }
}

void write_json_file(const std::string& path, const nlohmann::json& value, int indent) {
  std::string text;
  try {
    // Replace invalid UTF-8 instead of throwing half-way: the file must always be complete.
    text = value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
  } catch (const nlohmann::json::exception& e) {
    fail("cannot serialise JSON for '{}': {}", path, e.what());
  }
  text += '\n';
  write_text_file_atomic(path, text);
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read '{}': {}", path, std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) fail("cannot read '{}': read error", path);
  return ss.str();
}

nlohmann::json read_json_file(const std::string& path) {
  const std::string text = read_file_bytes(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail("'{}' is not valid JSON: {}", path, e.what());
  }
}

}  // namespace visnav::io
