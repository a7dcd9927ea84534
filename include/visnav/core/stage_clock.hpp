#pragma once
// Wall-clock timing of pipeline stages, in milliseconds on the steady clock.
#include <time.h>

#include <chrono>

namespace visnav::core {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds elapsed since t0.
inline double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

/// CPU time of the calling thread, milliseconds (time spent blocked does not count).
inline double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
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

}  // namespace visnav::core

// Every module uses these: visible as visnav::SteadyClock too (docs/architecture.md, Names).
namespace visnav {
using core::SteadyClock;
using core::ms_since;
using core::thread_cpu_ms;
using core::StageClock;
}  // namespace visnav
