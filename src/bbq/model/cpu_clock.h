// The CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): what the planner's budget, the
// planning-latency model, the episode's speed figures and the benchmarks measure. Unlike wall
// time it does not grow when other processes share the cores, so figures and the episode's
// measured planning latency do not depend on how busy the machine is.
#pragma once

#include <time.h>

namespace bbq {

inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double ThreadCpuMs() {
  return 1e3 * ThreadCpuSeconds();
}

// The CPU time of the whole process (all its threads): a batch worker's own cost.
inline double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace bbq
