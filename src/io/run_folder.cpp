#include "visnav/io/run_folder.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "visnav/core/error.hpp"

namespace visnav::io {

namespace fs = std::filesystem;

std::string sanitize_file_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    out += ok ? c : '_';
  }
  // No hidden files or "..": strip leading dots.
  while (!out.empty() && out.front() == '.') out.erase(out.begin());
  return out.empty() ? "run" : out;
}

std::string make_run_folder(const std::string& base, const std::string& scenario_name) {
  const fs::path base_path = base.empty() ? fs::path(".") : fs::path(base);
  std::error_code ec;
  if (fs::exists(base_path, ec) && !fs::is_directory(base_path, ec)) {
    fail("cannot create run folder: '{}' exists and is not a directory", base_path.string());
  }
  fs::create_directories(base_path, ec);
  if (ec) fail("cannot create run folder base '{}': {}", base_path.string(), ec.message());

  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &tm);
  const std::string stem = sanitize_file_name(scenario_name) + "-" + stamp;
  for (int n = 1; n <= 10000; ++n) {
    const fs::path candidate = base_path / (n == 1 ? stem : stem + "-" + std::to_string(n));
    // create_directory is mkdir: false (no error) if it already exists, so never reuse one.
    if (fs::create_directory(candidate, ec)) return candidate.string();
    if (ec) fail("cannot create run folder '{}': {}", candidate.string(), ec.message());
  }
  fail("cannot create run folder under '{}': too many runs named '{}'", base_path.string(), stem);
}

}  // namespace visnav::io
