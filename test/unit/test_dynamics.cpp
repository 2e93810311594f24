#include <gtest/gtest.h>
#include <numeric>

#include "neurodyn/core/dynamics.h"
#include "neurodyn/core/error.h"

using namespace neurodyn;

namespace {

constexpr double kDt = 0.01;  // [s], fixed: every run is the same

cv::Mat1f bump(cv::Size size, cv::Point2d at, double amplitude, double sigma = 1.5) {
  cv::Mat1f m(size);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      m(y, x) = static_cast<float>(amplitude * std::exp(-0.5 * ((x - at.x) * (x - at.x) + (y - at.y) * (y - at.y)) / (sigma * sigma)));
  return m;
}

void run(TwoLayerField& f, const cv::Mat1f& input, double seconds) {
  for (double t = 0; t < seconds; t += kDt) f.step(input, kDt);
}

int supraCells(const Field& f) { return cv::countNonZero(f.activation() > 0); }

}  // namespace

TEST(Field, RestsWithoutInputAndFormsOnePeakAtALocalisedInput) {
  TwoLayerField f({16, 16}, TwoLayerFieldParams());
  run(f, cv::Mat1f::zeros(16, 16), 1.0);
  EXPECT_FALSE(f.hasPeak());
  EXPECT_EQ(supraCells(f.layer1()), 0);
  run(f, bump({16, 16}, {11, 4}, 1.0), 2.0);
  ASSERT_TRUE(f.hasPeak());
  const cv::Point2d at = f.peakLocation();
  EXPECT_NEAR(at.x, 11.0, 0.3);
  EXPECT_NEAR(at.y, 4.0, 0.3);
  // One peak: every supra-threshold cell of layer 2 is near the input.
  const cv::Mat1f& u2 = f.layer2().activation();
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      if (u2(y, x) > 0) {
        EXPECT_LE(std::hypot(x - 11, y - 4), 3.0) << x << "," << y;
      }
  // The read-out is a distribution (equation 11).
  EXPECT_NEAR(cv::sum(f.readout())[0], 1.0, 1e-5);
}

TEST(Field, SecondLayerSelectsTheStrongerOfTwoInputs) {
  TwoLayerField f({20, 20}, TwoLayerFieldParams());
  const cv::Mat1f input = bump({20, 20}, {4, 5}, 0.8) + bump({20, 20}, {15, 14}, 1.0);
  run(f, input, 3.0);
  ASSERT_TRUE(f.hasPeak());
  EXPECT_GT(supraCells(f.layer1()), 0);
  const cv::Mat1f& u2 = f.layer2().activation();
  EXPECT_GT(u2(14, 15), 0.0f);
  EXPECT_LT(u2(5, 4), 0.0f);  // the weaker input is suppressed in layer 2
  EXPECT_NEAR(f.peakLocation().x, 15.0, 0.5);
  // Both inputs still show in layer 1, which is input-dominated.
  EXPECT_GT(f.layer1().activation()(5, 4), 0.0f);
}

TEST(Field, PeakPersistsWhenItsInputWeakensBelowDetection) {
  const TwoLayerFieldParams p;
  TwoLayerField fresh({16, 16}, p), formed({16, 16}, p);
  const cv::Mat1f strong = bump({16, 16}, {8, 8}, 1.0), weak = bump({16, 16}, {8, 8}, 0.55);
  run(fresh, weak, 3.0);
  EXPECT_FALSE(fresh.hasPeak()) << "the weak input alone must not form a peak";
  run(formed, strong, 2.0);
  ASSERT_TRUE(formed.hasPeak());
  run(formed, weak, 3.0);
  EXPECT_TRUE(formed.hasPeak()) << "hysteresis: a formed peak holds on to a weaker input";
  run(formed, cv::Mat1f::zeros(16, 16), 3.0);
  EXPECT_FALSE(formed.hasPeak()) << "without any input the peak decays";
}

