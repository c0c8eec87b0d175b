#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/perception/depth_filter.hpp"

namespace polygmap::perception {

DropoutFiller::DropoutFiller(const DropoutFillParams& params) : params_(params) {
  if (params_.radius < 1) throw InputError("perception.fill.radius: must be >= 1 (got " + std::to_string(params_.radius) + ")");
  if (params_.passes < 1) throw InputError("perception.fill.passes: must be >= 1 (got " + std::to_string(params_.passes) + ")");
  if (params_.min_neighbours < 3) {
    throw InputError("perception.fill.min_neighbours: must be >= 3 (a plane needs three points; got " +
                     std::to_string(params_.min_neighbours) + ")");
  }
  if (!(params_.max_rms >= 0.0)) throw InputError("perception.fill.max_rms: must be >= 0");
}

int DropoutFiller::apply(cv::Mat1f& depth, cv::Mat1b& valid) {
  if (depth.size() != valid.size()) {
    throw InputError("perception: dropout fill: depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                     " but the validity mask is " + std::to_string(valid.cols) + "x" + std::to_string(valid.rows));
  }
  if (!params_.enabled || depth.empty()) return 0;
  const int H = depth.rows, W = depth.cols, r = params_.radius;
  const double max_rss_per_point = params_.max_rms * params_.max_rms;
  int filled_total = 0;
  for (int pass = 0; pass < params_.passes; ++pass) {
    // Inverse depth: exactly affine in (u, v) over a plane (1/z = (n . K^-1 [u v 1]) / d).
    valid.copyTo(valid_in_);
    inv_depth_.create(H, W);
    for (int v = 0; v < H; ++v) {
      const float* z = depth.ptr<float>(v);
      const uint8_t* m = valid_in_.ptr<uint8_t>(v);
      float* w = inv_depth_.ptr<float>(v);
      for (int u = 0; u < W; ++u) w[u] = m[u] ? 1.0f / z[u] : 0.0f;
    }
    cv::integral(valid_in_ / 255, count_, CV_32S);
    int filled = 0;
    for (int v = 0; v < H; ++v) {
      const int v0 = std::max(0, v - r), v1 = std::min(H - 1, v + r);
      const uint8_t* vin = valid_in_.ptr<uint8_t>(v);
      for (int u = 0; u < W; ++u) {
        if (vin[u]) continue;
        const int u0 = std::max(0, u - r), u1 = std::min(W - 1, u + r);
        // Valid pixels in the window (the centre is invalid): four reads of the integral image.
        const int n = count_(v1 + 1, u1 + 1) - count_(v0, u1 + 1) - count_(v1 + 1, u0) + count_(v0, u0);
        if (n < params_.min_neighbours) continue;
        // Least squares w = a + b du + c dv over the window's valid pixels (normal equations in
        // double: the sum of w^2 cancels to the residual). `quadrant` marks which of the four
        // quarter-windows around the centre hold a valid pixel (half-open, rotating: each
        // pixel but the centre is in exactly one).
        double S1 = 0, Su = 0, Sv = 0, Suu = 0, Suv = 0, Svv = 0, Sw = 0, Suw = 0, Svw = 0, Sww = 0;
        unsigned quadrant = 0;
        for (int y = v0; y <= v1; ++y) {
          const uint8_t* m = valid_in_.ptr<uint8_t>(y);
          const float* wy = inv_depth_.ptr<float>(y);
          const int dv = y - v;
          for (int x = u0; x <= u1; ++x) {
            if (!m[x]) continue;
            const int du = x - u;
            quadrant |= (du > 0 && dv >= 0) ? 1u : (du <= 0 && dv > 0) ? 2u : (du < 0 && dv <= 0) ? 4u : 8u;
            const double w = wy[x];
            S1 += 1, Su += du, Sv += dv, Suu += du * du, Suv += du * dv, Svv += dv * dv;
            Sw += w, Suw += du * w, Svw += dv * w, Sww += w * w;
          }
        }
        if (quadrant != 15u) continue;  // the border or corner of a larger hole
        // Solve [S1 Su Sv; Su Suu Suv; Sv Suv Svv] [a b c]^T = [Sw Suw Svw]^T by Cramer's rule.
        const double det = S1 * (Suu * Svv - Suv * Suv) - Su * (Su * Svv - Suv * Sv) + Sv * (Su * Suv - Suu * Sv);
        if (!(std::abs(det) > 1e-9)) continue;  // collinear neighbours
        const double a = (Sw * (Suu * Svv - Suv * Suv) - Su * (Suw * Svv - Suv * Svw) + Sv * (Suw * Suv - Suu * Svw)) / det;
        const double b = (S1 * (Suw * Svv - Suv * Svw) - Sw * (Su * Svv - Suv * Sv) + Sv * (Su * Svw - Suw * Sv)) / det;
        const double c = (S1 * (Suu * Svw - Suw * Suv) - Su * (Su * Svw - Suw * Sv) + Sw * (Su * Suv - Suu * Sv)) / det;
        if (!(a > 0.0) || !std::isfinite(a)) continue;
        const double z0 = 1.0 / a;
        // Residual sum of squares Sww - beta . (X^T w), in depth units: dz = -z^2 dw.
        const double rss_w = std::max(0.0, Sww - (a * Sw + b * Suw + c * Svw));
        if (!(rss_w * z0 * z0 * z0 * z0 <= max_rss_per_point * S1)) continue;
        depth(v, u) = static_cast<float>(z0);
        valid(v, u) = 255;
        ++filled;
      }
    }
    filled_total += filled;
    if (filled == 0) break;
  }
  return filled_total;
}

}  // namespace polygmap::perception
