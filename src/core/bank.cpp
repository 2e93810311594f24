#include "neurodyn/core/bank.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {

// The cells of a view's layout that hold its object's colours alone: the extent eroded by its margin
// and one cell more (a cell on the rim blends the object with what lay around it), or by as many
// cells fewer as leave at least four (the extent itself if none does); all cells without an extent.
cv::Mat1f layoutCells(const cv::Mat1f& extent, int cells, int margin) {
  if (extent.empty()) return cv::Mat1f(cells, cells, 1.0f);
  cv::Mat1f on;
  for (int k = margin + 1; k >= 0; --k) {
    if (k == 0) return extent.clone();
    cv::erode(extent, on, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)), cv::Point(-1, -1), k,
              cv::BORDER_CONSTANT, cv::Scalar(0));
    if (cv::countNonZero(on > 0.5f) >= 4) return on;
  }
  return on;
}

}  // namespace

double parabolicOffset(double left, double centre, double right) {
  const double denom = left - 2.0 * centre + right;
  if (!(denom < 0.0)) return 0.0;
  return std::clamp(0.5 * (left - right) / denom, -0.5, 0.5);
}

void MemoryBank::update(const Memory& memory, const Params& params) {
  if (source_ == &memory && revision_ == memory.revision()) return;
  const auto& list = memory.views();
  const int n = static_cast<int>(list.size());
  const int rot = params.match.rotation_steps;
  const int hb = channelBins(kHue, params.histograms), ob = channelBins(kY, params.histograms);
  const int cells = params.histograms.shape_cells;
  const int rf_extents = static_cast<int>(params.histograms.rf_sigmas.size());
  const float power = static_cast<float>(params.match.histogram_power);
  hue.resize(hb, n);
  for (auto& o : orient) o.resize(ob, n * rot);
  templates.resize(cells * cells, n * rot);
  extents.resize(cells * cells, n * rot);
  // The layout only when a comparison reads it: at 1000 views its four matrices are 115 MB.
  const bool with_layout = params.dynamics.layoutOn();
  const float y_weight = static_cast<float>(params.dynamics.layout_y_weight);
  for (auto& y : layout) y.setZero(with_layout ? cells * cells : 0, with_layout ? n * rot : 0);
  layout_on.setZero(with_layout ? cells * cells : 0, with_layout ? n * rot : 0);
  has_layout.assign(n, 0);
  // Gaussian resampling weights per rotation, computed once for all views.
  std::vector<TemplateRotation> turns;
  if (params.match.rotation_blur > 0)
    for (int r = 0; r < rot; ++r)
      turns.emplace_back(cv::Size(cells, cells), r * 360.0 / rot, params.match.rotation_blur);
  for (int l = 0; l < n; ++l) {
    const View& v = list[l];
    for (int j = 0; j < hb; ++j) hue(j, l) = std::pow(v.hist[kHue][j], power);
    for (int r = 0; r < rot; ++r) {
      const double angle = r * 360.0 / rot;
      const int col = l * rot + r;
      for (int c = 0; c < 3; ++c) {
        const std::vector<float> h = rotateHistogramBlocks(v.hist[kY + c], angle, kOrientationRange, rf_extents);
        for (int j = 0; j < ob; ++j) orient[c](j, col) = std::pow(h[j], power);
      }
      const cv::Mat1f t = (turns.empty() ? rotateTemplate(v.shape, angle) : turns[r].apply(v.shape)) /
                          params.match.shape_reference;
      for (int i = 0; i < cells * cells; ++i) templates(i, col) = t(i / cells, i % cells);
      if (v.extent.empty()) {
        extents.col(col).setOnes();
      } else {
        const cv::Mat1f e = turns.empty() ? rotateTemplate(v.extent, angle) : turns[r].apply(v.extent);
        for (int i = 0; i < cells * cells; ++i) extents(i, col) = std::clamp(e(i / cells, i % cells), 0.0f, 1.0f);
      }
      if (with_layout && v.hasLayout()) {
        // Normalised: the layout weighted by the extent, turned, divided by the turned extent, so that
        // the cells at the object's rim keep the object's colour rather than a blend with what lay
        // outside the template.
        // Near-black cells carry no colour (the hue map's "no hue" rule) and match any dark background.
        cv::Mat1f on = layoutCells(v.extent, cells, params.histograms.extent_margin_cells);
        on.setTo(0.0f, v.layout[0] < params.features.hue_min_value);
        auto turn = [&](const cv::Mat1f& a) { return turns.empty() ? rotateTemplate(a, angle) : turns[r].apply(a); };
        const cv::Mat1f weight = turn(on);
        for (int i = 0; i < cells * cells; ++i) layout_on(i, col) = std::clamp(weight(i / cells, i % cells), 0.0f, 1.0f);
        for (int c = 0; c < 3; ++c) {
          const cv::Mat1f t = turn(v.layout[c].mul(on));
          for (int i = 0; i < cells * cells; ++i) {
            const float w = weight(i / cells, i % cells);
            layout[c](i, col) = w > 1e-3f ? std::clamp(t(i / cells, i % cells) / w, 0.0f, 1.0f) : 0.0f;
            if (c == 0) layout[c](i, col) *= y_weight;
          }
        }
      }
    }
    has_layout[l] = with_layout && v.hasLayout() ? 1 : 0;
  }
  layout_on_sum = layout_on.colwise().sum();
  hue_norm2 = hue.colwise().squaredNorm();
  for (int c = 0; c < 3; ++c) orient_norm2[c] = orient[c].colwise().squaredNorm();
  template_norm2 = templates.colwise().squaredNorm();
  // With histogram_power 0.5 a histogram's squared norm is its mass; turning does not change it, so
  // the unturned columns (r = 0) stand for each view.
  double mass = 0;
  for (int l = 0; l < n; ++l) {
    mass += hue_norm2(l);
    for (int c = 0; c < 3; ++c) mass += orient_norm2[c](l * rot);
  }
  mean_mass = n > 0 ? static_cast<float>(mass / n) : 0.0f;
  const int sizes = params.match.scale_steps;
  scales.assign(sizes, 1.0);
  to_learned.assign(sizes, RowMatrix());
  to_size.assign(sizes, RowMatrix());
  const double log_range = std::log(params.match.scale_range);
  for (int k = 0; k < sizes; ++k) {
    scales[k] = sizes > 1 ? std::exp(-log_range + 2.0 * log_range * k / (sizes - 1)) : 1.0;
    auto toEigen = [](const cv::Mat1f& a) {
      return RowMatrix(Eigen::Map<const RowMatrix>(a.ptr<float>(), a.rows, a.cols));
    };
    to_learned[k] = toEigen(scaleMatrix(cells, 1.0 / scales[k]));
    to_size[k] = toEigen(scaleMatrix(cells, scales[k]));
  }
  views = n;
  rotations = rot;
  cells2 = cells * cells;
  source_ = &memory;
  revision_ = memory.revision();
}

