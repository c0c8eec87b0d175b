#pragma once
/// @file The time a pipeline stage takes, in milliseconds (wall time on the steady clock unless
/// stageClockThreadCpu): what the per-frame timing of the cycle (frames.csv, run.json, the ROS
/// node's diagnostics) reports for every stage.

#include <chrono>
#include <ctime>

namespace polygmap {

/// Which clock stageClockMs reads: false (the default) wall time, true this thread's CPU time,
/// which a machine loaded by other work does not inflate (what a benchmark may want).
inline bool& stageClockThreadCpu() {
  static bool on = false;
  return on;
}

/// Milliseconds since an arbitrary epoch (differences only), on the clock stageClockThreadCpu selects.
inline double stageClockMs() {
  if (stageClockThreadCpu()) {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Adds the wall time of its own lifetime to `*acc`, ms (null: measures nothing).
class StageTimer {
 public:
  explicit StageTimer(double* acc) : acc_(acc), t0_(acc ? stageClockMs() : 0.0) {}
  ~StageTimer() {
    if (acc_) *acc_ += stageClockMs() - t0_;
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double* acc_;
  double t0_;
};

}  // namespace polygmap
