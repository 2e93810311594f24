#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/features.h"
#include "neurodyn/core/receptive_field.h"

using namespace neurodyn;

namespace {

int argmax(const std::vector<float>& h) {
  return static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
}

int cyclicDistance(int a, int b, int n) {
  const int d = std::abs(a - b) % n;
  return std::min(d, n - d);
}

}  // namespace

TEST(Hue, PureColoursLandInTheirBin) {
  const Params p;
  struct C { cv::Scalar bgr; double hue; };
  const C colours[] = {{{0, 0, 255}, 0},   {{0, 255, 255}, 60}, {{0, 255, 0}, 120},
                       {{255, 255, 0}, 180}, {{255, 0, 0}, 240}, {{255, 0, 255}, 300},
                       {{0, 128, 255}, 30}};
  for (const auto& c : colours) {
    const cv::Mat img(64, 64, CV_8UC3, c.bgr);
    const FeatureMaps maps = computeFeatures(img, p.features);
    const auto h = receptiveFieldHistogram(maps.hue, kHueRange, p.histograms.hue_bins,
                                           {16, 16}, 5.0, 3.0);
    const int want = featureBin(static_cast<float>(c.hue), kHueRange, p.histograms.hue_bins);
    EXPECT_EQ(argmax(h), want) << "hue " << c.hue;
    EXPECT_GT(h[want], 0.9f) << "hue " << c.hue;
  }
}

TEST(Hue, GreyAndDarkPixelsHaveNoHue) {
  const Params p;
  for (const cv::Scalar& bgr : {cv::Scalar(128, 128, 128), cv::Scalar(10, 0, 20), cv::Scalar(26, 26, 26)}) {
    const FeatureMaps maps = computeFeatures(cv::Mat(32, 32, CV_8UC3, bgr), p.features);
    EXPECT_EQ(cv::countNonZero(maps.hue != kNoFeature), 0) << bgr;
  }
}

// A bright bar at angle a (ccw as displayed) on black: its edges' orientations peak within one bin of a.
TEST(Orientation, BarAtSeveralAnglesLandsWithinOneBin) {
  const Params p;
  const int bins = p.histograms.orientation_bins;
  for (double a : {0.0, 20.0, 45.0, 70.0, 90.0, 115.0, 135.0, 160.0}) {
    cv::Mat img(128, 128, CV_8UC3, cv::Scalar::all(0));
    const double t = a * CV_PI / 180.0;
    const cv::Point2d d(std::cos(t), -std::sin(t));  // image rows grow downwards
    cv::line(img, cv::Point2d(64, 64) - 50 * d, cv::Point2d(64, 64) + 50 * d, cv::Scalar(0, 200, 255), 9,
             cv::LINE_AA);
    const FeatureMaps maps = computeFeatures(img, p.features);
    for (int c = 0; c < 3; ++c) {
      const auto h = receptiveFieldHistogram(maps.orientation[c], kOrientationRange, bins,
                                             maps.toMap({64, 64}), 10.0, 3.0);
      const int want = featureBin(static_cast<float>(a), kOrientationRange, bins);
      EXPECT_LE(cyclicDistance(argmax(h), want, bins), 1) << "angle " << a << " channel " << c;
    }
  }
}

TEST(Orientation, SteeringMatchesTheBasisAndPeaksAcrossTheEdge) {
  cv::Mat1f img(32, 32, 0.0f);
  img(cv::Rect(16, 0, 16, 32)) = 1.0f;  // a vertical edge, dark to bright towards +x
  const SteerableBasis b = steerableBasis(img, 1.0);
  EXPECT_NEAR(b.steer(0)(16, 15), b.dx(16, 15), 1e-6);
  EXPECT_NEAR(b.steer(90)(16, 15), b.dy(16, 15), 1e-6);
  double best = -1, best_angle = -1;
  for (double a = 0; a < 360; a += 5) {
    const double r = b.steer(a)(16, 15);
    if (r > best) best = r, best_angle = a;
  }
  EXPECT_NEAR(best_angle, 0.0, 1e-9);  // gradient points to +x
  EXPECT_NEAR(b.orientation(0.01)(16, 15), 90.0f, 1e-3);  // the edge itself runs vertically
}

TEST(Orientation, UniformImageHasNoEdges) {
  const FeatureMaps maps = computeFeatures(cv::Mat(64, 64, CV_8UC3, cv::Scalar(30, 90, 200)), Params().features);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(cv::countNonZero(maps.orientation[c] != kNoFeature), 0);
}

TEST(Features, WorkingResolutionFollowsDownsample) {
  Params p;
  const FeatureMaps a = computeFeatures(cv::Mat(128, 128, CV_8UC3, cv::Scalar::all(0)), p.features);
  EXPECT_EQ(a.size(), cv::Size(64, 64));
  const FeatureMaps b = computeFeatures(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)), p.features);
  EXPECT_EQ(b.size(), cv::Size(160, 120));
  EXPECT_NEAR(b.toImage(b.toMap({100.0, 50.0})).x, 100.0, 1e-9);
  EXPECT_NEAR(b.toMap({0.5, 0.5}).x, 0.0, 1e-9);  // a map pixel covers input pixels 0 and 1
}

