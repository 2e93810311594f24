#include <gtest/gtest.h>

#include <iostream>

#include "neurodyn/core/error.h"
#include "neurodyn/core/feedforward.h"
#include "neurodyn/core/recognizer.h"
#include "test_util.h"

using namespace neurodyn;

namespace {

using neurodyn_test::kObjects;
using neurodyn_test::learnAll;
using neurodyn_test::Obj;

Estimate runToDecision(Recognizer& r, const FeatureMaps& maps, const Memory& m, int max_iterations = 80) {
  Estimate e;
  for (int i = 0; i < max_iterations; ++i) {
    e = r.step(maps, m, r.dynamics().dt);
    if (e.decided) break;
  }
  return e;
}

}  // namespace

// The full loop: the known shift and rotation of a synthetic object within one grid step and 10 degrees.
class RecognizerPattern : public ::testing::TestWithParam<bool> {};

TEST_P(RecognizerPattern, RecoversShiftRotationAndIdentity) {
  Params p;
  p.dynamics.pattern_on_extent = GetParam();
  const Memory memory = learnAll(p);
  Recognizer rec(p);
  const double step_px = p.histograms.grid_step * p.features.downsample;
  struct Case { int object; cv::Point2d at; double angle; };
  const Case cases[] = {{0, {150, 100}, 40}, {1, {96, 160}, -30}, {2, {128, 128}, 0}, {0, {110, 150}, 120}};
  for (const auto& c : cases) {
    const Obj& o = kObjects[c.object];
    const cv::Mat img = neurodyn_test::syntheticObject({256, 256}, c.at, c.angle, o.a, o.b, o.variant);
    rec.reset();
    const Estimate e = runToDecision(rec, computeFeatures(img, p.features), memory);
    ASSERT_TRUE(e.decided) << o.label;
    EXPECT_EQ(e.label, o.label);
    EXPECT_LT(cv::norm(e.position - c.at), step_px) << o.label << " at " << c.at << " found " << e.position;
    EXPECT_LT(std::abs(wrapDegrees(e.angle_deg - c.angle)), 10.0) << o.label << " found " << e.angle_deg;
    EXPECT_GT(e.decided_at, 0);
    EXPECT_LE(e.decided_at, e.iteration);
    EXPECT_TRUE(e.shift_peak && e.rotation_peak);
    EXPECT_FALSE(rec.mask().empty()) << "the decided object's shape masks the input";
  }
}

// The whole receptive field (equation 3) and each view's own extent.
INSTANTIATE_TEST_SUITE_P(Recognizer, RecognizerPattern, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "OnExtent" : "WholeField"; });

// A moving object is tracked: the estimate follows it from frame to frame without a reset, lagging
// by less than one and a half grid steps at 2 px per frame and 3 iterations per frame.
TEST(Recognizer, TracksAMovingObjectWithoutReset) {
  const Params p;
  const Memory memory = learnAll(p);
  Recognizer rec(p);
  const Obj& o = kObjects[1];
  cv::Point2d at(90, 120);
  Estimate e = runToDecision(
      rec, computeFeatures(neurodyn_test::syntheticObject({256, 256}, at, 0, o.a, o.b, o.variant), p.features),
      memory);
  ASSERT_TRUE(e.decided);
  const cv::Point2d start = e.position;
  for (int frame = 0; frame < 30; ++frame) {
    at.x += 2.0;  // 2 px per frame
    const FeatureMaps maps =
        computeFeatures(neurodyn_test::syntheticObject({256, 256}, at, 0, o.a, o.b, o.variant), p.features);
    for (int i = 0; i < 3; ++i) e = rec.step(maps, memory, rec.dynamics().dt);
  }
  EXPECT_EQ(e.label, o.label);
  EXPECT_TRUE(e.decided);
  const double step_px = p.histograms.grid_step * p.features.downsample;
  EXPECT_LT(cv::norm(e.position - at), 1.5 * step_px) << "at " << at << " estimate " << e.position;
  EXPECT_GT(e.position.x - start.x, 0.8 * 60.0) << "the estimate followed the object's 60 px";
}

