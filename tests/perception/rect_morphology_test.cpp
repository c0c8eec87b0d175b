// RectMorphology against cv::morphologyEx (the definition it replaces), bit for bit.
#include "polygmap/perception/rect_morphology.hpp"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace polygmap::perception {
namespace {

using Border = RectMorphology::Border;

cv::Mat1b randomImage(std::mt19937& rng, int rows, int cols, bool binary) {
  cv::Mat1b m(rows, cols);
  std::uniform_int_distribution<int> v(0, 255);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double density = u(rng);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) m(y, x) = binary ? (u(rng) < density ? 255 : 0) : static_cast<uint8_t>(v(rng));
  return m;
}

int differing(const cv::Mat1b& a, const cv::Mat1b& b) {
  if (a.size() != b.size()) return -1;
  return cv::countNonZero(a != b);
}

cv::Mat1b reference(const cv::Mat1b& src, int k, int op, Border border) {
  cv::Mat1b out;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  if (border == Border::Ignore) {
    cv::morphologyEx(src, out, op, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::morphologyDefaultBorderValue());
  } else {
    cv::morphologyEx(src, out, op, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, cv::Scalar(0));
  }
  return out;
}

TEST(RectMorphology, MatchesOpenCvOnRandomImages) {
  std::mt19937 rng(7);
  RectMorphology m;
  int cases = 0;
  for (int trial = 0; trial < 120; ++trial) {
    std::uniform_int_distribution<int> size(1, 90);
    const int rows = size(rng), cols = size(rng);
    const cv::Mat1b src = randomImage(rng, rows, cols, trial % 3 != 0);
    for (int k : {1, 3, 5, 7, 13, 21}) {
      for (Border b : {Border::Ignore, Border::Zero}) {
        cv::Mat1b ours;
        m.close(src, ours, k, b);
        EXPECT_EQ(differing(ours, reference(src, k, cv::MORPH_CLOSE, b)), 0) << rows << "x" << cols << " k " << k;
        m.open(src, ours, k, b);
        EXPECT_EQ(differing(ours, reference(src, k, cv::MORPH_OPEN, b)), 0) << rows << "x" << cols << " k " << k;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 120 * 12);
}

TEST(RectMorphology, ClosingFillsAGapAndKeepsEdgesAtTheBorder) {
  // A vertical edge broken by a 3-px gap, touching the image's top: a 5x5 closing joins it, and
  // with the border ignored the edge keeps its pixels in the first rows (with 0 outside, the
  // erosion would clear everything within 2 px of the border).
  cv::Mat1b e(20, 20, uchar(0));
  e.colRange(9, 11).setTo(255);
  e.rowRange(8, 11).setTo(0);
  RectMorphology m;
  cv::Mat1b c;
  m.close(e, c, 5, Border::Ignore);
  for (int y = 0; y < 20; ++y) EXPECT_EQ(c(y, 9), 255) << y;
  EXPECT_EQ(c(9, 8), 0);
  m.close(e, c, 5, Border::Zero);
  EXPECT_EQ(c(0, 9), 0);
  EXPECT_EQ(c(9, 9), 255);
}

TEST(RectMorphology, ARoiIsReadAloneAndWrittenInPlace) {
  // Opening a ROI in place: the parent's pixels around the ROI are neither read nor written.
  std::mt19937 rng(3);
  cv::Mat1b parent(40, 50, uchar(255));
  const cv::Rect roi(10, 5, 25, 20);
  randomImage(rng, roi.height, roi.width, true).copyTo(parent(roi));
  const cv::Mat1b before = parent.clone();
  const cv::Mat1b expected = reference(parent(roi).clone(), 3, cv::MORPH_OPEN, Border::Zero);
  cv::Mat1b sub = parent(roi);
  RectMorphology m;
  m.open(sub, sub, 3, Border::Zero);
  EXPECT_EQ(sub.data, parent(roi).data);  // written in place, not reallocated
  EXPECT_EQ(differing(parent(roi), expected), 0);
  cv::Mat1b outside = parent.clone(), outside_before = before.clone();
  outside(roi).setTo(0);
  outside_before(roi).setTo(0);
  EXPECT_EQ(differing(outside, outside_before), 0);
  // The ROI's first row, next to the parent's 255s, is eroded as if outside were 0.
  cv::Mat1b full(roi.height, roi.width, uchar(255));
  m.open(full, full, 3, Border::Zero);
  EXPECT_EQ(full(0, 5), 255);  // erode then dilate restores a full image (the dilation re-grows it)
  cv::Mat1b line(5, 5, uchar(0));
  line.row(0).setTo(255);
  m.open(line, line, 3, Border::Zero);
  EXPECT_EQ(cv::countNonZero(line), 0);  // a 1-px line at the border does not survive the opening
}

TEST(RectMorphology, RefusesAnEvenKernel) {
  RectMorphology m;
  cv::Mat1b a(4, 4, uchar(0)), b;
  EXPECT_THROW(m.close(a, b, 4, Border::Ignore), std::invalid_argument);
  EXPECT_THROW(m.open(a, b, 0, Border::Zero), std::invalid_argument);
}

}  // namespace
}  // namespace polygmap::perception
