#pragma once
/// @file Decoding 16-bit single-channel PNGs (depth and label frames) with libpng directly, so a
/// corrupt file is one InputError naming it — not a "libpng error:" line on stderr first — and
/// nothing larger than the expected size is ever allocated (libpng's user limits are set to it).

#include <string>

#include <opencv2/core/mat.hpp>

namespace polygmap::io {

/// Decodes the PNG at `path`, which must be 16-bit grayscale of exactly `width` x `height`, into a
/// CV_16UC1 image. Throws InputError("<path>: <what>") otherwise (corrupt, truncated, other size
/// or format); nothing is printed.
cv::Mat decodePng16(const std::string& path, int width, int height);

}  // namespace polygmap::io