TEST(Features, MonoInputTurnsTheColourChannelsOff) {
  cv::Mat img(64, 64, CV_8UC1, cv::Scalar(0));
  cv::rectangle(img, cv::Rect(20, 20, 24, 24), cv::Scalar(255), cv::FILLED);
  const FeatureMaps maps = computeFeatures(img, Params().features);
  EXPECT_FALSE(maps.colour);
  EXPECT_EQ(cv::countNonZero(maps.hue != kNoFeature), 0);
  EXPECT_EQ(cv::countNonZero(maps.orientation[1] != kNoFeature), 0);
  EXPECT_EQ(cv::countNonZero(maps.orientation[2] != kNoFeature), 0);
  EXPECT_GT(cv::countNonZero(maps.orientation[0] != kNoFeature), 10);
}

TEST(Features, BadImagesAreRefused) {
  const FeatureParams p;
  EXPECT_THROW(computeFeatures(cv::Mat(), p), Error);
  EXPECT_THROW(computeFeatures(cv::Mat(64, 64, CV_16UC3, cv::Scalar::all(0)), p), Error);
  EXPECT_THROW(computeFeatures(cv::Mat(64, 64, CV_8UC4, cv::Scalar::all(0)), p), Error);
  EXPECT_THROW(computeFeatures(cv::Mat(64, 64, CV_32FC3, cv::Scalar::all(0)), p), Error);
  EXPECT_THROW(computeFeatures(cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0)), p), Error);
}

// computeFeatures' fused passes give exactly the maps of their definition, step by step: OpenCV's
// float HSV and YCrCb of the downsampled image, steerableBasis, its orientation() and magnitude()
// per channel, and the max-pooled Y magnitude; with one OpenCV thread and with two.
TEST(Features, FusedPassesEqualTheirDefinition) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 70, 80));
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
  cv::circle(img, {100, 120}, 40, cv::Scalar(30, 200, 40), cv::FILLED);
  const FeatureParams p;
  cv::Mat small, f, hsv, ycrcb;
  cv::resize(img, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  small.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);
  cv::cvtColor(f, ycrcb, cv::COLOR_BGR2YCrCb);
  std::vector<cv::Mat1f> hsv_planes, planes;
  cv::split(hsv, hsv_planes);
  cv::split(ycrcb, planes);
  const int threads = cv::getNumThreads();
  for (int n : {1, 2}) {
    cv::setNumThreads(n);
    const FeatureMaps maps = computeFeatures(img, p);
    for (int c = 0; c < 3; ++c) {
      const SteerableBasis b = steerableBasis(planes[c], p.filter_sigma);
      const double thr = c == 0 ? p.edge_threshold_y : p.edge_threshold_c;
      EXPECT_EQ(cv::norm(maps.orientation[c], b.orientation(thr), cv::NORM_INF), 0.0) << c;
      EXPECT_EQ(cv::norm(maps.magnitude[c], b.magnitude(), cv::NORM_INF), 0.0) << c;
    }
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        const bool has = hsv_planes[1](y, x) >= p.hue_min_saturation && hsv_planes[2](y, x) >= p.hue_min_value;
        const float h = hsv_planes[0](y, x) >= 360.0f ? hsv_planes[0](y, x) - 360.0f : hsv_planes[0](y, x);
        ASSERT_EQ(maps.hue(y, x), has ? h : kNoFeature) << x << ", " << y;
      }
    cv::Mat1f shape;
    cv::dilate(maps.magnitude[0], shape, cv::getStructuringElement(cv::MORPH_RECT, {p.shape_pool, p.shape_pool}),
               cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    EXPECT_EQ(cv::norm(maps.shape, shape, cv::NORM_INF), 0.0);
  }
  cv::setNumThreads(threads);
}

// The maps of one frame stay valid while later frames reuse the recycled blocks of dropped ones.
TEST(Features, MapsOutliveLaterFrames) {
  const FeatureParams p;
  cv::Mat a(96, 128, CV_8UC3, cv::Scalar(20, 40, 200)), b(96, 128, CV_8UC3, cv::Scalar(200, 40, 20));
  const FeatureMaps first = computeFeatures(a, p);
  const cv::Mat1f hue = first.hue.clone();
  for (int i = 0; i < 5; ++i) (void)computeFeatures(b, p);
  EXPECT_EQ(cv::norm(first.hue, hue, cv::NORM_INF), 0.0);
}

