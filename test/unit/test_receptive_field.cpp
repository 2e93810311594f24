#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/bank.h"
#include "neurodyn/core/error.h"
#include "neurodyn/core/receptive_field.h"
#include "neurodyn/core/params.h"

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

namespace {

// Largest difference between the recursive and the exact grid histograms, over every centre and bin.
double worstRecursiveError(const std::vector<cv::Mat1f>& maps, const std::vector<double>& ranges,
                           const std::vector<int>& bins, const Grid& grid, const std::vector<double>& sigmas,
                           double truncate) {
  std::vector<HistogramSource> src;
  for (std::size_t c = 0; c < maps.size(); ++c) src.push_back({&maps[c], ranges[c], bins[c]});
  const std::vector<cv::Mat1f> fast = recursiveGridHistograms(src, grid, sigmas, truncate);
  double worst = 0;
  for (std::size_t c = 0; c < maps.size(); ++c) {
    EXPECT_EQ(fast[c].rows, grid.size());
    EXPECT_EQ(fast[c].cols, bins[c] * static_cast<int>(sigmas.size()));
    for (std::size_t e = 0; e < sigmas.size(); ++e) {
      const cv::Mat1f exact = gridHistograms(maps[c], ranges[c], bins[c], grid, sigmas[e], truncate);
      const cv::Mat1f part = fast[c].colRange(static_cast<int>(e) * bins[c], static_cast<int>(e + 1) * bins[c]);
      worst = std::max(worst, cv::norm(exact, part, cv::NORM_INF));
      double lowest = 0;
      cv::minMaxLoc(part, &lowest);
      EXPECT_GE(lowest, 0.0) << "a histogram bin below zero";
    }
  }
  return worst;
}

}  // namespace

// The recursive Gaussian on the grid's lattice against equation (1): on random maps, on maps with a
// single edge line and a square blob (structure the bilinear sharing could misplace), with the grid
// on and off the pixel lattice (map sides that leave an odd margin) and several extents at once.
// Tolerance: 0.5 % of a whole field's mass (a field full of one bin holds 1); measured 0.06 to 0.15 %.
TEST(RecursiveGridHistograms, WithinHalfAPercentOfEquationOne) {
  struct Case { cv::Size size; int step; std::vector<double> sigmas; };
  const Case cases[] = {{{320, 240}, 4, {24.0}},       {{64, 64}, 4, {10.0, 24.0}},
                        {{101, 77}, 4, {8.0, 16.0}},   {{90, 61}, 3, {12.0}},
                        {{160, 120}, 2, {5.0, 40.0}}};
  unsigned seed = 7;
  for (const auto& c : cases) {
    const Grid grid = Grid::over(c.size, c.step);
    const cv::Mat1f hue = randomMap(c.size, 360, seed++);
    cv::Mat1f edges(c.size, kNoFeature);
    cv::line(edges, {c.size.width / 3, 0}, {c.size.width / 2, c.size.height - 1}, cv::Scalar(40.0f), 2);
    cv::rectangle(edges, {c.size.width / 2, c.size.height / 3}, {c.size.width - 5, c.size.height / 2},
                  cv::Scalar(130.0f), cv::FILLED);
    const double worst = worstRecursiveError({hue, edges}, {360, 180}, {32, 12}, grid, c.sigmas, 3.0);
    EXPECT_LT(worst, 0.005) << "map " << c.size << " step " << c.step;
  }
}

// A uniform map: every centre's field holds the truncated Gaussian's mass in one bin, up to the border,
// where the part outside the map counts as no feature on both paths.
TEST(RecursiveGridHistograms, UniformMapAndBorders) {
  const cv::Mat1f map(96, 128, 100.0f);
  const Grid grid = Grid::over(map.size(), 4);
  const double worst = worstRecursiveError({map}, {360}, {16}, grid, {12.0}, 3.0);
  EXPECT_LT(worst, 0.005);
  const auto h = recursiveGridHistograms({{&map, 360, 16}}, grid, {12.0}, 3.0)[0];
  const int centre = grid.cols / 2 + (grid.rows / 2) * grid.cols;
  // Deriche's fit has a faint negative lobe beyond 3 sigma, so near (within 4 sigma of) the map's
  // borders a field holds up to 0.3 % more than far inside.
  EXPECT_NEAR(h(centre, 4), std::pow(std::erf(3.0 / std::sqrt(2.0)), 2), 4e-3);
  EXPECT_NEAR(h(0, 4), 0.3, 0.03);  // a corner centre (1.5 px inside) sees about a quarter of its field
}

