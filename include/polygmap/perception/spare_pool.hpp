#pragma once
// Elements taken off the end of a vector whose own heap memory (the vectors inside them) later
// frames reuse. A per-frame output vector (regions, polygons) that shrinks with clear() or
// resize() frees its elements' buffers, and the next frame with more elements allocates them
// again; moving them here instead makes a warm frame allocate nothing.

#include <cstddef>
#include <utility>
#include <vector>

namespace polygmap::perception {

template <class T>
/// Spare elements of type T, with their buffers (see the file comment); one pool per vector.
class SparePool {
 public:
  /// Appends a spare element (or a new one when none is left) to `v`; returns it. Its contents
  /// are whatever it held before: the caller overwrites them.
  T& append(std::vector<T>& v) {
    if (spare_.empty()) {
      v.emplace_back();
    } else {
      v.push_back(std::move(spare_.back()));
      spare_.pop_back();
    }
    return v.back();
  }
  /// Shrinks `v` to `n` elements, keeping the removed ones for append().
  void shrink(std::vector<T>& v, size_t n) {
    while (v.size() > n) {
      spare_.push_back(std::move(v.back()));
      v.pop_back();
    }
  }

 private:
  std::vector<T> spare_;
};

}  // namespace polygmap::perception
