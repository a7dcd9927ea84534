#pragma once
// visnav::Error: the one exception type for bad input and impossible requests. The CLI prints
// what() as a single line and exits with code 2.
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace visnav::core {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Throws visnav::Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

/// Throws unless `condition` holds.
template <typename... Args>
void require(bool condition, fmt::format_string<Args...> format, Args&&... args) {
  if (!condition) throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace visnav::core

// Every module uses these: visible as visnav::Error too (docs/architecture.md, Names).
namespace visnav {
using core::Error;
using core::fail;
using core::require;
}  // namespace visnav
