#pragma once
// A read-only view of contiguous pixel points (a contour of a ContourSet, or a std::vector's):
// std::span<const cv::Point>'s role in headers that must stay C++17-clean, because the ROS 1
// adapters include the perception headers as C++17 (cmake/PolygmapRos.cmake).

#include <cstddef>
#include <vector>

#include <opencv2/core/types.hpp>

namespace polygmap::perception {

/// A read-only view of contiguous cv::Point (pixel coordinates); see the file comment.
class PointSpan {
 public:
  /// Empty, over `size` points at `data`, or over a vector's points (which must outlive it).
  PointSpan() = default;
  PointSpan(const cv::Point* data, size_t size) : data_(data), size_(size) {}
  PointSpan(const std::vector<cv::Point>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit, as std::span's

  /// Access as std::span's.
  const cv::Point* data() const { return data_; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const cv::Point& operator[](size_t i) const { return data_[i]; }
  const cv::Point* begin() const { return data_; }
  const cv::Point* end() const { return data_ + size_; }

 private:
  const cv::Point* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace polygmap::perception