void weighTurns(const RowMatrix& mat, const Eigen::Ref<const Eigen::VectorXf>& weights, RowMatrix& out) {
  const Eigen::Index rot = weights.size(), views = rot > 0 ? mat.cols() / rot : 0;
  CV_Assert(views * rot == mat.cols());
  out.resize(mat.rows(), views);
  // A row of `mat` holds the views' turns side by side: as a views x R matrix, times the weights.
  for (Eigen::Index i = 0; i < mat.rows(); ++i)
    out.row(i).noalias() = (Eigen::Map<const RowMatrix>(mat.row(i).data(), views, rot) * weights).transpose();
}

InputBank::InputBank(const GridFeatures& g, const Params& params) { assign(g, params); }

void InputBank::assign(const GridFeatures& g, const Params& params) {
  const float power = static_cast<float>(params.match.histogram_power);
  for (int c = 0; c < kHistogramChannels; ++c) {
    CV_Assert(g.hist[c].isContinuous());
    const auto raw = Eigen::Map<const RowMatrix>(g.hist[c].ptr<float>(), g.hist[c].rows, g.hist[c].cols).array();
    // The Hellinger form (0.5, the default) by the vectorised square root rather than pow per bin.
    if (power == 0.5f)
      hist[c] = raw.sqrt().matrix();
    else
      hist[c] = raw.pow(power).matrix();
    hist_norm2[c] = hist[c].rowwise().squaredNorm();
  }
  // Computed once per grid, not per iteration: the recogniser's evidence gate reads it every step.
  Eigen::VectorXf mass = Eigen::VectorXf::Zero(g.grid.size());
  for (int c = 0; c < kHistogramChannels; ++c) mass += hist_norm2[c];
  max_mass = mass.size() > 0 ? mass.maxCoeff() : 0.0f;
  cells = params.histograms.shape_cells;
  rows = g.shape.rows;
  cols = g.shape.cols;
  positions = g.grid.size();
  CV_Assert(positions == rows * cols && cells % 2 == 1);
  // The samples scaled and squared once, inside a frame of zeros as wide as half a window.
  const int half = cells / 2;
  const float reference = static_cast<float>(params.match.shape_reference);
  shape.create(rows + 2 * half, cols + 2 * half);
  shape_sq.create(shape.size());
  shape.setTo(0.0f);
  shape_sq.setTo(0.0f);
  for (int r = 0; r < rows; ++r) {
    const float* in = g.shape[r];
    float* v = shape[r + half] + half;
    float* v2 = shape_sq[r + half] + half;
    for (int c = 0; c < cols; ++c) {
      v[c] = in[c] / reference;
      v2[c] = v[c] * v[c];
    }
  }
}