// Fields narrower than two grid steps fall back to equation (1) exactly.
TEST(RecursiveGridHistograms, NarrowFieldsAreExact) {
  const cv::Mat1f map = randomMap({60, 44}, 180, 3);
  const Grid grid = Grid::over(map.size(), 4);
  EXPECT_LT(worstRecursiveError({map}, {180}, {12}, grid, {3.0, 7.5}, 3.0), 1e-5);
}

TEST(RecursiveGridHistograms, RejectsBadInput) {
  const cv::Mat1f a(20, 20, 1.0f), b(21, 20, 1.0f), empty;
  const Grid grid = Grid::over(a.size(), 4);
  EXPECT_THROW(recursiveGridHistograms({}, grid, {10.0}, 3.0), Error);
  EXPECT_THROW(recursiveGridHistograms({{&a, 360, 8}}, grid, {}, 3.0), Error);
  EXPECT_THROW(recursiveGridHistograms({{&a, 360, 8}, {&b, 360, 8}}, grid, {10.0}, 3.0), Error);
  EXPECT_THROW(recursiveGridHistograms({{&empty, 360, 8}}, grid, {10.0}, 3.0), Error);
}

// sampleGrid's two modes on the feature maps of a real frame: every channel within the tolerance.
TEST(RecursiveGridHistograms, SampleGridModesAgree) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 70, 80));
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> c(0, 255), x(0, 319), y(0, 239), r(5, 40);
  for (int i = 0; i < 30; ++i) cv::circle(img, {x(rng), y(rng)}, r(rng), cv::Scalar(c(rng), c(rng), c(rng)), cv::FILLED);
  Params p;
  p.histograms.rf_sigmas = {6.0, 24.0};
  const FeatureMaps maps = computeFeatures(img, p.features);
  p.histograms.recursive_grid = true;
  const GridFeatures fast = sampleGrid(maps, p.histograms);
  p.histograms.recursive_grid = false;
  const GridFeatures exact = sampleGrid(maps, p.histograms);
  for (int ch = 0; ch < kHistogramChannels; ++ch) {
    ASSERT_EQ(fast.hist[ch].size(), exact.hist[ch].size());
    EXPECT_LT(cv::norm(fast.hist[ch], exact.hist[ch], cv::NORM_INF), 0.005) << channelName(ch);
  }
  EXPECT_EQ(cv::norm(fast.shape, exact.shape, cv::NORM_INF), 0.0);
}

namespace {

// A grid of `size` with shape samples in [0, 3), for the input bank's tests.
GridFeatures shapeGrid(cv::Size size, const Params& p, unsigned seed) {
  GridFeatures g;
  g.grid.cols = size.width;
  g.grid.rows = size.height;
  g.grid.x0 = g.grid.y0 = 2.0;
  g.grid.step = 4.0;
  for (int c = 0; c < kHistogramChannels; ++c) g.hist[c] = cv::Mat1f(size.area(), channelBins(c, p.histograms), 0.25f);
  g.shape = cv::Mat1f(size);
  cv::RNG rng(seed);
  rng.fill(g.shape, cv::RNG::UNIFORM, 0.0f, 3.0f);
  g.map_size = cv::Size(size.width * 4, size.height * 4);
  return g;
}

const cv::Size kBankSizes[] = {cv::Size(80, 60), cv::Size(7, 5), cv::Size(16, 16), cv::Size(1, 20)};

}  // namespace

// The input bank's shape windows (every grid cell's cells x cells window of the sampled shape map,
// zero outside the grid, / shape_reference) as matrix rows, and their squares, hold exactly the
// values of that definition, on grids narrower and wider than a window, at every border.
TEST(InputBank, ShapePatchesAreTheirDefinitionExactly) {
  for (const cv::Size size : kBankSizes) {
    Params p;
    const GridFeatures g = shapeGrid(size, p, 7);
    const InputBank in(g, p);
    const int cells = p.histograms.shape_cells, half = cells / 2;
    const float ref = static_cast<float>(p.match.shape_reference);
    RowMatrix patches, squares;
    in.patchMatrix(patches);
    in.patchMatrix(squares, true);
    ASSERT_EQ(patches.rows(), size.area());
    ASSERT_EQ(patches.cols(), cells * cells);
    ASSERT_EQ(squares.rows(), size.area());
    int differ = 0;
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c)
        for (int i = 0; i < cells; ++i)
          for (int j = 0; j < cells; ++j) {
            const int rr = r + i - half, cc = c + j - half;
            const float v = rr >= 0 && rr < size.height && cc >= 0 && cc < size.width ? g.shape(rr, cc) / ref : 0.0f;
            const int row = c + r * size.width, col = j + i * cells;
            differ += patches(row, col) != v;
            differ += squares(row, col) != v * v;
          }
    EXPECT_EQ(differ, 0) << size;
  }
}

