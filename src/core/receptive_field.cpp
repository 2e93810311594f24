#include "neurodyn/core/receptive_field.h"

#include <cmath>

#include <Eigen/Core>

#include "neurodyn/core/error.h"
#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {

double gauss1d(double d, double sigma, double truncate) {
  if (std::abs(d) > truncate * sigma) return 0.0;
  return std::exp(-0.5 * d * d / (sigma * sigma)) / (std::sqrt(2.0 * CV_PI) * sigma);
}

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// K(i, g) = gauss1d(i - centre_g): weights of map coordinate i for each grid centre g.
RowMatrix weights1d(int n, int count, double first, double step, double sigma, double truncate) {
  RowMatrix k = RowMatrix::Zero(n, count);
  for (int i = 0; i < n; ++i)
    for (int g = 0; g < count; ++g)
      k(i, g) = static_cast<float>(gauss1d(i - (first + g * step), sigma, truncate));
  return k;
}

}  // namespace

int featureBin(float value, double range, int bins) {
  if (value < 0.0f) return -1;
  int b = static_cast<int>(std::floor(value * bins / range));
  if (b >= bins) b -= bins;  // a value at the top of a periodic range
  return b;
}

Grid Grid::over(cv::Size map, int step) {
  Grid g;
  g.step = step;
  g.cols = std::max(1, map.width / step);
  g.rows = std::max(1, map.height / step);
  g.x0 = ((map.width - 1) - (g.cols - 1) * step) / 2.0;
  g.y0 = ((map.height - 1) - (g.rows - 1) * step) / 2.0;
  return g;
}

int featureBins(int c, const HistogramParams& p) { return c == kHue ? p.hue_bins : p.orientation_bins; }

int channelBins(int c, const HistogramParams& p) {
  return featureBins(c, p) * static_cast<int>(p.rf_sigmas.size());
}

std::vector<float> receptiveFieldHistograms(const cv::Mat1f& map, int c, cv::Point2d centre,
                                            const HistogramParams& p) {
  std::vector<float> out;
  for (double sigma : p.rf_sigmas) {
    const auto h = receptiveFieldHistogram(map, FeatureMaps::range(c), featureBins(c, p), centre, sigma,
                                           p.rf_truncate);
    out.insert(out.end(), h.begin(), h.end());
  }
  return out;
}

std::vector<float> receptiveFieldHistogram(const cv::Mat1f& map, double range, int bins,
                                           cv::Point2d centre, double sigma, double truncate) {
  std::vector<double> h(bins, 0.0);
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x) {
      const int b = featureBin(map(y, x), range, bins);
      if (b < 0) continue;
      h[b] += gauss1d(x - centre.x, sigma, truncate) * gauss1d(y - centre.y, sigma, truncate);
    }
  return std::vector<float>(h.begin(), h.end());
}

cv::Mat1f gridHistograms(const cv::Mat1f& map, double range, int bins, const Grid& grid,
                         double sigma, double truncate) {
  if (map.empty()) throw Error("gridHistograms: empty feature map");
  const RowMatrix kx = weights1d(map.cols, grid.cols, grid.x0, grid.step, sigma, truncate);
  const RowMatrix ky = weights1d(map.rows, grid.rows, grid.y0, grid.step, sigma, truncate);
  // Support of each x: the grid columns its weight reaches.
  std::vector<int> lo(map.cols), hi(map.cols);
  for (int x = 0; x < map.cols; ++x) {
    lo[x] = grid.cols;
    hi[x] = -1;
    for (int g = 0; g < grid.cols; ++g)
      if (kx(x, g) != 0.0f) {
        lo[x] = std::min(lo[x], g);
        hi[x] = std::max(hi[x], g);
      }
  }
  // a(y, b * cols + g) = sum over x in row y with bin b of kx(x, g)
  RowMatrix a = RowMatrix::Zero(map.rows, bins * grid.cols);
  for (int y = 0; y < map.rows; ++y) {
    const float* f = map[y];
    float* ay = a.row(y).data();
    for (int x = 0; x < map.cols; ++x) {
      const int b = featureBin(f[x], range, bins);
      if (b < 0) continue;
      float* dst = ay + b * grid.cols;
      const float* w = kx.row(x).data();
      for (int g = lo[x]; g <= hi[x]; ++g) dst[g] += w[g];
    }
  }
  // r(gy, b * cols + gx) = sum over y of ky(y, gy) * a(y, b * cols + gx)
  const RowMatrix r = ky.transpose() * a;
  cv::Mat1f out(grid.size(), bins);
  for (int gy = 0; gy < grid.rows; ++gy)
    for (int gx = 0; gx < grid.cols; ++gx) {
      float* row = out[gx + gy * grid.cols];
      for (int b = 0; b < bins; ++b) row[b] = r(gy, b * grid.cols + gx);
    }
  return out;
}

GridFeatures sampleGrid(const FeatureMaps& maps, const HistogramParams& p) {
  GridFeatures gf;
  gf.map_size = maps.size();
  gf.grid = Grid::over(maps.size(), p.grid_step);
  for (int c = 0; c < kHistogramChannels; ++c) {
    std::vector<cv::Mat> extents;
    for (double sigma : p.rf_sigmas)
      extents.push_back(gridHistograms(maps.channel(c), FeatureMaps::range(c), featureBins(c, p),
                                       gf.grid, sigma, p.rf_truncate));
    cv::hconcat(extents, gf.hist[c]);
  }
  gf.shape = sampleShapeGrid(maps.shape, gf.grid);
  return gf;
}

}  // namespace neurodyn
