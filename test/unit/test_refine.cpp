// The precise position read-out (refine.h): the template taken from a shape map finds its place again
// to a fraction of a map pixel when the map is shifted by a sub-pixel amount and the search starts up
// to 1.5 grid cells away; a map without the pattern (or a poor fit) keeps the given centre.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/refine.h"
#include "neurodyn/core/shape.h"

using namespace neurodyn;

namespace {
// An object's edge map as the features make it: an outlined box with a stripe inside, blurred and
// max-pooled over 5 px (features.shape_pool), in a 160 x 120 map.
cv::Mat1f shapeMap(cv::Point2d shift) {
  cv::Mat1f m(120, 160, 0.0f);
  cv::rectangle(m, cv::Rect(60, 35, 40, 50), cv::Scalar(1.0), 2);
  cv::line(m, cv::Point(66, 50), cv::Point(94, 62), cv::Scalar(0.7), 2);
  cv::circle(m, cv::Point(75, 72), 5, cv::Scalar(0.5), 2);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 1.0);
  const cv::Matx23d t(1, 0, shift.x, 0, 1, shift.y);
  cv::warpAffine(m, m, t, m.size(), cv::INTER_CUBIC, cv::BORDER_CONSTANT, 0);
  cv::dilate(m, m, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  return m;
}
}  // namespace

TEST(Refine, FindsTheTemplateToASubPixelFromAnOffStart) {
  const int step = 4, cells = 15;
  const cv::Point2d at(80.0, 60.0);
  const cv::Mat1f templ = shapeTemplate(shapeMap({0, 0}), at, step, cells);
  RefineParams p;
  double worst = 0;
  for (const cv::Point2d s : {cv::Point2d(0.3, -0.4), cv::Point2d(-2.6, 1.7), cv::Point2d(3.2, 2.5)}) {
    const cv::Mat1f map = shapeMap(s);
    for (const cv::Point2d start : {cv::Point2d(0, 0), cv::Point2d(5, -3), cv::Point2d(-4, 6)}) {
      const Refinement r = refinePosition(map, templ, step, at + s + start, p);
      ASSERT_TRUE(r.valid) << "shift " << s << " start " << start;
      EXPECT_GT(r.score, 0.9);
      worst = std::max(worst, cv::norm(r.map_px - (at + s)));
    }
  }
  std::printf("[ figures  ] refine: worst error %.3f map px over 9 sub-pixel shifts and starts\n", worst);
  EXPECT_LT(worst, 0.25);
}

TEST(Refine, KeepsTheCentreWithoutAFitAndRefusesBadTemplates) {
  const int step = 4, cells = 15;
  const cv::Mat1f templ = shapeTemplate(shapeMap({0, 0}), {80, 60}, step, cells);
  RefineParams p;
  cv::Mat1f noise(120, 160);
  cv::randu(noise, 0.0f, 1.0f);  // no box anywhere: nothing fits well
  const Refinement r = refinePosition(noise, templ, step, {80, 60}, p);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.map_px, cv::Point2d(80, 60));
  // the box outside the window (12 map px away with a reach of 8): the fit rises to the rim
  p.search_cells = 2.0;
  const Refinement far = refinePosition(shapeMap({0, 0}), templ, step, {80 + 12, 60}, p);
  EXPECT_FALSE(far.valid);
  EXPECT_EQ(far.map_px, cv::Point2d(92, 60));
  // the window at the map's corner: padded, no exception
  EXPECT_NO_THROW(refinePosition(shapeMap({0, 0}), templ, step, {0, 0}, p));
  EXPECT_THROW(refinePosition(noise, cv::Mat1f(4, 4, 1.0f), step, {80, 60}, p), Error);
  EXPECT_THROW(refinePosition(noise, templ, 0, {80, 60}, p), Error);
}
