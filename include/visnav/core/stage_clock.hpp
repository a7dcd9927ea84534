#pragma once
// Timing of pipeline stages, in milliseconds: wall time on the steady clock and thread CPU time.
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

/// CPU time of the whole process, every thread (OpenCV's workers too), milliseconds.
inline double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// Times consecutive stages: each lap_ms() returns the wall time since the previous lap (or since
/// construction / restart()); lap_cpu_ms() then gives the calling thread's CPU time over the same
/// lap (what the stage itself cost, without the time other processes or threads took the core).
class StageClock {
 public:
  StageClock() : last_(SteadyClock::now()), last_cpu_(thread_cpu_ms()) {}
  void restart() {
    last_ = SteadyClock::now();
    last_cpu_ = thread_cpu_ms();
  }
  double lap_ms() {
    const auto now = SteadyClock::now();
    const double cpu = thread_cpu_ms();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    lap_cpu_ = cpu - last_cpu_;
    last_ = now;
    last_cpu_ = cpu;
    return ms;
  }
  /// The thread CPU time of the last lap_ms() lap.
  double lap_cpu_ms() const { return lap_cpu_; }

 private:
  SteadyClock::time_point last_;
  double last_cpu_ = 0.0, lap_cpu_ = 0.0;
};

}  // namespace visnav::core

// Every module uses these: visible as visnav::SteadyClock too (docs/architecture.md, Names).
namespace visnav {
using core::SteadyClock;
using core::ms_since;
using core::thread_cpu_ms;
using core::StageClock;
}  // namespace visnav
