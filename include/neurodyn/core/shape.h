// neurodyn core: the shape template (paper II-C and II-D), the max-pooled black/white edge magnitude
// sampled on the receptive-field grid, and its rotation.
//
// Rotation is represented as an angle in degrees, counter-clockwise as displayed, over the full
// circle: the shape template is 360-periodic (a mug turned by 180 degrees looks different), while the
// orientation histograms are 180-periodic (see rotateHistogram).
#pragma once
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/receptive_field.h"

namespace neurodyn {

/// Bilinear sample of a map at (x, y) [map px]; 0 outside the map.
float sampleBilinear(const cv::Mat1f& map, double x, double y);

/// The shape map sampled at every grid centre: grid.rows x grid.cols.
cv::Mat1f sampleShapeGrid(const cv::Mat1f& shape_map, const Grid& grid);

/// A cells x cells template of the shape map, centred at `centre` [map px], cells `step` map px apart.
cv::Mat1f shapeTemplate(const cv::Mat1f& shape_map, cv::Point2d centre, double step, int cells);

/// The colour layout: the mean Y, Cr and Cb [0, 1] of each grid cell (a step x step box of map pixels)
/// that a shape template's cells lie on, cells x cells each, centred at `centre` [map px]. Where the
/// shape template says how the edges lie, the layout says which colours lie where: a small receptive
/// field per cell. A mono input's Cr and Cb are 0.5 (grey).
std::array<cv::Mat1f, 3> colourLayout(const std::array<cv::Mat1f, 3>& intensity, cv::Point2d centre, double step,
                                      int cells);
/// The same cell means at every grid centre: three grid.rows x grid.cols maps.
std::array<cv::Mat1f, 3> sampleLayoutGrid(const std::array<cv::Mat1f, 3>& intensity, const Grid& grid);
/// How rare each grid cell's colour is in the grid itself, in [0, 1]: with b the fraction of the grid's
/// cells whose colour (three layout planes, as sampleLayoutGrid gives them) lies within `radius` of
/// this cell's, log(b) / log(common) clamped to [0, 1]; a colour held by at most `common` of the cells
/// is 1, one held by all of them 0. `common` in (0, 1); `span` the planes' largest value (Y may be
/// weighted above 1). The neighbour count is read from a 3-D histogram of radius / 2 wide bins summed
/// over 3 x 3 x 3 of them: linear in the cells.
cv::Mat1f colourRarity(const std::array<cv::Mat1f, 3>& layout_grid, double radius, double common, double span = 1.0);

/// The template of the same object turned by angle_deg (counter-clockwise as displayed). With
/// blur_cells > 0 each cell is resampled with a Gaussian of that sigma instead of bilinearly: bilinear
/// interpolation leaves right angles sharp and blurs the others, so that a comparison with the input
/// would prefer some angles for that alone; the Gaussian smooths every angle alike.
cv::Mat1f rotateTemplate(const cv::Mat1f& templ, double angle_deg, double blur_cells = 0.0);

/// rotateTemplate's Gaussian resampling for one size, angle and blur, computed once: a sparse map
/// from input to output cells, applied to any number of templates.
class TemplateRotation {
public:
  TemplateRotation(cv::Size size, double angle_deg, double blur_cells);
  cv::Mat1f apply(const cv::Mat1f& templ) const;

private:
  cv::Size size_;
  std::vector<int> start_, index_;  // output cell c uses entries start_[c] .. start_[c + 1]
  std::vector<float> weights_;
};

/// The template of the same object `factor` times as large about its centre (bilinear; cells that
/// come from outside the template are 0).
cv::Mat1f scaleTemplate(const cv::Mat1f& templ, double factor);
/// scaleTemplate as a matrix on the template's cells in row-major order (cells^2 x cells^2): out = M in.
cv::Mat1f scaleMatrix(int cells, double factor);
/// Which cells of a shape template lie on the object: the convex hull of the cells above
/// `threshold` times the template's maximum, grown by `margin_cells` cells, as weights in {0, 1}.
/// All ones when the template holds fewer than three such cells (nothing to outline).
cv::Mat1f objectExtent(const cv::Mat1f& templ, double threshold, int margin_cells);
/// Cosine similarity of two same-sized maps (0 where either is all zero).
double cosineSimilarity(const cv::Mat1f& a, const cv::Mat1f& b);

/// Orientation histogram of the same pattern turned by angle_deg: a cyclic shift by
/// angle / (180 / bins) bins, linearly interpolated between bins.
std::vector<float> rotateHistogram(const std::vector<float>& h, double angle_deg, double range_deg);
/// The same for a vector of `blocks` histograms side by side (one per receptive-field extent).
std::vector<float> rotateHistogramBlocks(const std::vector<float>& h, double angle_deg, double range_deg,
                                         int blocks);

}  // namespace neurodyn
