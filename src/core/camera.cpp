#include "polygmap/core/camera.hpp"

#include <cmath>
#include <sstream>

namespace polygmap {

CameraIntrinsics CameraIntrinsics::scaled(double s) const {
  CameraIntrinsics k = *this;
  k.width = static_cast<int>(std::lround(width * s));
  k.height = static_cast<int>(std::lround(height * s));
  k.fx = fx * s;
  k.fy = fy * s;
  k.cx = (cx + 0.5) * s - 0.5;
  k.cy = (cy + 0.5) * s - 0.5;
  return k;
}

double CameraIntrinsics::fovX() const { return 2.0 * std::atan2(0.5 * width, fx); }
double CameraIntrinsics::fovY() const { return 2.0 * std::atan2(0.5 * height, fy); }

std::string CameraIntrinsics::validate() const {
  std::ostringstream os;
  if (width <= 0 || height <= 0) {
    os << "image size " << width << "x" << height << " must be positive";
  } else if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0)) {
    os << "focal lengths fx=" << fx << " fy=" << fy << " must be finite and positive";
  } else if (!(std::isfinite(cx) && std::isfinite(cy)) || cx < -0.5 || cy < -0.5 || cx > width - 0.5 ||
             cy > height - 0.5) {
    os << "principal point (" << cx << ", " << cy << ") must lie inside the " << width << "x" << height << " image";
  }
  return os.str();
}

}  // namespace polygmap