TEST(Recognizer, ResetReturnsToRestAndBadCallsAreErrors) {
  const Params p;
  const Memory memory = learnAll(p);
  Recognizer rec(p);
  const Obj& o = kObjects[0];
  const FeatureMaps maps =
      computeFeatures(neurodyn_test::syntheticObject({256, 256}, {128, 128}, 0, o.a, o.b, o.variant), p.features);
  EXPECT_TRUE(runToDecision(rec, maps, memory).decided);
  rec.reset();
  EXPECT_FALSE(rec.rotationField().hasPeak());
  EXPECT_FALSE(rec.shiftField()->hasPeak());
  EXPECT_EQ(rec.neurons().winner(), -1);
  EXPECT_THROW(rec.step(maps, Memory(p), 0.04), Error);
  EXPECT_THROW(rec.step(maps, memory, 0.0), Error);
  EXPECT_THROW(rec.step(maps, memory, std::nan("")), Error);
}

// Hidden for 30 iterations (an empty view), the decided object is not replaced by another: the
// evidence gate keeps an empty view from driving the neurons at full strength. Back in view, it is
// decided again as itself.
TEST(Recognizer, AHiddenObjectIsNotReplacedByAnother) {
  const Params p;
  const Memory memory = learnAll(p);
  Recognizer rec(p);
  const Obj& o = kObjects[2];
  const FeatureMaps seen =
      computeFeatures(neurodyn_test::syntheticObject({256, 256}, {120, 130}, 0, o.a, o.b, o.variant), p.features);
  const FeatureMaps empty = computeFeatures(cv::Mat(256, 256, CV_8UC3, cv::Scalar::all(0)), p.features);
  ASSERT_TRUE(runToDecision(rec, seen, memory).decided);
  for (int i = 0; i < 30; ++i) {
    const Estimate e = rec.step(empty, memory, p.dynamics.dt);
    if (e.decided) EXPECT_EQ(e.label, o.label) << "hidden iteration " << i;
  }
  const Estimate back = runToDecision(rec, seen, memory);
  ASSERT_TRUE(back.decided);
  EXPECT_EQ(back.label, o.label);
}

// Top-down selection: with two learned objects in one image (one of them turned), looking for either
// one settles the fields on that one, at its turn, wherever the undirected search would have gone; an
// unknown label is an error that changes nothing.
TEST(Recognizer, FindsTheNamedObjectAmongOthers) {
  const Params p;
  const Memory memory = learnAll(p);
  const Obj& a = kObjects[0];
  const Obj& b = kObjects[1];
  const cv::Point2d at_a(90, 128), at_b(230, 128);
  cv::Mat img;
  const double turn_a = 50;
  cv::max(neurodyn_test::syntheticObject({320, 256}, at_a, turn_a, a.a, a.b, a.variant),
          neurodyn_test::syntheticObject({320, 256}, at_b, 0, b.a, b.b, b.variant), img);
  const FeatureMaps maps = computeFeatures(img, p.features);
  const double step_px = p.histograms.grid_step * p.features.downsample;
  Recognizer rec(p);
  struct Case { const Obj* o; cv::Point2d at; double angle; };
  for (const Case& c : {Case{&a, at_a, turn_a}, Case{&b, at_b, 0}, Case{&a, at_a, turn_a}}) {
    rec.setTarget(c.o->label, memory);
    EXPECT_EQ(rec.target(), c.o->label);
    const Estimate e = runToDecision(rec, maps, memory);
    ASSERT_TRUE(e.decided) << "looking for " << c.o->label;
    EXPECT_EQ(e.label, c.o->label);
    EXPECT_LT(cv::norm(e.position - c.at), step_px) << c.o->label << " at " << c.at << " found " << e.position;
    EXPECT_LT(std::abs(wrapDegrees(e.angle_deg - c.angle)), 10.0) << c.o->label << " found " << e.angle_deg;
    for (std::size_t l = 0; l < e.activations.size(); ++l)
      if (memory.views()[l].label != c.o->label) EXPECT_LT(e.activations[l], 0.5) << "view " << l;
  }
  EXPECT_THROW(rec.setTarget("teapot", memory), Error);
  EXPECT_EQ(rec.target(), a.label) << "a refused target leaves the previous one";
  rec.setTarget("", memory);
  EXPECT_EQ(rec.target(), "");
  const Estimate any = runToDecision(rec, maps, memory);
  ASSERT_TRUE(any.decided);
  EXPECT_TRUE(any.label == a.label || any.label == b.label) << any.label;
  // A target whose views are gone is an error of the step, not a silent search for anything.
  rec.setTarget(b.label, memory);
  Memory fewer = memory;
  fewer.forget(b.label);
  EXPECT_THROW(rec.step(maps, fewer, p.dynamics.dt), Error);
}