Eigen::VectorXf InputBank::correlate(const Eigen::Ref<const Eigen::VectorXf>& t, bool squares) const {
  CV_Assert(t.size() == cells * cells);
  Eigen::VectorXf out = Eigen::VectorXf::Zero(positions);
  if (positions == 0) return out;
  const cv::Mat1f& s = squares ? shape_sq : shape;
  // Output row by output row (it stays in the first-level cache): each window row a adds its cells'
  // weights times the framed grid row r + a shifted by b. Four window cells per pass over the output
  // row (one load and store of it for four products); a group of cells whose weights are all 0 (a
  // template's or an extent's outside) is left out.
  using Row = Eigen::Map<const Eigen::VectorXf>;
  std::vector<int> groups;  // window cell index of each group's first cell, groups of 4 within a row
  for (int a = 0; a < cells; ++a)
    for (int b = 0; b < cells; b += 4) {
      const int i = a * cells + b, len = std::min(4, cells - b);
      bool any = false;
      for (int k = 0; k < len; ++k) any = any || t(i + k) != 0.0f;
      if (any) groups.push_back(i);
    }
  const float* tw = t.data();
  for (int r = 0; r < rows; ++r) {
    Eigen::Map<Eigen::VectorXf> o(out.data() + static_cast<Eigen::Index>(r) * cols, cols);
    for (const int i : groups) {
      const int a = i / cells, b = i % cells, len = std::min(4, cells - b);
      const float* g = s[r + a] + b;
      const float* w = tw + i;
      switch (len) {
        case 4:
          o += w[0] * Row(g, cols) + w[1] * Row(g + 1, cols) + w[2] * Row(g + 2, cols) + w[3] * Row(g + 3, cols);
          break;
        case 3:
          o += w[0] * Row(g, cols) + w[1] * Row(g + 1, cols) + w[2] * Row(g + 2, cols);
          break;
        case 2:
          o += w[0] * Row(g, cols) + w[1] * Row(g + 1, cols);
          break;
        default:
          o += w[0] * Row(g, cols);
          break;
      }
    }
  }
  return out;
}

Eigen::VectorXf InputBank::weightedWindows(const Eigen::Ref<const Eigen::VectorXf>& w, float floor) const {
  CV_Assert(w.size() == positions);
  Eigen::VectorXf out = Eigen::VectorXf::Zero(static_cast<Eigen::Index>(cells) * cells);
  for (Eigen::Index p = 0; p < w.size(); ++p) {
    const float wp = w(p);
    if (!(wp > floor)) continue;
    const int r = static_cast<int>(p / cols), c = static_cast<int>(p % cols);
    for (int a = 0; a < cells; ++a)
      out.segment(static_cast<Eigen::Index>(a) * cells, cells) += wp * Eigen::Map<const Eigen::VectorXf>(shape[r + a] + c, cells);
  }
  return out;
}

void InputBank::patchMatrix(RowMatrix& out, bool squares) const {
  const cv::Mat1f& s = squares ? shape_sq : shape;
  out.resize(positions, static_cast<Eigen::Index>(cells) * cells);
  // Every window row a copy of one framed grid row's segment, each element written once; grid rows in
  // parallel when OpenCV has several threads (cv::setNumThreads).
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r)
      for (int c = 0; c < cols; ++c) {
        float* p = out.row(c + r * cols).data();
        for (int a = 0; a < cells; ++a, p += cells) std::copy(s[r + a] + c, s[r + a] + c + cells, p);
      }
  });
}

}  // namespace neurodyn
