// 16-bit PNG decoding with libpng: bit-exact against OpenCV's encoder; a truncated, corrupt or
// wrongly sized file is one InputError naming it, with nothing printed and nothing large allocated.
#include "io/png16.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "polygmap/core/error.hpp"

namespace polygmap::io {
namespace {

namespace fs = std::filesystem;

std::string errorOf(const std::string& path, int w, int h) {
  try {
    decodePng16(path, w, h);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Png16, DecodesWhatOpenCvWritesBitExactly) {
  const std::string path = ::testing::TempDir() + "/png16_" + std::to_string(::getpid()) + ".png";
  cv::Mat1w img(48, 64);
  cv::randu(img, 0, 65535);
  ASSERT_TRUE(cv::imwrite(path, img));
  const cv::Mat back = decodePng16(path, 64, 48);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  // Another size than expected: refused from the header, before any pixel is read.
  EXPECT_NE(errorOf(path, 640, 480).find("expected a 16-bit grayscale PNG of 640x480, got 16-bit colour type 0 of 64x48"),
            std::string::npos);
  fs::remove(path);
}

TEST(Png16, CorruptFilesAreOneQuietError) {
  const std::string dir = ::testing::TempDir() + "/png16c_" + std::to_string(::getpid());
  fs::create_directories(dir);
  cv::Mat1w img(48, 64);
  cv::randu(img, 0, 65535);
  std::vector<uchar> bytes;
  ASSERT_TRUE(cv::imencode(".png", img, bytes));
  const std::string whole(bytes.begin(), bytes.end());
  struct Bad {
    std::string name, content;
  };
  std::string flipped = whole;
  flipped[whole.size() / 2] = static_cast<char>(flipped[whole.size() / 2] ^ 0x5a);  // the CRC no longer matches
  const Bad bad[] = {{"truncated", whole.substr(0, whole.size() / 2)}, {"flipped", flipped}, {"header_only", whole.substr(0, 33)}};
  for (const auto& b : bad) {
    const std::string path = dir + "/" + b.name + ".png";
    std::ofstream(path, std::ios::binary) << b.content;
    ::testing::internal::CaptureStderr();
    const std::string e = errorOf(path, 64, 48);
    const std::string printed = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(e.rfind(path + ": corrupt PNG (", 0), 0u) << b.name << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_EQ(printed, "") << b.name;
  }
  fs::create_directories(dir + "/d.png");
  EXPECT_NE(errorOf(dir + "/d.png", 64, 48).find("is a directory"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polygmap::io
