// neurodyn core: the matrices both matchers read, derived once from the memory and once per input.
//
// Histograms are compared in the form h^histogram_power (0.5: Hellinger); the shape channel is scaled
// by 1 / shape_reference and compared per cell. Rotation r of R turns a view by r * 360 / R degrees
// counter-clockwise: its orientation histograms cyclically shifted, its shape template turned. A
// column index l * R + r names view l at rotation r.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/receptive_field.h"

namespace neurodyn {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The memory, prepared: rebuilt by update() when the memory's revision changes.
struct MemoryBank {
  int views = 0, rotations = 0, cells2 = 0;
  RowMatrix hue;                         ///< bins x views
  std::array<RowMatrix, 3> orient;       ///< bins x (views * rotations): Y, Cr, Cb, turned
  RowMatrix templates;                   ///< cells^2 x (views * rotations), turned, / shape_reference
  RowMatrix extents;                     ///< cells^2 x (views * rotations): View::extent turned, in [0, 1]
  /// The colour layout (View::layout) turned: Y (times dynamics.layout_y_weight), Cr, Cb, each
  /// cells^2 x (views * rotations), weighted by the extent as it turns (the cells turned in from
  /// outside the object carry no colour); 0 for a
  /// view without a layout (has_layout 0). Empty (and has_layout all 0) while the dynamics' layout
  /// gains are 0: nothing reads them then.
  std::array<RowMatrix, 3> layout;
  /// The cells the layout is compared on, turned like `extents`: the extent's interior (eroded by
  /// its margin and one cell more), whose cells hold the object's colours alone (a cell on the rim
  /// blends them with what lay around the object when it was learned), less the near-black cells
  /// (Y below features.hue_min_value), which carry no colour and fit any dark background.
  RowMatrix layout_on;
  Eigen::RowVectorXf layout_on_sum;  ///< layout_on's column sums: the cells each turned view compares
  std::vector<char> has_layout;
  Eigen::RowVectorXf hue_norm2, template_norm2;  ///< squared column norms
  float mean_mass = 0;  ///< histogram mass of a view (hue and orientation), averaged over the views
  std::array<Eigen::RowVectorXf, 3> orient_norm2;
  /// The sizes tried (match.scale_steps, log-spaced, the learned size in the middle) and, per size s,
  /// the matrices on a template's cells that bring an input patch of an object s times its learned
  /// size to the learned size (to_learned) and a learned template to size s (to_size).
  std::vector<double> scales;
  std::vector<RowMatrix> to_learned, to_size;

  /// Rebuilds when `memory` is another object or has changed; cheap otherwise.
  void update(const Memory& memory, const Params& params);

private:
  const Memory* source_ = nullptr;
  std::uint64_t revision_ = ~std::uint64_t(0);
};

/// One input image's grid, prepared.
///
/// The shape channel is compared through each grid cell's window: the cells x cells shape samples
/// centred on it (row-major, zero where it leaves the grid), divided by shape_reference. Products of
/// those windows with a template are 2-D correlations over the small grid, computed from the grid
/// itself (`correlate`, `weightedWindows`); the windows as rows of one matrix (positions x cells^2,
/// several MB at 640 x 480) are made only where many templates meet them at once (`patchMatrix`).
struct InputBank {
  std::array<RowMatrix, kHistogramChannels> hist;   ///< positions x bins, ^power
  std::array<Eigen::VectorXf, kHistogramChannels> hist_norm2;
  /// The shape samples / shape_reference, and their squares, framed by cells / 2 zeros on every side:
  /// (rows + cells - 1) x (cols + cells - 1); grid cell (r, c)'s window starts at (r, c).
  cv::Mat1f shape, shape_sq;
  float max_mass = 0;  ///< the largest histogram mass (hue and orientation) over the grid cells
  int positions = 0;
  int rows = 0, cols = 0, cells = 0;  ///< the grid's size and the window's side [grid cells]

  InputBank() = default;
  InputBank(const GridFeatures& grid, const Params& params);
  /// Everything recomputed for `grid` in the storage already held: a stream of frames of one size
  /// allocates (and faults in) nothing new.
  void assign(const GridFeatures& grid, const Params& params);

  /// Every window (of the squared samples with `squares`) weighted by template `t` (cells^2,
  /// row-major) and summed: out(p) = sum_i t_i window_p(i), positions long; the 2-D correlation of
  /// the template with the grid.
  Eigen::VectorXf correlate(const Eigen::Ref<const Eigen::VectorXf>& t, bool squares = false) const;
  /// The windows weighted by the places' weights and summed: sum_p w_p window_p (cells^2), over the
  /// places whose weight is above `floor` only (in the order of the places).
  Eigen::VectorXf weightedWindows(const Eigen::Ref<const Eigen::VectorXf>& w, float floor) const;
  /// The windows as the rows of `out` (positions x cells^2; of the squares with `squares`), written
  /// into the storage `out` holds when its size fits.
  void patchMatrix(RowMatrix& out, bool squares = false) const;
};

/// Every view's turns weighted by `weights` (one per rotation, the rotation read-out) and summed:
/// out(i, l) = sum_r mat(i, l * R + r) weights(r), for a matrix of the memory bank's column layout
/// (views * R columns, R = weights.size()); one pass over `mat`, written into `out`'s storage.
void weighTurns(const RowMatrix& mat, const Eigen::Ref<const Eigen::VectorXf>& weights, RowMatrix& out);

/// Distance from squared norms and a dot product: sqrt(|a|^2 + |b|^2 - 2 a.b), never negative.
inline double distanceFrom(double a2, double b2, double dot) {
  const double d = a2 + b2 - 2.0 * dot;
  return d > 0 ? std::sqrt(d) : 0.0;
}

/// Sub-sample offset of a peak from its two neighbours (parabola through three points), in [-0.5, 0.5].
double parabolicOffset(double left, double centre, double right);

}  // namespace neurodyn
