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

}  // namespace riser