// One object known, learned at a point off its visual centre (as a click or a projected ground truth
// gives): on the very view it was learned from, the learned point comes back within one grid step and
// unturned. With the shift input of the rotation-blurred prediction (one_object_turn_search off) the
// estimate went to the visual centre, 18 px away.
TEST(Recognizer, OneObjectLearnedOffItsCentreComesBackAtTheLearnedPoint) {
  const Params p;
  ASSERT_TRUE(p.dynamics.one_object_turn_search);
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 140, 180));
  auto fill = [&](cv::Size2f size, cv::Scalar colour) {
    cv::Point2f pts[4];
    cv::RotatedRect({160, 120}, size, 20).points(pts);
    cv::fillConvexPoly(img, std::vector<cv::Point>(pts, pts + 4), colour);
  };
  fill({150, 100}, {20, 200, 230});  // a box seen from above: nearly symmetric by a half turn
  fill({150, 30}, {30, 30, 200});
  cv::putText(img, "CORN", {125, 128}, cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar::all(255), 2);
  const cv::Point2d learned(150, 132);
  Memory memory(p);
  memory.learn(img, "box", learned);
  Recognizer rec(p);
  const Estimate e = runToDecision(rec, computeFeatures(img, p.features), memory);
  ASSERT_TRUE(e.decided);
  EXPECT_LT(cv::norm(e.position - learned), p.histograms.grid_step * p.features.downsample) << e.position;
  EXPECT_LT(std::abs(e.angle_deg), 5.0);
}


// With the size field on, an object shown smaller or larger than it was learned is read out at its
// size (within 10 %), and the learned size at 1.
TEST(Recognizer, SizeFieldReadsTheObjectsSize) {
  Params p;
  p.match.scale_steps = 9;
  const Memory memory = learnAll(p);
  Recognizer rec(p);
  for (const double size : {0.75, 1.0, 1.3}) {
    for (int object = 0; object < 3; ++object) {
      const Obj& o = kObjects[object];
      const cv::Mat img = neurodyn_test::syntheticObject({256, 256}, {130, 124}, 20, o.a, o.b, o.variant, size);
      rec.reset();
      const Estimate e = runToDecision(rec, computeFeatures(img, p.features), memory);
      ASSERT_TRUE(e.decided) << o.label << " at size " << size;
      EXPECT_EQ(e.label, o.label) << "at size " << size;
      EXPECT_NEAR(e.scale / size, 1.0, 0.1) << o.label << " at size " << size << " read as " << e.scale;
    }
  }
}

namespace {

// A square of three colour fields: `left` and `right` halves under a green band. The mirror image
// (left and right swapped) has the same colours in the same amounts, the same edges and the same
// outline, and is no turn of the original (the band stays on top): only where the colours lie tells
// the two apart.
cv::Mat colourFields(cv::Size canvas, cv::Point centre, cv::Scalar left, cv::Scalar right) {
  cv::Mat img(canvas, CV_8UC3, cv::Scalar::all(0));
  const int h = 36;
  cv::rectangle(img, cv::Rect(centre.x - h, centre.y - h, 2 * h, 2 * h / 3), cv::Scalar(40, 200, 40), cv::FILLED);
  cv::rectangle(img, cv::Rect(centre.x - h, centre.y - h / 3, h, 4 * h / 3), left, cv::FILLED);
  cv::rectangle(img, cv::Rect(centre.x, centre.y - h / 3, h, 4 * h / 3), right, cv::FILLED);
  return img;
}

}  // namespace

