#pragma once
/// @file The node's input ordering: sensor messages arrive on separate topics (separate TCP
/// connections), so their interleaving differs from run to run. The merger releases them in
/// one deterministic order — by key time, then stream priority at equal keys (joints, contacts,
/// LIO, IMU, depth: the order sim::replayDataset and the closed loop use) — so the live node,
/// `polygmap replay` and a test fed the same messages run the Pipeline on the same sequence.
/// ROS-free (plain C++), so replay and tests use it without a ROS master.

#include <array>
#include <cstdint>
#include <optional>
#include <queue>
#include <string>
#include <variant>
#include <vector>

#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/sensor_data.hpp"

namespace polygmap::ros1 {

/// Input streams in their priority order at equal key times.
enum class Stream : int { Joints = 0, Contacts = 1, Lio = 2, Imu = 3, Depth = 4 };
constexpr int kNumStreams = 5;
const char* toString(Stream s);

/// One input. `key` = the time it is fed at: the sample's stamp, LIO's arrival time.
struct InputEvent {
  double key = 0.0;
  Stream stream = Stream::Imu;
  std::variant<ImuSample, JointSample, ContactSample, LioSample, DepthImage> data;
  double wall = 0.0;   ///< wall-clock time it was pushed (for the max_wait rule), s
  uint64_t seq = 0;    ///< push order, the last tie-break
};

/// Merges per-stream FIFO inputs into one sequence sorted by (key, stream priority, push order).
///
/// An event is released once every expected stream that is not silent has delivered an input
/// with key >= its key (so nothing that should precede it can still arrive), or once it has
/// waited `max_wait` wall seconds (a stalled publisher must not stall the robot). A stream is
/// silent when its newest key lags the newest key of all streams by more than `silent_after`
/// (a sensor that stopped); an expected stream never seen counts from the first input. An input
/// older than what was already released is "late": released at once (the pipeline refuses it if
/// it is out of order within its own stream) and counted.
class InputMerger {
 public:
  struct Params {
    double silent_after = 0.5;  ///< stamp seconds a stream may lag before it stops blocking
    double max_wait = 0.5;      ///< wall seconds an input may be held, at most
    size_t max_buffered = 4000; ///< beyond this the oldest inputs are released regardless
  };
  struct Stats {
    long pushed = 0, released = 0, late = 0, forced = 0;  ///< forced: released by max_wait / max_buffered
    std::array<long, kNumStreams> per_stream{};
    std::array<double, kNumStreams> newest{};             ///< newest key per stream (0 before any)
    std::array<bool, kNumStreams> silent{};               ///< at the last release check
  };

  InputMerger() : InputMerger(Params{}, {true, true, true, true, true}) {}
  InputMerger(const Params& params, const std::array<bool, kNumStreams>& expected);

  void push(InputEvent e);
  /// Releases the events that are ready (in order) at wall time `wall_now`; with `flush` all.
  std::vector<InputEvent> release(double wall_now, bool flush = false);
  size_t buffered() const { return heap_.size(); }
  const Stats& stats() const { return stats_; }

 private:
  struct Later {
    bool operator()(const InputEvent& a, const InputEvent& b) const;
  };
  bool ready(const InputEvent& e) const;

  Params params_;
  std::array<bool, kNumStreams> expected_;
  std::array<std::optional<double>, kNumStreams> watermark_;
  std::optional<double> first_key_, newest_key_, released_key_;
  std::priority_queue<InputEvent, std::vector<InputEvent>, Later> heap_;
  uint64_t seq_ = 0;
  Stats stats_;
};

}  // namespace polygmap::ros1
