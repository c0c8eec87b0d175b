#include "ros/input_merger.hpp"

#include <algorithm>

namespace polygmap::ros1 {

const char* toString(Stream s) {
  switch (s) {
    case Stream::Joints: return "joints";
    case Stream::Contacts: return "contacts";
    case Stream::Lio: return "lio";
    case Stream::Imu: return "imu";
    case Stream::Depth: return "depth";
  }
  return "?";
}

bool InputMerger::Later::operator()(const InputEvent& a, const InputEvent& b) const {
  if (a.key != b.key) return a.key > b.key;
  if (a.stream != b.stream) return static_cast<int>(a.stream) > static_cast<int>(b.stream);
  return a.seq > b.seq;
}

InputMerger::InputMerger(const Params& params, const std::array<bool, kNumStreams>& expected)
    : params_(params), expected_(expected) {}

void InputMerger::push(InputEvent e) {
  const int s = static_cast<int>(e.stream);
  ++stats_.pushed;
  ++stats_.per_stream[s];
  e.seq = seq_++;
  if (!first_key_) first_key_ = e.key;
  newest_key_ = newest_key_ ? std::max(*newest_key_, e.key) : e.key;
  watermark_[s] = watermark_[s] ? std::max(*watermark_[s], e.key) : e.key;
  stats_.newest[s] = *watermark_[s];
  if (released_key_ && e.key < *released_key_) ++stats_.late;
  heap_.push(std::move(e));
}

bool InputMerger::ready(const InputEvent& e) const {
  if (released_key_ && e.key < *released_key_) return true;  // late: nothing to wait for
  for (int s = 0; s < kNumStreams; ++s) {
    if (s == static_cast<int>(e.stream) || !expected_[s]) continue;
    const double w = watermark_[s] ? *watermark_[s] : *first_key_;
    if (*newest_key_ - w > params_.silent_after) continue;  // silent: does not block
    if (!watermark_[s] || w < e.key) return false;
  }
  return true;
}

std::vector<InputEvent> InputMerger::release(double wall_now, bool flush) {
  std::vector<InputEvent> out;
  for (int s = 0; s < kNumStreams; ++s) {
    const double w = watermark_[s] ? *watermark_[s] : (first_key_ ? *first_key_ : 0.0);
    stats_.silent[s] = expected_[s] && newest_key_ && *newest_key_ - w > params_.silent_after;
  }
  while (!heap_.empty()) {
    const InputEvent& top = heap_.top();
    bool go = flush || ready(top);
    if (!go && (wall_now - top.wall > params_.max_wait || heap_.size() > params_.max_buffered)) {
      go = true;
      ++stats_.forced;
    }
    if (!go) break;
    out.push_back(top);
    released_key_ = released_key_ ? std::max(*released_key_, top.key) : top.key;
    heap_.pop();
  }
  stats_.released += static_cast<long>(out.size());
  return out;
}

}  // namespace polygmap::ros1