// The correlation of a template with the grid is the product of the windows' matrix with it: within
// float rounding of the 225-term sums, 1e-5 of the sum of the terms' magnitudes at each place. The
// templates: dense random, and an extent's kind (ones on a disc, zeros around it, which are left out).
TEST(InputBank, CorrelationIsTheWindowsTimesTheTemplate) {
  const Params p;
  const int cells = p.histograms.shape_cells, half = cells / 2;
  Eigen::VectorXf dense(cells * cells), disc(cells * cells);
  cv::RNG rng(3);
  for (int i = 0; i < cells * cells; ++i) {
    dense(i) = rng.uniform(-1.0f, 2.0f);
    const int dy = i / cells - half, dx = i % cells - half;
    disc(i) = dx * dx + dy * dy <= 25 ? 1.0f : 0.0f;
  }
  for (const cv::Size size : kBankSizes) {
    const InputBank in(shapeGrid(size, p, 11), p);
    for (const bool squares : {false, true}) {
      RowMatrix patches;
      in.patchMatrix(patches, squares);
      for (const Eigen::VectorXf& t : {dense, disc}) {
        const Eigen::VectorXf want = patches * t, got = in.correlate(t, squares);
        const Eigen::VectorXf scale = patches.cwiseAbs() * t.cwiseAbs();
        ASSERT_EQ(got.size(), want.size());
        float worst = 0;
        for (Eigen::Index k = 0; k < want.size(); ++k)
          worst = std::max(worst, std::abs(got(k) - want(k)) / std::max(scale(k), 1e-30f));
        EXPECT_LT(worst, 1e-5f) << size << (squares ? " squares" : "");
      }
    }
  }
}

// The weighted sum of the windows is the windows' matrix transposed times the weights, term by term
// in the order of the places, so bit for bit; the places at or below the floor are left out.
TEST(InputBank, WeightedWindowsAreTheTransposedProductExactly) {
  const Params p;
  for (const cv::Size size : kBankSizes) {
    const InputBank in(shapeGrid(size, p, 5), p);
    RowMatrix patches;
    in.patchMatrix(patches);
    Eigen::VectorXf w(size.area());
    cv::RNG rng(9);
    for (Eigen::Index k = 0; k < w.size(); ++k) w(k) = rng.uniform(0, 4) == 0 ? 0.0f : rng.uniform(0.0f, 1.0f);
    const float floor = 0.3f;
    Eigen::VectorXf want = Eigen::VectorXf::Zero(patches.cols());
    for (Eigen::Index k = 0; k < w.size(); ++k)
      if (w(k) > floor) want.noalias() += w(k) * patches.row(k).transpose();
    EXPECT_TRUE(in.weightedWindows(w, floor) == want) << size;
  }
}

// Each view's turns weighted by the rotation read-out are that view's block of columns times the
// read-out (bit for bit: the same dot products), and the neurons' blend of them is the whole matrix
// times the weights of every column, w(l) times the read-out, within float rounding (1e-5 of the
// terms' magnitudes).
TEST(WeighTurns, AreEachViewsColumnsTimesTheReadout) {
  const int views = 37, rot = 32, rows = 225;
  cv::RNG rng(4);
  RowMatrix mat(rows, views * rot);
  for (Eigen::Index i = 0; i < mat.size(); ++i) mat.data()[i] = rng.uniform(0.0f, 1.0f);
  Eigen::VectorXf wr(rot), w(views);
  for (int r = 0; r < rot; ++r) wr(r) = rng.uniform(0.0f, 1.0f);
  for (int l = 0; l < views; ++l) w(l) = rng.uniform(0.0f, 1.0f);
  RowMatrix out;
  weighTurns(mat, wr, out);
  ASSERT_EQ(out.rows(), rows);
  ASSERT_EQ(out.cols(), views);
  for (int l = 0; l < views; ++l) {
    const Eigen::VectorXf want = mat.middleCols(l * rot, rot) * wr;
    EXPECT_TRUE(Eigen::VectorXf(out.col(l)) == want) << l;
  }
  Eigen::VectorXf omega(views * rot);
  for (int l = 0; l < views; ++l) omega.segment(l * rot, rot) = w(l) * wr;
  const Eigen::VectorXf blend = out * w, want = mat * omega, scale = mat.cwiseAbs() * omega.cwiseAbs();
  EXPECT_LT(((blend - want).cwiseAbs().array() / scale.array()).maxCoeff(), 1e-5f);
}

