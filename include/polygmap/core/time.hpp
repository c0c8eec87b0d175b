#pragma once
/// @file Timestamps. Every timestamped quantity in polygmap carries a `Timestamp`: seconds since
/// the data source's epoch (simulator start, or the rosbag's clock), as a double. A double holds
/// microsecond resolution for ~285 years of epoch, more than any robot log needs.

#include <cmath>

namespace polygmap {

/// Seconds since the data source's epoch.
using Timestamp = double;

/// True for a usable timestamp (finite and not negative).
inline bool isValidTimestamp(Timestamp t) { return std::isfinite(t) && t >= 0.0; }

}  // namespace polygmap
