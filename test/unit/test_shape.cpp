#include <gtest/gtest.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/features.h"
#include "neurodyn/core/shape.h"
#include "test_util.h"

using namespace neurodyn;

namespace {

cv::Mat1f templateOf(const cv::Mat& img, cv::Point2d centre_px, const Params& p) {
  const FeatureMaps maps = computeFeatures(img, p.features);
  return shapeTemplate(maps.shape, maps.toMap(centre_px), p.histograms.grid_step, p.histograms.shape_cells);
}

}  // namespace

// Turning the object and then taking its template agrees with turning its template, and clearly less
// so with the unturned template (so the comparison can tell rotations apart).
TEST(ShapeTemplate, OfARotatedImageEqualsTheRotatedTemplate) {
  const Params p;
  const cv::Size canvas(128, 128);
  const cv::Point2d centre(63.5, 63.5);
  const cv::Mat upright = neurodyn_test::syntheticObject(canvas, centre, 0, {40, 60, 220}, {200, 160, 30});
  const cv::Mat1f t0 = templateOf(upright, centre, p);
  ASSERT_GT(cv::norm(t0), 0.0);
  for (double a : {25.0, 60.0, 90.0, 145.0, 200.0, -70.0}) {
    const cv::Mat turned = neurodyn_test::syntheticObject(canvas, centre, a, {40, 60, 220}, {200, 160, 30});
    const cv::Mat1f ta = templateOf(turned, centre, p);
    const double same = cosineSimilarity(ta, rotateTemplate(t0, a));
    const double unturned = cosineSimilarity(ta, t0);
    EXPECT_GT(same, 0.85) << "angle " << a;
    EXPECT_GT(same, unturned + 0.1) << "angle " << a;
  }
}

// Gaussian resampling turns the same way as bilinear rotation, and smooths every angle alike: the
// energy of a turned point varies by some 20 % over the angles, where bilinear rotation keeps it whole at
// right angles and spreads it over four cells elsewhere (half its energy at 45 degrees).
TEST(ShapeTemplate, GaussianRotationSmoothsEveryAngleAlike) {
  cv::Mat1f t(15, 15, 0.0f);
  t(7, 11) = 1.0f;  // a point right of the centre
  const double sigma = 0.6;
  const cv::Mat1f up = rotateTemplate(t, 90.0, sigma);
  cv::Point at;
  cv::minMaxLoc(up, nullptr, nullptr, nullptr, &at);
  EXPECT_EQ(at, cv::Point(7, 3)) << "turned counter-clockwise as displayed, like the bilinear rotation";
  double lo = 1e9, hi = 0, lo_bilinear = 1e9, hi_bilinear = 0;
  for (double a = 0; a < 360; a += 11.25) {
    const double e = cv::norm(rotateTemplate(t, a, sigma), cv::NORM_L2SQR);
    const double eb = cv::norm(rotateTemplate(t, a), cv::NORM_L2SQR);
    lo = std::min(lo, e), hi = std::max(hi, e);
    lo_bilinear = std::min(lo_bilinear, eb), hi_bilinear = std::max(hi_bilinear, eb);
  }
  EXPECT_LT(hi / lo, 1.25) << "Gaussian: " << hi / lo << ", bilinear: " << hi_bilinear / lo_bilinear;
  EXPECT_GT(hi_bilinear / lo_bilinear, 2.0) << "bilinear: " << hi_bilinear / lo_bilinear;
}

TEST(ShapeTemplate, RotationByZeroAndFullTurnIsIdentity) {
  cv::Mat1f t(15, 15, 0.0f);
  t(3, 4) = 1.0f;
  t(10, 7) = 0.5f;
  EXPECT_LT(cv::norm(rotateTemplate(t, 0.0) - t), 1e-6);
  EXPECT_LT(cv::norm(rotateTemplate(t, 360.0) - t), 1e-5);
  // +90 degrees ccw as displayed: the cell right of the centre moves above it.
  cv::Mat1f r(15, 15, 0.0f);
  r(7, 10) = 1.0f;
  const cv::Mat1f up = rotateTemplate(r, 90.0);
  EXPECT_NEAR(up(4, 7), 1.0f, 1e-4);
}

TEST(RotateHistogram, CyclicShiftOfOrientations) {
  const std::vector<float> h = {1, 0, 0, 0, 0, 0, 0, 0};  // 8 bins over 180 degrees
  auto r = rotateHistogram(h, 22.5, 180);
  EXPECT_FLOAT_EQ(r[1], 1.0f);
  r = rotateHistogram(h, -22.5, 180);
  EXPECT_FLOAT_EQ(r[7], 1.0f);
  r = rotateHistogram(h, 180, 180);  // an edge turned by half a circle is the same edge
  EXPECT_FLOAT_EQ(r[0], 1.0f);
  r = rotateHistogram(h, 11.25, 180);  // half a bin: shared by two bins
  EXPECT_FLOAT_EQ(r[0], 0.5f);
  EXPECT_FLOAT_EQ(r[1], 0.5f);
}

