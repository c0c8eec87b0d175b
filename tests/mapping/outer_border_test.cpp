// Border following from one cell (outer_border.hpp) against OpenCV's findContours on the same
// masks: the outer border of the region containing a seed, point for point.
#include "polygmap/mapping/outer_border.hpp"

#include <algorithm>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace polygmap::mapping {
namespace {

MaskView view(const cv::Mat1b& m) { return {m.ptr(0), m.cols, m.rows, m.step1()}; }

// findContours' external contours (CHAIN_APPROX_SIMPLE) and, per set cell, the index of the
// contour of its region (from the labelled 8-connected components).
void reference(const cv::Mat1b& m, std::vector<std::vector<cv::Point>>& contours, cv::Mat1i& labels) {
  cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::connectedComponents(m, labels, 8, CV_32S);
}

TEST(OuterBorder, SquareAndIsolatedCell) {
  cv::Mat1b m(10, 12, uchar(0));
  m(cv::Rect(2, 3, 5, 4)).setTo(255);
  m(8, 10) = 255;
  const auto sq = outerBorderFrom(view(m), {4, 5});
  // The four corners, from the top-left, counter-clockwise on the screen as findContours lists them.
  ASSERT_EQ(sq.size(), 4u);
  EXPECT_EQ(sq[0], cv::Point(2, 3));
  EXPECT_EQ(sq[1], cv::Point(2, 6));
  EXPECT_EQ(sq[2], cv::Point(6, 6));
  EXPECT_EQ(sq[3], cv::Point(6, 3));
  const auto one = outerBorderFrom(view(m), {10, 8});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], cv::Point(10, 8));
  EXPECT_TRUE(outerBorderFrom(view(m), {0, 0}).empty());  // an unset seed
  EXPECT_TRUE(traceBorder(view(m), {3, 4}).empty());      // its west neighbour is set
}

TEST(OuterBorder, RingWithAHoleIsTracedOutsideFromASeedEastOfTheHole) {
  cv::Mat1b m(20, 20, uchar(0));
  m(cv::Rect(3, 3, 12, 12)).setTo(255);
  m(cv::Rect(6, 6, 5, 5)).setTo(0);  // a hole
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat1i labels;
  reference(m, contours, labels);
  ASSERT_EQ(contours.size(), 1u);
  EXPECT_EQ(outerBorderFrom(view(m), {12, 8}), contours[0]);  // west of it: the hole, then the region
  // The hole's own border, traced from its east side, turns the other way.
  EXPECT_GT(signedChainArea(traceBorder(view(m), {11, 8})), 0.0);
  EXPECT_LT(signedChainArea(traceBorder(view(m), {3, 8})), 0.0);
}

TEST(OuterBorder, MatchesFindContoursOnRandomMasks) {
  std::mt19937 rng(7);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 5 + static_cast<int>(rng() % 40), h = 5 + static_cast<int>(rng() % 40);
    cv::Mat1f noise(h, w);
    cv::randu(noise, 0.0f, 1.0f);
    // Blobs with ragged edges, holes, pinches and one-cell lines: smoothed noise thresholded.
    if (trial % 3 != 0) cv::blur(noise, noise, cv::Size(3, 3));
    cv::Mat1b m = noise > (trial % 3 == 0 ? 0.6f : 0.5f);
    std::vector<std::vector<cv::Point>> contours;
    cv::Mat1i labels;
    reference(m, contours, labels);
    for (const auto& c : contours) {
      const cv::Point seed = c[c.size() / 2];  // any cell of its region: one of its border's
      const auto got = outerBorderFrom(view(m), seed);
      ASSERT_EQ(got, c) << "trial " << trial << " seed " << seed;
      ++compared;
    }
    // Seeds deep inside a region give its border too (regions inside another's hole have none
    // among the external contours: skipped).
    std::set<int> external;
    for (const auto& c : contours) external.insert(labels(c.front().y, c.front().x));
    for (int y = 0; y < h; y += 7) {
      for (int x = 0; x < w; x += 5) {
        if (!m(y, x) || !external.count(labels(y, x))) continue;
        const auto got = outerBorderFrom(view(m), {x, y});
        ASSERT_FALSE(got.empty());
        const cv::Point p = got.front();
        EXPECT_EQ(labels(p.y, p.x), labels(y, x)) << "trial " << trial;
        const auto it = std::find_if(contours.begin(), contours.end(), [&](const auto& c) { return c.front() == p; });
        ASSERT_NE(it, contours.end()) << "trial " << trial;
        EXPECT_EQ(got, *it) << "trial " << trial << " seed " << x << "," << y;
      }
    }
  }
  EXPECT_GT(compared, 500);
}

}  // namespace
}  // namespace polygmap::mapping