// The colour layout (View::layout) tells apart two objects that differ only in where their colours
// lie, with several objects known and none looked for.
TEST(Recognizer, TheColourLayoutTellsAMirrorImageApart) {
  Params p;
  p.dynamics.view_search = true;
  p.dynamics.layout_search_gain = 30;
  p.dynamics.layout_pattern_gain = 30;
  const cv::Scalar red(40, 40, 210), blue(210, 60, 40);
  Memory memory(p);
  memory.learn(colourFields({256, 256}, {128, 128}, red, blue), "red-left", {128, 128});
  memory.learn(colourFields({256, 256}, {128, 128}, blue, red), "blue-left", {128, 128});
  for (const View& v : memory.views()) ASSERT_TRUE(v.hasLayout());
  // The halves' colours at the learned centre's left and right cells.
  const View& v = memory.views()[0];
  const int mid = p.histograms.shape_cells / 2;
  EXPECT_GT(v.layout[1](mid + 1, mid - 3), 0.6f) << "red has a high Cr";
  EXPECT_GT(v.layout[2](mid + 1, mid + 3), 0.6f) << "blue has a high Cb";
  const double step_px = p.histograms.grid_step * p.features.downsample;
  Recognizer rec(p);
  struct Case { const char* label; cv::Scalar left, right; cv::Point at; };
  for (const Case& c : {Case{"blue-left", blue, red, {150, 110}}, Case{"red-left", red, blue, {100, 140}}}) {
    const FeatureMaps maps = computeFeatures(colourFields({256, 256}, c.at, c.left, c.right), p.features);
    rec.reset();
    const Estimate e = runToDecision(rec, maps, memory);
    ASSERT_TRUE(e.decided) << c.label;
    EXPECT_EQ(e.label, c.label);
    EXPECT_LT(cv::norm(e.position - cv::Point2d(c.at)), step_px) << c.label << " found at " << e.position;
  }
}