// The orientation histogram of a turned image is the cyclically shifted histogram of the original.
TEST(RotateHistogram, MatchesTheHistogramOfATurnedImage) {
  const Params p;
  const cv::Point2d centre(95.5, 95.5);
  const cv::Mat a = neurodyn_test::syntheticObject({192, 192}, centre, 0, {40, 60, 220}, {200, 160, 30});
  const cv::Mat b = neurodyn_test::syntheticObject({192, 192}, centre, 45, {40, 60, 220}, {200, 160, 30});
  const FeatureMaps ma = computeFeatures(a, p.features), mb = computeFeatures(b, p.features);
  const int bins = p.histograms.orientation_bins;
  const auto ha = receptiveFieldHistogram(ma.orientation[0], 180, bins, ma.toMap(centre), 10, 3);
  const auto hb = receptiveFieldHistogram(mb.orientation[0], 180, bins, mb.toMap(centre), 10, 3);
  const auto ha45 = rotateHistogram(ha, 45, 180);
  auto dist = [](const std::vector<float>& x, const std::vector<float>& y) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += (x[i] - y[i]) * (x[i] - y[i]);
    return std::sqrt(s);
  };
  EXPECT_LT(dist(hb, ha45), 0.5 * dist(hb, ha));
}

TEST(RotateHistogram, EachExtentBlockTurnsOnItsOwn) {
  const std::vector<float> h = {1, 0, 0, 0, 0, 0, 0, 1};  // two 4-bin histograms side by side
  const auto r = rotateHistogramBlocks(h, 45, 180, 2);
  EXPECT_EQ(r, (std::vector<float>{0, 1, 0, 0, 1, 0, 0, 0}));
  EXPECT_THROW(rotateHistogramBlocks(h, 45, 180, 3), neurodyn::Error);
}

TEST(ObjectExtent, OutlinesTheCellsOnTheObjectAndGrowsByTheMargin) {
  cv::Mat1f t(15, 15, 0.0f);
  cv::rectangle(t, cv::Rect(5, 4, 5, 7), cv::Scalar(1.0), 1);  // an outline of edges, 5 x 7 cells
  const cv::Mat1f e0 = objectExtent(t, 0.25, 0);
  EXPECT_EQ(cv::countNonZero(e0), 35) << "the hull of the outline, its inside included";
  EXPECT_EQ(e0(7, 7), 1.0f);
  EXPECT_EQ(e0(0, 0), 0.0f);
  const cv::Mat1f e1 = objectExtent(t, 0.25, 1);
  EXPECT_EQ(cv::countNonZero(e1), 7 * 9);
  // Nothing to outline: every cell counts.
  EXPECT_EQ(cv::countNonZero(objectExtent(cv::Mat1f(15, 15, 0.0f), 0.25, 1)), 225);
}

TEST(ScaleTemplate, IdentityAtOneAndSizesScaleAboutTheCentre) {
  cv::Mat1f t(15, 15, 0.0f);
  cv::circle(t, {7, 7}, 3, cv::Scalar(1.0), -1);
  EXPECT_LT(cv::norm(scaleTemplate(t, 1.0) - t, cv::NORM_INF), 1e-6);
  const double area = cv::sum(t)[0];
  EXPECT_NEAR(cv::sum(scaleTemplate(t, 1.5))[0] / area, 1.5 * 1.5, 0.35);
  EXPECT_NEAR(cv::sum(scaleTemplate(t, 0.7))[0] / area, 0.7 * 0.7, 0.15);
  // The centre stays where it was.
  const cv::Moments mo = cv::moments(scaleTemplate(t, 1.5));
  EXPECT_NEAR(mo.m10 / mo.m00, 7.0, 0.05);
  EXPECT_NEAR(mo.m01 / mo.m00, 7.0, 0.05);
  EXPECT_THROW(scaleMatrix(15, 0.0), Error);
}

// A colour most of the grid holds is common (near 0), one only a cell holds is rare (1), and the
// fraction in between follows log(b) / log(common).
TEST(ColourRarity, TheCommonColourCountsLittleAndAUniqueOneFully) {
  std::array<cv::Mat1f, 3> g;
  for (auto& c : g) c = cv::Mat1f(20, 20, 0.8f);  // a pale table, 400 cells
  g[1](3, 4) = 0.2f;                              // one cell of another colour
  for (int x = 0; x < 20; ++x) g[2](10, x) = 0.2f;  // a row of a third: 20 of 400 cells, 5 %
  const cv::Mat1f q = colourRarity(g, std::sqrt(0.02), 0.05);
  EXPECT_EQ(q(3, 4), 1.0f) << "a colour of one cell in 400";
  EXPECT_NEAR(q(10, 7), 1.0f, 1e-5) << "a colour of 5 %: at the common fraction";
  EXPECT_NEAR(q(0, 0), std::log(379.0 / 400) / std::log(0.05), 1e-4) << "the pale table";
  // Colours within the radius count as one; far ones do not.
  g[0](15, 15) = 0.8f + 0.05f;
  EXPECT_LT(colourRarity(g, std::sqrt(0.02), 0.05)(15, 15), 0.05f);
  EXPECT_THROW(colourRarity(g, 0.1, 1.0), Error);
  EXPECT_THROW(colourRarity({cv::Mat1f(), cv::Mat1f(), cv::Mat1f()}, 0.1, 0.05), Error);
}
