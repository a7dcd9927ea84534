// libFuzzer harness, compiled once per target: fuzz::VISNAV_FUZZ_TARGET (targets.hpp, e.g.
// `scenario`, set by CMake) on each input; visnav::Error is the only allowed way for bad input to
// end.
#include <cstddef>
#include <cstdint>
#include <string>

#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    visnav::fuzz::VISNAV_FUZZ_TARGET(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const visnav::Error&) {
  }
  return 0;
}
