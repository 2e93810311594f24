// neurodyn core: localised receptive-field histograms, paper section II-A, equation (1).
//
//   h_j(xc, yc) = sum over map pixels (x, y) with F_xy in bin j of G_xy(xc, yc, sigma)
//
// G is the product of two 1-D Gaussians exp(-d^2 / 2 sigma^2) / (sqrt(2 pi) sigma), cut at
// rf_truncate * sigma, so that h_j is the fraction of a whole receptive field's weight that falls on
// bin j (a field over a uniform map with every pixel in bin j gives about 1). Pixels with no feature
// (kNoFeature) belong to no bin.
#pragma once
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/features.h"
#include "neurodyn/core/params.h"

namespace neurodyn {

/// Bin of a feature value: floor(value * bins / range), or -1 for kNoFeature.
int featureBin(float value, double range, int bins);

/// The receptive-field grid: rows x cols centres, `step` map px apart, centred on the map.
struct Grid {
  int cols = 0, rows = 0;
  double x0 = 0, y0 = 0;  ///< first centre [map px]
  double step = 1;        ///< distance between centres [map px]
  int size() const { return cols * rows; }
  cv::Point2d centre(int col, int row) const { return {x0 + col * step, y0 + row * step}; }
  static Grid over(cv::Size map_size, int step);
};

/// Equation (1) evaluated directly at one centre [map px]; the reference for the fast path.
std::vector<float> receptiveFieldHistogram(const cv::Mat1f& map, double range, int bins,
                                           cv::Point2d centre, double sigma, double truncate);

/// Equation (1) at every grid centre at once, exactly: a (grid.size() x bins) matrix, row = col + row * cols.
/// Separable: every pixel adds its row of horizontal Gaussian weights to its bin, then one matrix
/// product applies the vertical weights. Cost O(pixels * support + bins * rows * grid), no loop over
/// centre and pixel.
cv::Mat1f gridHistograms(const cv::Mat1f& map, double range, int bins, const Grid& grid,
                         double sigma, double truncate);

/// The pieces equation (1) sums, per grid centre: for every feature bin, the number of map pixels
/// whose nearest grid centre it is (a grid.size() x bins matrix, row = col + row * cols). A receptive
/// field over any set of cells (an object's extent) is a weighted sum of these rows.
cv::Mat1f cellHistograms(const cv::Mat1f& map, double range, int bins, const Grid& grid);

/// One histogram channel of recursiveGridHistograms: its feature map, value range and bins.
struct HistogramSource {
  const cv::Mat1f* map = nullptr;
  double range = 360;
  int bins = 1;
};

/// Equation (1) on the grid for several channels and extents at once, at a cost independent of the
/// fields' size: every map pixel is shared between its four nearest grid centres (bilinear weights),
/// and over these sums a separable recursive Gaussian (Deriche's fourth-order filter, causal plus
/// anti-causal, so that outside the map counts as no feature without padding) runs per feature bin. The sharing widens the field by a tent of one step, taken off the filter's variance; the sum
/// is scaled by the mass the truncated Gaussian of equation (1) keeps. Within 0.5 % of a field's mass
/// of gridHistograms (measured 0.06 to 0.15 %, test_receptive_field.cpp). An extent narrower than
/// two grid steps is computed by gridHistograms. Returns per channel a grid.size() x (bins * extents)
/// matrix, extents side by side. Runs over cv::parallel_for_ (cv::setNumThreads sets the cores).
std::vector<cv::Mat1f> recursiveGridHistograms(const std::vector<HistogramSource>& channels, const Grid& grid,
                                               const std::vector<double>& sigmas, double truncate);

/// What the matchers read of one image: the grid, its four histogram channels, the shape map.
struct GridFeatures {
  Grid grid;
  std::array<cv::Mat1f, kHistogramChannels> hist;  ///< grid.size() x channelBins, extents side by side
  cv::Mat1f shape;                                 ///< grid.rows x grid.cols, sampled shape map
  cv::Size map_size;
};
/// The grid's histograms by recursiveGridHistograms, or by gridHistograms with recursive_grid false.
GridFeatures sampleGrid(const FeatureMaps& maps, const HistogramParams& params);

/// Feature bins of histogram channel c (one extent).
int featureBins(int c, const HistogramParams& params);
/// Length of channel c's vector: featureBins times the number of receptive-field extents.
int channelBins(int c, const HistogramParams& params);
/// Channel c's vector at one centre [map px]: equation (1) for every extent, concatenated.
std::vector<float> receptiveFieldHistograms(const cv::Mat1f& map, int c, cv::Point2d centre,
                                            const HistogramParams& params);

}  // namespace neurodyn