// A bank assigned a grid of another size and then this one holds what a bank made for this one does.
TEST(InputBank, AssignedAfterAnotherGridEqualsAFreshOne) {
  const Params p;
  auto gridOf = [&](cv::Size size, unsigned seed) {
    GridFeatures g;
    g.grid.cols = size.width;
    g.grid.rows = size.height;
    g.grid.step = 4.0;
    cv::RNG rng(seed);
    for (int c = 0; c < kHistogramChannels; ++c) {
      g.hist[c] = cv::Mat1f(size.area(), channelBins(c, p.histograms));
      rng.fill(g.hist[c], cv::RNG::UNIFORM, 0.0f, 1.0f);
    }
    g.shape = cv::Mat1f(size);
    rng.fill(g.shape, cv::RNG::UNIFORM, 0.0f, 2.0f);
    return g;
  };
  const GridFeatures a = gridOf({80, 60}, 1), b = gridOf({30, 20}, 2);
  InputBank reused(a, p);
  reused.assign(b, p);
  const InputBank fresh(b, p);
  for (int c = 0; c < kHistogramChannels; ++c) {
    EXPECT_TRUE(reused.hist[c] == fresh.hist[c]) << c;
    EXPECT_TRUE(reused.hist_norm2[c] == fresh.hist_norm2[c]) << c;
  }
  ASSERT_EQ(reused.shape.size(), fresh.shape.size());
  EXPECT_EQ(cv::norm(reused.shape, fresh.shape, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(reused.shape_sq, fresh.shape_sq, cv::NORM_INF), 0.0);
  EXPECT_EQ(reused.rows, fresh.rows);
  EXPECT_EQ(reused.cols, fresh.cols);
  EXPECT_EQ(reused.max_mass, fresh.max_mass);
  EXPECT_EQ(reused.positions, fresh.positions);
}

// The per-cell pieces: every feature pixel counted once, in the cell of its nearest grid centre, and
// equation (1) at a grid centre rebuilt from them (the Gaussian at each cell's centre times the
// cell's counts) within a few percent of the field's mass.
TEST(CellHistograms, CountEveryPixelOnceAndSumToEquationOne) {
  const cv::Mat1f map = randomMap({96, 80}, 360, 11);
  const Grid grid = Grid::over(map.size(), 4);
  const int bins = 16;
  const cv::Mat1f cells = cellHistograms(map, 360, bins, grid);
  ASSERT_EQ(cells.rows, grid.size());
  ASSERT_EQ(cells.cols, bins);
  EXPECT_NEAR(cv::sum(cells)[0], cv::countNonZero(map >= 0), 0.5);
  // A map pixel lands in its nearest centre's row.
  cv::Mat1f one(map.size(), kNoFeature);
  one(41, 22) = 100.0f;
  const cv::Mat1f single = cellHistograms(one, 360, bins, grid);
  const int col = static_cast<int>(std::lround((22 - grid.x0) / grid.step));
  const int row = static_cast<int>(std::lround((41 - grid.y0) / grid.step));
  EXPECT_EQ(single(col + row * grid.cols, featureBin(100.0f, 360, bins)), 1.0f);
  EXPECT_EQ(cv::sum(single)[0], 1.0);

  const double sigma = 8, truncate = 3;
  for (const auto& at : {cv::Point(10, 9), cv::Point(5, 12)}) {
    std::vector<double> h(bins, 0.0);
    for (int r = 0; r < grid.rows; ++r)
      for (int c = 0; c < grid.cols; ++c) {
        const double dx = (c - at.x) * grid.step, dy = (r - at.y) * grid.step;
        if (std::abs(dx) > truncate * sigma || std::abs(dy) > truncate * sigma) continue;
        const double g = std::exp(-0.5 * (dx * dx + dy * dy) / (sigma * sigma)) / (2 * CV_PI * sigma * sigma);
        for (int b = 0; b < bins; ++b) h[b] += g * cells(c + r * grid.cols, b);
      }
    const auto ref = receptiveFieldHistogram(map, 360, bins, grid.centre(at.x, at.y), sigma, truncate);
    double mass = 0, err = 0;
    for (int b = 0; b < bins; ++b) mass += ref[b], err += std::abs(h[b] - ref[b]);
    EXPECT_LT(err, 0.05 * mass) << "at " << at;
  }
  EXPECT_THROW(cellHistograms(cv::Mat1f(), 360, bins, grid), Error);
}
