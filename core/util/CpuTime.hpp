#pragma once
//! CPU time of the calling thread [s]: the project's timing clock. Phase shares and benchmark
//! figures measured with it stay meaningful on a shared, loaded machine (wall time does not).
#include <ctime>

namespace riser {

inline double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

//! Monotonic wall time [s]: the clock of a threaded step, whose work is spread over threads the
//! calling thread's CPU time does not see.
inline double wallSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace riser
