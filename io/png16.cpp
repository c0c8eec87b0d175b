// 16-bit grayscale PNG decoding with libpng (png16.hpp): errors are captured, never printed.
#include "io/png16.hpp"

#include <png.h>

#include <bit>

#include <cstdio>
#include <memory>
#include <vector>

#include "io/input_file.hpp"
#include "polygmap/core/error.hpp"

namespace polygmap::io {
namespace {

/// libpng's error callback: keep the message, jump back to decodePng16's setjmp.
void onError(png_structp png, png_const_charp msg) {
  auto* what = static_cast<std::string*>(png_get_error_ptr(png));
  if (what) *what = msg ? msg : "unknown libpng error";
  png_longjmp(png, 1);
}
void onWarning(png_structp, png_const_charp) {}  // benign (e.g. an unknown ancillary chunk)

}  // namespace

cv::Mat decodePng16(const std::string& path, int width, int height) {
  requireRegularFile(path, "PNG file");
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError(path + ": cannot open PNG file (permission denied?)");
  // Everything with a destructor exists before setjmp (a longjmp skips destructors in between).
  std::string what;
  cv::Mat out(height, width, CV_16UC1);
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) rows[static_cast<size_t>(y)] = out.ptr(y);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &what, onError, onWarning);
  if (!png) throw InputError(path + ": cannot decode PNG (out of memory)");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw InputError(path + ": cannot decode PNG (out of memory)");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": corrupt PNG (" + what + ")");
  }
  png_init_io(png, file.get());
  png_set_user_limits(png, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height));
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info), colour = png_get_color_type(png, info);
  if (static_cast<int>(w) != width || static_cast<int>(h) != height || depth != 16 || colour != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": expected a 16-bit grayscale PNG of " + std::to_string(width) + "x" + std::to_string(height) + ", got " +
                     std::to_string(depth) + "-bit colour type " + std::to_string(colour) + " of " + std::to_string(w) + "x" +
                     std::to_string(h));
  }
  if constexpr (std::endian::native == std::endian::little) png_set_swap(png);  // PNG stores big-endian samples
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

}  // namespace polygmap::io
