#pragma once
// Per-stage CPU timing for the runtime analysis (docs/evaluation.md, "Runtime"). Thread CPU
// time, not wall time: a stage's cost on one core, immune to preemption by other processes on a
// loaded machine. Costs one clock_gettime (vDSO, ~50 ns) per lap.
#include <ctime>

namespace licd {

// CPU time consumed so far by the calling thread, ms.
inline double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// Laps of consecutive stages: lap_ms() returns the CPU time since the previous lap (or since
// construction) and starts the next one.
class StageTimer {
 public:
  StageTimer() : since_ms_(thread_cpu_ms()) {}
  double lap_ms() {
    const double now = thread_cpu_ms();
    const double ms = now - since_ms_;
    since_ms_ = now;
    return ms;
  }

 private:
  double since_ms_;
};

}  // namespace licd