// The maps cut to a mask: features inside it unchanged, none outside; a mask of another size is an error.
TEST(MaskedMaps, KeepInsideAndNothingOutside) {
  cv::Mat3b img(96, 96, cv::Vec3b(0, 0, 0));
  cv::rectangle(img, cv::Rect(10, 10, 76, 76), cv::Scalar(40, 60, 220), cv::FILLED);
  cv::line(img, {10, 48}, {86, 60}, cv::Scalar::all(255), 2);
  const FeatureMaps maps = computeFeatures(img, FeatureParams());
  cv::Mat1b keep(maps.size(), uchar(0));
  keep(cv::Rect(0, 0, keep.cols / 2, keep.rows)).setTo(255);
  const FeatureMaps cut = maskedMaps(maps, keep);
  for (int c = 0; c < kHistogramChannels; ++c)
    for (int y = 0; y < keep.rows; ++y)
      for (int x = 0; x < keep.cols; ++x) {
        const float want = keep(y, x) ? maps.channel(c)(y, x) : kNoFeature;
        ASSERT_EQ(cut.channel(c)(y, x), want) << "channel " << c << " at " << x << ", " << y;
        ASSERT_EQ(cut.shape(y, x), keep(y, x) ? maps.shape(y, x) : 0.0f);
      }
  EXPECT_EQ(cut.id, maps.id);
  // A speckled mask (many runs a row, kept and cut at either end, any non-zero value keeps).
  cv::Mat1b speckle(maps.size());
  cv::randu(speckle, 0, 3);
  speckle.col(0).setTo(1);
  speckle.col(speckle.cols - 1).setTo(0);
  const FeatureMaps cut2 = maskedMaps(maps, speckle);
  for (int c = 0; c < kHistogramChannels; ++c)
    for (int y = 0; y < speckle.rows; ++y)
      for (int x = 0; x < speckle.cols; ++x) {
        ASSERT_EQ(cut2.channel(c)(y, x), speckle(y, x) ? maps.channel(c)(y, x) : kNoFeature) << c << " " << x << ", " << y;
        ASSERT_EQ(cut2.shape(y, x), speckle(y, x) ? maps.shape(y, x) : 0.0f);
      }
  EXPECT_THROW(maskedMaps(maps, cv::Mat1b(3, 3, uchar(255))), Error);
}

// A picture that covers part of the image (a table view's camera footprint, black beyond): its border
// is a strong edge of no object. seenMapMask keeps the features well inside the picture only.
TEST(Features, TheBorderOfThePictureCarriesNoFeature) {
  cv::Mat3b img(240, 320, cv::Vec3b(0, 0, 0));
  cv::Mat1b seen(img.size(), uchar(0));
  const std::vector<cv::Point> footprint = {{40, 10}, {280, 10}, {310, 230}, {10, 230}};
  cv::fillConvexPoly(seen, footprint, cv::Scalar(255));
  cv::Mat3b texture(img.size());
  cv::randu(texture, cv::Scalar(90, 140, 170), cv::Scalar(130, 190, 230));  // a wood-like tan
  cv::GaussianBlur(texture, texture, {0, 0}, 3.0);
  texture.copyTo(img, seen);
  const FeatureParams p;
  const FeatureMaps maps = computeFeatures(img, p);
  const cv::Mat1b keep = seenMapMask(seen, maps, p);
  ASSERT_EQ(keep.size(), maps.size());
  // The border's edges are there before the cut ...
  cv::Mat1b border_px;
  cv::resize(seen, border_px, maps.size(), 0, 0, cv::INTER_AREA);
  cv::Mat1b border = (border_px > 0) & (border_px < 255);
  int edges_before = 0, edges_after = 0;
  const FeatureMaps cut = maskedMaps(maps, keep);
  for (int y = 0; y < border.rows; ++y)
    for (int x = 0; x < border.cols; ++x)
      if (border(y, x)) {
        edges_before += maps.orientation[0](y, x) != kNoFeature;
        edges_after += cut.orientation[0](y, x) != kNoFeature || cut.shape(y, x) != 0;
      }
  EXPECT_GT(edges_before, border.rows);  // most of the border is an edge
  EXPECT_EQ(edges_after, 0);
  // ... and the inside of the picture is kept as it was.
  EXPECT_EQ(keep(maps.size().height / 2, maps.size().width / 2), 255);
  EXPECT_EQ(keep(0, maps.size().width / 2), 0);  // along the top the picture begins 10 px down
  const int kept = cv::countNonZero(keep);
  cv::Mat1b seen_small = border_px == 255;
  EXPECT_GT(kept, cv::countNonZero(seen_small) * 3 / 4);
  // Where the image ends the picture does not: a full footprint keeps every map pixel.
  EXPECT_EQ(cv::countNonZero(seenMapMask(cv::Mat1b(img.size(), uchar(255)), maps, p)), maps.size().area());
  EXPECT_THROW(seenMapMask(cv::Mat1b(10, 10, uchar(255)), maps, p), Error);
}
