#include <gtest/gtest.h>

#include <random>

#include "neurodyn/core/receptive_field.h"

using namespace neurodyn;

namespace {

cv::Mat1f randomMap(cv::Size size, double range, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0.0f, static_cast<float>(range));
  std::bernoulli_distribution none(0.3);
  cv::Mat1f m(size);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) m(y, x) = none(rng) ? kNoFeature : value(rng);
  return m;
}

}  // namespace

TEST(FeatureBin, EdgesOfTheRange) {
  EXPECT_EQ(featureBin(kNoFeature, 360, 16), -1);
  EXPECT_EQ(featureBin(0.0f, 360, 16), 0);
  EXPECT_EQ(featureBin(22.49f, 360, 16), 0);
  EXPECT_EQ(featureBin(22.5f, 360, 16), 1);
  EXPECT_EQ(featureBin(359.99f, 360, 16), 15);
  EXPECT_EQ(featureBin(179.999f, 180, 16), 15);
}

TEST(Grid, PaperGridOnA64Map) {
  const Grid g = Grid::over({64, 64}, 4);
  EXPECT_EQ(g.cols, 16);
  EXPECT_EQ(g.rows, 16);
  EXPECT_DOUBLE_EQ(g.centre(0, 0).x, 1.5);
  EXPECT_DOUBLE_EQ(g.centre(15, 15).y, 61.5);  // symmetric about the map's centre 31.5
}

// The fast grid path against a direct evaluation of equation (1), on maps with "no feature" pixels,
// several sigmas, steps, non-square maps and both feature ranges.
TEST(GridHistograms, EqualEquationOneDirectly) {
  struct Case { cv::Size size; double range; int bins; double sigma; int step; };
  const Case cases[] = {{{64, 64}, 360, 16, 10.0, 4}, {{50, 37}, 180, 12, 3.5, 3},
                        {{64, 48}, 180, 16, 6.0, 2}, {{20, 20}, 360, 8, 25.0, 5}};
  unsigned seed = 1;
  for (const auto& c : cases) {
    const cv::Mat1f map = randomMap(c.size, c.range, seed++);
    const Grid grid = Grid::over(c.size, c.step);
    const cv::Mat1f fast = gridHistograms(map, c.range, c.bins, grid, c.sigma, 3.0);
    ASSERT_EQ(fast.rows, grid.size());
    ASSERT_EQ(fast.cols, c.bins);
    double worst = 0;
    for (int r = 0; r < grid.rows; ++r)
      for (int col = 0; col < grid.cols; ++col) {
        const auto direct =
            receptiveFieldHistogram(map, c.range, c.bins, grid.centre(col, r), c.sigma, 3.0);
        for (int b = 0; b < c.bins; ++b)
          worst = std::max(worst, std::abs(double(direct[b]) - fast(col + r * grid.cols, b)));
      }
    EXPECT_LT(worst, 1e-5) << "map " << c.size << " sigma " << c.sigma;
  }
}

TEST(ReceptiveField, UniformMapFillsOneBinWithTheWholeField) {
  const cv::Mat1f map(101, 101, 100.0f);  // every pixel in bin floor(100 * 16 / 360) = 4
  const auto h = receptiveFieldHistogram(map, 360, 16, {50, 50}, 8.0, 4.0);
  for (int b = 0; b < 16; ++b) EXPECT_NEAR(h[b], b == 4 ? 1.0 : 0.0, 1e-3) << b;
}

TEST(ReceptiveField, GaussianWeightingFavoursTheCentre) {
  cv::Mat1f map(64, 64, kNoFeature);
  map(32, 32) = 10.0f;  // bin 0 at the centre
  map(32, 44) = 30.0f;  // bin 1, 12 px away
  const auto h = receptiveFieldHistogram(map, 360, 16, {32, 32}, 6.0, 3.0);
  EXPECT_GT(h[0], h[1] * 5);
  EXPECT_GT(h[1], 0.0f);
}
