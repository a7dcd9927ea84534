#include "visnav/learning/model_cache.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>

#include "visnav/core/error.hpp"

namespace visnav::learning {

namespace fs = std::filesystem;

fs::path model_cache_dir() {
  if (const char* d = std::getenv("VISNAV_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "visnav";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "visnav";
  return fs::temp_directory_path() / "visnav-cache";
}

void store_model(const Mlp& mlp, const std::string& path) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const std::string tmp = fmt::format("{}.tmp{}", path, static_cast<long>(::getpid()));
  mlp.save(tmp);
  fs::rename(tmp, path, ec);
  require(!ec, "cannot store the trained model at '{}': {}", path, ec.message());
}

}  // namespace visnav::learning
