// Option parsing shared by several subcommands.
#include <cmath>
#include <cstdlib>

#include "command.hpp"
#include "visnav/core/error.hpp"

namespace visnav::cli {

Eigen::Vector2d parse_point(const std::string& text, const char* what) {
  const auto comma = text.find(',');
  require(comma != std::string::npos, "--{}: expected X,Y, got '{}'", what, text);
  const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
  char* end = nullptr;
  const double x = std::strtod(xs.c_str(), &end);
  require(!xs.empty() && *end == '\0', "--{}: '{}' is not a number", what, xs);
  const double y = std::strtod(ys.c_str(), &end);
  require(!ys.empty() && *end == '\0', "--{}: '{}' is not a number", what, ys);
  require(std::isfinite(x) && std::isfinite(y), "--{}: coordinates must be finite, got '{}'", what,
          text);
  return {x, y};
}

}  // namespace visnav::cli