TEST(Field, PeriodicFieldJoinsTheEnds) {
  // 36 cells of 10 degrees: inputs at 355 and 5 degrees are neighbours and merge into one peak at 0.
  TwoLayerField f({36, 1}, TwoLayerFieldParams(), true);
  cv::Mat1f input(1, 36, 0.0f);
  for (int i = 0; i < 36; ++i) {
    const double d1 = std::remainder((i - 35.5) * 10.0, 360.0) / 10.0;
    input(i) = static_cast<float>(std::exp(-0.5 * d1 * d1 / 1.0));
  }
  run(f, input, 2.0);
  ASSERT_TRUE(f.hasPeak());
  const double at = f.peakLocation().x;  // cells
  const double deg = std::remainder(at * 10.0 - 355.0, 360.0);
  EXPECT_LT(std::abs(deg), 6.0) << at;
  EXPECT_GT(f.layer2().activation()(0), 0.0f);
  EXPECT_GT(f.layer2().activation()(35), 0.0f);
  // The lateral kernel reaches across the seam: excitation at cell 0 spreads to cell 35.
  Field g({36, 1}, FieldParams(), true);
  cv::Mat1f one(1, 36, 0.0f);
  one(0) = 1.0f;
  const cv::Mat1f lat = g.lateral(one);
  EXPECT_NEAR(lat(35), lat(1), 1e-6);
  EXPECT_GT(lat(35), 0.0f);
  EXPECT_THROW(Field({4, 4}, FieldParams(), true), Error);
}

TEST(Neurons, SilentWithoutBoostThenSelectTheStrongest) {
  NeuronAssembly n(NeuronParams(), 4);
  const std::vector<double> input = {0.5, 1.0, 0.8, 0.2};
  for (double t = 0; t < 2.0; t += kDt) n.step(input, 0.0, kDt);
  EXPECT_EQ(n.winner(), -1);
  for (double u : n.layer2()) EXPECT_LT(u, 0.0);
  for (double t = 0; t < 3.0; t += kDt) n.step(input, 1.0, kDt);
  EXPECT_EQ(n.winner(), 1);
  int above = 0;
  for (double u : n.layer2()) above += u > 0.0;
  EXPECT_EQ(above, 1) << "layer 2 is winner-take-all";
  const auto w = n.readout();
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-9);
  EXPECT_GT(w[1], 0.8);
  EXPECT_THROW(n.step({1.0}, 1.0, kDt), Error);
  EXPECT_THROW(n.step(input, 1.0, -kDt), Error);
}

// An edge looks the same turned by 180 degrees, so the rotation field's input has two nearly equal
// bumps half a circle apart, too far for local inhibition to reach, and their balance shifts while the
// other fields settle. With the recogniser's rotation parameters layer 2 keeps the peak it formed (the
// opposite angle stays far weaker), and the read-out does not jump by half a circle.
TEST(Field, RotationFieldKeepsOneOfTwoOppositeAngles) {
  const DynamicsParams d;
  TwoLayerField f({32, 1}, d.rotation, true);
  const auto periodicBump = [](double at, double amplitude) {
    cv::Mat1f m(1, 32);
    for (int x = 0; x < 32; ++x) {
      const double dx = std::remainder(x - at, 32.0);
      m(x) = static_cast<float>(amplitude * std::exp(-0.5 * dx * dx / 2.25));
    }
    return m;
  };
  const cv::Mat1f first = periodicBump(28.4, 1.0) + periodicBump(12.4, 0.8);
  const cv::Mat1f later = periodicBump(28.4, 0.95) + periodicBump(12.4, 1.0);
  for (int i = 0; i < 40; ++i) f.step(first, 0.04);
  ASSERT_TRUE(f.hasPeak());
  ASSERT_NEAR(f.peakLocation().x, 28.4, 0.6);
  for (int i = 0; i < 100; ++i) {
    f.step(later, 0.04);
    ASSERT_NEAR(f.peakLocation().x, 28.4, 0.6) << "iteration " << i;
  }
  const cv::Mat1f& u2 = f.layer2().activation();
  EXPECT_GT(u2(28), 0.0f);
  for (int x = 8; x <= 16; ++x) EXPECT_LT(u2(x), u2(28) - 2.0f) << "a rival peak at cell " << x;
}