// With the colour layout, a view whose colour the scene is full of (a pale box, a pale table) does not
// win wherever that colour lies: a fit counts by how rare its colour is in the input
// (layout_common_fraction), so the object whose colours are there and nowhere else is named.
TEST(Recognizer, TheColourLayoutDoesNotNameAViewForTheSceneCommonestColour) {
  Params p;
  p.dynamics.view_search = true;
  p.dynamics.layout_search_gain = 30;
  p.dynamics.layout_pattern_gain = 30;
  ASSERT_EQ(p.dynamics.layout_common_fraction, 0.05);  // the default; at 0 the pale box is named (checked)
  const cv::Scalar red(40, 40, 210), blue(210, 60, 40), pale(205, 200, 195);
  Memory memory(p);
  cv::Mat box(256, 256, CV_8UC3, cv::Scalar::all(0));
  cv::rectangle(box, cv::Rect(68, 78, 120, 100), pale, cv::FILLED);
  memory.learn(box, "pale box", {128, 128});
  memory.learn(colourFields({256, 256}, {128, 128}, red, blue), "fields", {128, 128});
  // The scene: the fields on a pale table that covers most of the image, a dark floor along its edges.
  cv::Mat scene(256, 256, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::rectangle(scene, cv::Rect(0, 0, 256, 200), pale, cv::FILLED);
  const cv::Point at(160, 110);
  const cv::Mat fields = colourFields({256, 256}, at, red, blue);
  cv::Mat mask;
  cv::cvtColor(fields, mask, cv::COLOR_BGR2GRAY);
  fields.copyTo(scene, mask > 0);
  Recognizer rec(p);
  const Estimate e = runToDecision(rec, computeFeatures(scene, p.features), memory);
  ASSERT_TRUE(e.decided);
  EXPECT_EQ(e.label, "fields");
  const double step_px = p.histograms.grid_step * p.features.downsample;
  EXPECT_LT(cv::norm(e.position - cv::Point2d(at)), step_px) << "found at " << e.position;
}

// A square of two colour halves of one brightness has the same brightness edges and outline turned
// by half a circle (the rotation input reads Y and the shape, dynamics.gamma_rotation); only where its
// colours lie tells 0 from 180 degrees. With the colour layout in the rotation input the turn is read
// right.
TEST(Recognizer, TheColourLayoutTellsAHalfTurnApart) {
  Params p;
  p.dynamics.view_search = true;
  p.dynamics.layout_search_gain = 30;
  p.dynamics.layout_pattern_gain = 30;
  p.dynamics.layout_rotation_gain = 4;  // at 0 the turn is read as about 0 (checked)
  const cv::Scalar red(40, 30, 190), blue(230, 70, 40), green(40, 200, 40);  // red and blue: Y 79
  auto halves = [](cv::Point c, cv::Scalar left, cv::Scalar right) {
    cv::Mat img(256, 256, CV_8UC3, cv::Scalar::all(0));
    cv::rectangle(img, cv::Rect(c.x - 32, c.y - 32, 32, 64), left, cv::FILLED);
    cv::rectangle(img, cv::Rect(c.x, c.y - 32, 32, 64), right, cv::FILLED);
    return img;
  };
  Memory memory(p);
  memory.learn(halves({128, 128}, red, blue), "halves", {128, 128});
  memory.learn(colourFields({256, 256}, {128, 128}, green, blue), "fields", {128, 128});
  const cv::Point at(140, 120);
  const cv::Mat turned = halves(at, blue, red);  // the square turned by half a circle about its centre
  Recognizer rec(p);
  const Estimate e = runToDecision(rec, computeFeatures(turned, p.features), memory);
  ASSERT_TRUE(e.decided);
  EXPECT_EQ(e.label, "halves");
  EXPECT_LT(std::abs(wrapDegrees(e.angle_deg - 180.0)), 15.0) << "read as " << e.angle_deg;
}

// In the pattern match the hues are weighted by how rare they are around the attended window
// (dynamics.hue_common_fraction): a view does not win for the hue of the table it stands on. Two pale
// boxes, one with a blue label and one with a red one, learned on black; the blue-labelled box on a
// red table. Compared bin by bin alike, the red label explains part of the table's red, and the
// red-labelled box is named.
TEST(Recognizer, AHueTheSurroundIsFullOfDoesNotNameAView) {
  const cv::Scalar pale(200, 205, 210), red(40, 40, 190), blue(200, 80, 40);
  auto labelled = [&](cv::Size canvas, cv::Point c, cv::Scalar label, cv::Scalar table) {
    cv::Mat img(canvas, CV_8UC3, table);
    cv::rectangle(img, cv::Rect(c.x - 40, c.y - 30, 80, 60), pale, cv::FILLED);
    cv::rectangle(img, cv::Rect(c.x - 20, c.y - 12, 40, 24), label, cv::FILLED);
    return img;
  };
  const cv::Point at(150, 140);
  const cv::Mat scene = labelled({320, 320}, at, blue, red);
  for (const double fraction : {0.0, 0.02}) {
    Params p;
    p.dynamics.hue_common_fraction = fraction;
    Memory memory(p);
    memory.learn(labelled({256, 256}, {128, 128}, blue, cv::Scalar::all(0)), "blue label", {128, 128});
    memory.learn(labelled({256, 256}, {128, 128}, red, cv::Scalar::all(0)), "red label", {128, 128});
    Recognizer rec(p);
    const Estimate e = runToDecision(rec, computeFeatures(scene, p.features), memory);
    ASSERT_TRUE(e.decided) << "hue_common_fraction " << fraction;
    if (fraction > 0) {
      EXPECT_EQ(e.label, "blue label");
      EXPECT_LT(cv::norm(e.position - cv::Point2d(at)), p.histograms.grid_step * p.features.downsample);
    } else {
      EXPECT_EQ(e.label, "red label") << "every hue alike: the table's red names the red label";
    }
  }
}
