#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/feedforward.h"
#include "test_util.h"

using namespace neurodyn;

namespace {

struct Obj { cv::Scalar a, b; int variant; const char* label; };
const Obj kObjects[] = {{{40, 60, 220}, {200, 160, 30}, 0, "red-L"},
                        {{200, 60, 20}, {20, 200, 30}, 1, "blue-disc"},
                        {{30, 200, 200}, {150, 30, 150}, 2, "yellow-triangle"},
                        {{40, 60, 220}, {200, 160, 30}, 2, "red-triangle"}};

Memory learnAll() {
  Memory m;
  for (const auto& o : kObjects)
    m.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, o.a, o.b, o.variant), o.label,
            {63.5, 63.5});
  return m;
}

}  // namespace

TEST(FeedForward, FindsEachObjectItsPlaceAndItsTurn) {
  const Params p;
  const Memory memory = learnAll();
  FeedForwardMatcher matcher(p);
  const cv::Point2d places[] = {{150, 100}, {90, 170}, {128, 128}};
  const double angles[] = {40, -40, 0, 120};
  int k = 0;
  for (const auto& o : kObjects)
    for (double a : angles) {
      const cv::Point2d at = places[k++ % 3];
      const cv::Mat img = neurodyn_test::syntheticObject({256, 256}, at, a, o.a, o.b, o.variant);
      const MatchResult r = matcher.match(computeFeatures(img, p.features), memory);
      EXPECT_EQ(r.label, o.label) << "angle " << a;
      EXPECT_LT(cv::norm(r.position - at), 5.0) << o.label << " at " << at << " angle " << a;
      EXPECT_LT(std::abs(wrapDegrees(r.angle_deg - a)), 8.0) << o.label << " angle " << a;
      ASSERT_EQ(r.view_scores.size(), memory.size());
      EXPECT_DOUBLE_EQ(*std::max_element(r.view_scores.begin(), r.view_scores.end()), r.score);
    }
}

TEST(FeedForward, LearnedAngleIsAddedToTheFoundRotation) {
  const Params p;
  Memory m;
  const Obj& o = kObjects[0];
  // Learned while turned by 30 degrees: a test turned by 70 is 40 degrees from that view.
  m.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 30, o.a, o.b, o.variant), o.label,
          {63.5, 63.5}, 30);
  FeedForwardMatcher matcher(p);
  const cv::Mat img = neurodyn_test::syntheticObject({256, 256}, {120, 140}, 70, o.a, o.b, o.variant);
  const MatchResult r = matcher.match(computeFeatures(img, p.features), m);
  EXPECT_LT(std::abs(wrapDegrees(r.angle_deg - 70)), 8.0) << r.angle_deg;
}

TEST(FeedForward, EmptyMemoryAndForeignLayoutAreErrors) {
  const Params p;
  FeedForwardMatcher matcher(p);
  const cv::Mat img(128, 128, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(matcher.match(computeFeatures(img, p.features), Memory(p)), Error);
  Params other = p;
  other.histograms.rf_sigmas = {6.0};
  Memory m(other);
  m.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {1, 2, 200}, {200, 1, 1}), "x",
          {63.5, 63.5});
  EXPECT_THROW(matcher.match(computeFeatures(img, p.features), m), Error);
}

TEST(FeedForward, FollowsTheMemoryWhenItChanges) {
  const Params p;
  Memory m = learnAll();
  FeedForwardMatcher matcher(p);
  const Obj& o = kObjects[1];
  const FeatureMaps maps =
      computeFeatures(neurodyn_test::syntheticObject({256, 256}, {128, 128}, 0, o.a, o.b, o.variant), p.features);
  EXPECT_EQ(matcher.match(maps, m).label, o.label);
  m.forget(o.label);
  EXPECT_NE(matcher.match(maps, m).label, o.label);
}

// Real photographs: COIL objects learned from view 0, found again moved on a larger canvas.
TEST(FeedForward, CoilObjectsMovedOnALargerCanvas) {
  const std::string dir = NEURODYN_COIL_DIR;
  if (!std::filesystem::exists(dir + "/obj31__0.png")) GTEST_SKIP() << "COIL folder absent: " << dir;
  const Params p;
  Memory m(p);
  for (int n = 31; n <= 50; ++n)
    m.learn(cv::imread(dir + "/obj" + std::to_string(n) + "__0.png"), "obj" + std::to_string(n),
            {63.5, 63.5});
  FeedForwardMatcher matcher(p);
  int right = 0, placed = 0;
  for (int n = 31; n <= 50; ++n) {
    const cv::Mat img = cv::imread(dir + "/obj" + std::to_string(n) + "__0.png");
    cv::Mat canvas(256, 256, CV_8UC3, cv::Scalar::all(0));
    const cv::Point off(20 + (n * 37) % 100, 10 + (n * 53) % 110);
    img.copyTo(canvas(cv::Rect(off, img.size())));
    const MatchResult r = matcher.match(computeFeatures(canvas, p.features), m);
    right += r.label == "obj" + std::to_string(n);
    placed += cv::norm(r.position - cv::Point2d(off.x + 63.5, off.y + 63.5)) < 6.0;
  }
  EXPECT_GE(right, 19);
  EXPECT_GE(placed, 19);
}
