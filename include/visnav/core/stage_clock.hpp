#pragma once
// Wall-clock timing of pipeline stages, in milliseconds on the steady clock.
#include <chrono>

namespace visnav {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds elapsed since t0.
inline double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

/// Times consecutive stages: each lap_ms() returns the time since the previous lap (or since
/// construction / restart()).
class StageClock {
 public:
  StageClock() : last_(SteadyClock::now()) {}
  void restart() { last_ = SteadyClock::now(); }
  double lap_ms() {
    const auto now = SteadyClock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  SteadyClock::time_point last_;
};

}  // namespace visnav
