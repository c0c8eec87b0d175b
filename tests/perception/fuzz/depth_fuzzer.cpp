// libFuzzer target over the perception stage's depth-image entry points: arbitrary bytes become
// (a) a PNG to decode as a depth frame, and (b) a raw depth image of arbitrary size and values
// (NaN, inf, negative, huge) with intrinsics that may not match; PlaneExtractor::extract must
// return (possibly empty, with a reason) without crashing or tripping a sanitizer.
#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/perception/plane_extractor.hpp"

using namespace polygmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const int W = 8 + data[0] % 73;  // 8..80
  const int H = 8 + data[1] % 61;  // 8..68
  const uint8_t mode = data[2];
  const uint8_t knobs = data[3];
  data += 4;
  size -= 4;

  CameraIntrinsics K;
  K.width = (mode & 1) ? W : W + 1;  // sometimes a size mismatch
  K.height = H;
  K.fx = K.fy = 20.0 + (knobs & 15) * 5.0;
  K.cx = 0.5 * (K.width - 1);
  K.cy = 0.5 * (K.height - 1);

  perception::PerceptionParams p;
  p.processing_scale = (mode & 2) ? 0.5 : 1.0;
  p.diffusion.num_iter = knobs >> 4;
  p.diffusion.conductance = (mode & 4) ? "exp" : "rational";
  p.contours.min_area = 50.0;
  p.ransac.min_points = 3;
  p.max_tilt_deg = 90.0;

  DepthImage img;
  if (mode & 8) {  // the bytes as an image file
    if (size == 0) return 0;  // cv::imdecode asserts on an empty buffer
    cv::Mat raw;
    try {
      raw = cv::imdecode(std::vector<uint8_t>(data, data + size), cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      return 0;  // OpenCV's decoder refusing corrupt data is not a perception finding
    }
    if (raw.empty() || raw.cols > 256 || raw.rows > 256) return 0;
    try {
      img = DepthImage::fromRaw16(raw, 0.001);
    } catch (const InputError&) {
      return 0;  // 8-bit, colour...: refused with a message, as it must be
    }
    K.width = img.width();
    K.height = img.height();
    K.cx = 0.5 * (K.width - 1);
    K.cy = 0.5 * (K.height - 1);
  } else {
    img.depth.create(H, W);
    const bool as_float = mode & 16;
    for (int i = 0; i < W * H; ++i) {
      float z = 0.0f;
      if (as_float && size >= 4 * static_cast<size_t>(i + 1)) {
        std::memcpy(&z, data + 4 * i, 4);
      } else if (!as_float && size >= 2 * static_cast<size_t>(i + 1)) {
        uint16_t r;
        std::memcpy(&r, data + 2 * i, 2);
        z = r * 0.001f;
      }
      img.depth(i / W, i % W) = z;
    }
  }
  try {
    perception::PlaneExtractor ex(p, K);
    const Pose T = (mode & 32) ? Pose::fromXYZRPY(0, 0, 1, 0.3, 1.2, 0.1) : Pose();
    const perception::PerceptionResult r = ex.extract(img, T);
    for (const auto& P : r.polygons) {
      if (P.vertices.size() < 3 || !P.normal.allFinite()) __builtin_trap();  // output contract
    }
  } catch (const InputError&) {
    // Construction may refuse the parameters/intrinsics with a message: fine.
  }
  return 0;
}
