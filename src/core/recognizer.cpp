#include "neurodyn/core/recognizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/receptive_field.h"
#include "neurodyn/core/refine.h"
#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {

// Mean-free (the average over all entries removed), then scaled so that the strongest evidence is 1:
// the fields' input gains then mean the same whatever the channels' magnitudes.
void meanFreeNormalised(Eigen::VectorXf& v) {
  if (v.size() == 0) return;
  v.array() -= v.mean();
  const float m = v.maxCoeff();
  if (m > 1e-12f) v /= m;
}

Eigen::Map<const Eigen::VectorXf> asVector(const cv::Mat1f& m) {
  CV_Assert(m.isContinuous());
  return Eigen::Map<const Eigen::VectorXf>(m.ptr<float>(), static_cast<Eigen::Index>(m.total()));
}

// The colour layout's evidence for one view at one turn at every grid place x:
//   L(x) = sum_j E_j [tau - min(d_j(x), cap)],  d_j(x) = sum_c (g_c(x + j) - t_cj)^2,
// over the template cells j that lie on the grid, with E the view's layout cells
// (MemoryBank::layout_on), t its layout turned and g the grid's (Y of both times layout_y_weight,
// applied by MemoryBank and at the grid's making). A cell that fits adds up to tau; one that does
// not takes away at most cap - tau, so that the cells an object turned in depth has changed cost it
// a bounded amount.
Eigen::VectorXf layoutEvidence(const std::array<cv::Mat1f, 3>& grid, const cv::Mat1f& rarity, const MemoryBank& m,
                               int col, int cells, float tau, float cap) {
  const int rows = grid[0].rows, cols = grid[0].cols, half = cells / 2;
  Eigen::VectorXf out = Eigen::VectorXf::Zero(static_cast<Eigen::Index>(rows) * cols);
  Eigen::ArrayXf r(cols);
  using Row = Eigen::Map<const Eigen::ArrayXf>;
  for (int i = 0; i < cells * cells; ++i) {
    const float e = m.layout_on(i, col);
    if (!(e > 1e-3f)) continue;
    const int dy = i / cells - half, dx = i % cells - half;
    const float t0 = m.layout[0](i, col), t1 = m.layout[1](i, col), t2 = m.layout[2](i, col);
    const int x0 = std::max(0, -dx), len = std::min(cols, cols - dx) - x0;
    if (len <= 0) continue;
    for (int y = std::max(0, -dy); y < std::min(rows, rows - dy); ++y) {
      const Row g0(grid[0][y + dy] + x0 + dx, len), g1(grid[1][y + dy] + x0 + dx, len), g2(grid[2][y + dy] + x0 + dx, len);
      auto o = out.segment(static_cast<Eigen::Index>(y) * cols + x0, len).array();
      auto rr = r.head(len);
      rr = tau - ((g0 - t0).square() + (g1 - t1).square() + (g2 - t2).square()).min(cap);
      if (rarity.empty()) {
        o += e * rr;
      } else {
        // r q for a fit, r for a miss: r - (1 - q) max(r, 0), without a branch.
        const Row q(rarity[y + dy] + x0 + dx, len);
        o += e * (rr - (1.0f - q) * rr.max(0.0f));
      }
    }
  }
  return out;
}

// Visits the attended window: for every grid place whose weight in `ws` (the shift read-out) is above
// 1e-3 of the largest, every cell of the cells x cells window centred on it that lies on the
// cols x rows grid, as f(weight, window cell (row-major), grid index under it). Returns the summed
// weight of the places visited.
template <class Weights, class F>
float forAttendedWindow(const Weights& ws, int cols, int rows, int cells, F&& f) {
  const float top = ws.maxCoeff();
  const int half = cells / 2;
  float total = 0;
  for (Eigen::Index p = 0; p < ws.size(); ++p) {
    const float w = ws(p);
    if (!(w > 1e-3f * top)) continue;
    total += w;
    const int px = static_cast<int>(p % cols), py = static_cast<int>(p / cols);
    for (int a = 0; a < cells; ++a) {
      const int qy = py + a - half;
      if (qy < 0 || qy >= rows) continue;
      for (int b = 0; b < cells; ++b) {
        const int qx = px + b - half;
        if (qx < 0 || qx >= cols) continue;
        f(w, b + a * cells, qx + qy * cols);
      }
    }
  }
  return total;
}

}  // namespace

Recognizer::Recognizer(const Params& params)
    : params_(params),
      dyn_(params.dynamics),
      rotation_(cv::Size(params.match.rotation_steps, 1), params.dynamics.rotation, true),
      scale_(cv::Size(params.match.scale_steps, 1), params.dynamics.scale, false),
      neurons_(params.dynamics.pattern) {
  validate(params_);
  // The receptive fields' Gaussians (equation 1, cut per axis) at the template cells' centres, one
  // column per extent: the weights of the pattern match on a view's extent.
  const HistogramParams& h = params_.histograms;
  const int cells = h.shape_cells, half = cells / 2;
  window_gauss_.resize(cells * cells, static_cast<Eigen::Index>(h.rf_sigmas.size()));
  for (std::size_t k = 0; k < h.rf_sigmas.size(); ++k) {
    const double s2 = h.rf_sigmas[k] * h.rf_sigmas[k], cut = h.rf_truncate * h.rf_sigmas[k];
    for (int a = 0; a < cells; ++a)
      for (int b = 0; b < cells; ++b) {
        const double dy = (a - half) * h.grid_step, dx = (b - half) * h.grid_step;
        const bool inside = std::abs(dx) <= cut && std::abs(dy) <= cut;
        window_gauss_(b + a * cells, static_cast<Eigen::Index>(k)) =
            inside ? static_cast<float>(std::exp(-0.5 * (dx * dx + dy * dy) / s2) / (2.0 * CV_PI * s2)) : 0.0f;
      }
  }
}

void Recognizer::reset() {
  if (shift_) shift_->reset();
  rotation_.reset();
  scale_.reset();
  scale_est_ = 1.0;
  neurons_.reset();
  iteration_ = 0;
  last_winner_ = -1;
  stable_ = 0;
  decided_ = false;
  decided_at_ = -1;
  mask_.release();
  grid_.reset();
  input_.reset();
  grid_mask_.release();
  grid_source_ = 0;
  refined_ = {};
}

void Recognizer::setTarget(const std::string& label, const Memory& memory) {
  if (!label.empty()) {
    const auto& v = memory.views();
    if (std::none_of(v.begin(), v.end(), [&](const View& x) { return x.label == label; }))
      throw Error("no object '" + label + "' in the memory (" + std::to_string(v.size()) + " views)");
  }
  target_ = label;
  reset();
}

cv::Mat1b Recognizer::backprojectionMask(const View& view, cv::Size map_size) const {
  const Grid grid = Grid::over(map_size, params_.histograms.grid_step);
  const cv::Point2d centre = grid.centre(0, 0) + grid_pos_ * grid.step;
  const cv::Mat1f t = scaleTemplate(rotateTemplate(view.shape, angle_), scale_est_);
  double top;
  cv::minMaxLoc(t, nullptr, &top);
  const int half = t.rows / 2;
  std::vector<cv::Point> points;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c)
      if (top > 0 && t(r, c) > dyn_.backprojection_threshold * top)
        points.emplace_back(cvRound(centre.x + (c - half) * grid.step), cvRound(centre.y + (r - half) * grid.step));
  cv::Mat1b mask(map_size, uchar(0));
  if (points.size() < 3) return mask;
  std::vector<cv::Point> hull;
  cv::convexHull(points, hull);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  const int m = dyn_.backprojection_margin;
  if (m > 0)
    cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * m + 1, 2 * m + 1)));
  return mask;
}

Estimate Recognizer::step(const FeatureMaps& maps, const Memory& memory, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("step: dt must be a positive number of seconds");
  if (memory.empty()) throw Error("step: the memory is empty; learn an object first");
  const std::string diff = memory.layout().difference(MemoryLayout::of(params_));
  if (!diff.empty()) throw Error("step: the memory was made with other parameters: " + diff);
  bank_.update(memory, params_);
  const MemoryBank& m = bank_;
  const int n = m.views, rot = m.rotations;
  // The views that take part: all, or the target's (top-down selection).
  std::vector<char> allowed(n, 1);
  int n_allowed = n;
  if (!target_.empty()) {
    n_allowed = 0;
    for (int l = 0; l < n; ++l) n_allowed += (allowed[l] = memory.views()[l].label == target_);
    if (n_allowed == 0) throw Error("step: the object looked for, '" + target_ + "', is no longer in the memory");
  }
  if (memory_ != &memory || memory_revision_ != memory.revision() || neurons_.size() != n) {
    // Another memory: the neurons index other entries now, and any decision is void.
    neurons_.resize(n);
    memory_ = &memory;
    memory_revision_ = memory.revision();
    target_cache_serial_ = 0;  // the target's correlations are of the other memory
    decided_ = false;
    stable_ = 0;
    last_winner_ = -1;
  }

  // Back-projection: once decided, the winner's shape at the estimated pose (the mask made at the end
  // of the previous step) cuts away what does not belong to it.
  if (!mask_.empty() && mask_.size() != maps.size()) mask_.release();
  // The grid and its input bank are recomputed only when the maps or the mask change: a still image,
  // or several iterations per video frame with a settled pose, reuse them.
  const bool same_maps = grid_ && grid_source_ == maps.id && grid_->map_size == maps.size();
  const bool same_mask = mask_.empty() ? grid_mask_.empty()
                                       : (!grid_mask_.empty() && grid_mask_.size() == mask_.size() &&
                                          cv::countNonZero(grid_mask_ != mask_) == 0);
  if (!same_maps || !same_mask) {
    const FeatureMaps cut = mask_.empty() ? FeatureMaps() : maskedMaps(maps, mask_);
    const FeatureMaps& source = mask_.empty() ? maps : cut;
    grid_ = std::make_unique<GridFeatures>(sampleGrid(source, params_.histograms));
    if (input_) input_->assign(*grid_, params_);  // the last frame's storage
    else input_ = std::make_unique<InputBank>(*grid_, params_);
    for (int c = 0; c < kHistogramChannels; ++c) {
      if (!dyn_.pattern_on_extent) {
        cell_hist_[c].resize(0, 0);
        continue;
      }
      const cv::Mat1f h = cellHistograms(source.channel(c), FeatureMaps::range(c),
                                         featureBins(c, params_.histograms), grid_->grid);
      cell_hist_[c] = Eigen::Map<const RowMatrix>(h.ptr<float>(), h.rows, h.cols);
    }
    if (dyn_.layoutOn() && !source.intensity[0].empty()) {
      layout_grid_ = sampleLayoutGrid(source.intensity, grid_->grid);
      layout_grid_[0] *= static_cast<float>(dyn_.layout_y_weight);
      if (dyn_.layout_common_fraction > 0)
        layout_rarity_ = colourRarity(layout_grid_, std::sqrt(dyn_.layout_tolerance), dyn_.layout_common_fraction,
                                      std::max(1.0, dyn_.layout_y_weight));
      else
        layout_rarity_.release();
    } else {
      for (auto& g : layout_grid_) g.release();
      layout_rarity_.release();
    }
    if (dyn_.hue_common_fraction > 0 && !source.hue.empty()) {
      const cv::Mat1f h = cellHistograms(source.hue, FeatureMaps::range(kHue), params_.histograms.hue_bins, grid_->grid);
      hue_cells_ = Eigen::Map<const RowMatrix>(h.ptr<float>(), h.rows, h.cols);
      hue_total_ = hue_cells_.colwise().sum();
      hue_pixels_ = static_cast<float>(source.hue.total());
    } else {
      hue_cells_.resize(0, 0);
    }
    grid_source_ = maps.id;
    grid_mask_ = mask_.empty() ? cv::Mat1b() : mask_.clone();
    ++grid_serial_;
  }
  const GridFeatures& grid = *grid_;
  const InputBank& in = *input_;
  if (!shift_ || shift_->size() != cv::Size(grid.grid.cols, grid.grid.rows)) {
    shift_ = std::make_unique<TwoLayerField>(cv::Size(grid.grid.cols, grid.grid.rows), dyn_.shift, false);
  }

  // Read-outs of the previous state weight this iteration's superpositions.
  const std::vector<double> wp = neurons_.readout();
  const cv::Mat1f wr_mat = rotation_.readout();
  cv::Mat1f ws_mat = shift_->readout();
  if (dyn_.forward_power != 1.0) {
    cv::pow(ws_mat, dyn_.forward_power, ws_mat);
    const double total = cv::sum(ws_mat)[0];
    if (total > 0) ws_mat /= total;
  }
  const auto wr = asVector(wr_mat);
  const auto ws = asVector(ws_mat);
  // The size read-out superposes the sizes tried (the forward pathway brings the input to the
  // learned size, the backward pathway brings the prediction to the input's size).
  const cv::Mat1f wsc_mat = scale_.readout();
  const auto wsc = asVector(wsc_mat);
  const int sizes = static_cast<int>(m.scales.size());
  auto bySize = [&](const std::vector<RowMatrix>& to, const Eigen::VectorXf& patch) -> Eigen::VectorXf {
    if (sizes <= 1) return patch;
    Eigen::VectorXf out = Eigen::VectorXf::Zero(patch.size());
    for (int k = 0; k < sizes; ++k)
      if (wsc(k) > 1e-4f) out.noalias() += wsc(k) * (to[k] * patch);
    return out;
  };
  Eigen::VectorXf w(n);
  for (int l = 0; l < n; ++l) {
    w(l) = allowed[l] ? static_cast<float>(wp[l]) : 0.0f;
  }
  // When the views taking part are of one object (a target is set, or only one object is known),
  // the backward pathway predicts that object at full strength from the first iteration: its views'
  // weights sum to 1 (the rotation read-out already does), so that with the energy term below,
  // b . h - e |h|^2, the shift input prefers where the input is like the prediction, not where it
  // has the most features.
  bool predict = !target_.empty();
  if (!predict && dyn_.one_object_turn_search) {
    predict = true;
    for (int l = 1; l < n && predict; ++l) predict = memory.views()[l].label == memory.views()[0].label;
  }
  if (predict && w.sum() > 0) w /= w.sum();
  // Every view turned by the rotation read-out, one column per view (cells^2 or bins x views): its
  // template, extent and orientation histograms, each made in one pass over the memory's matrix
  // (weighTurns). The backward pathway's prediction is these
  // weighted by the neurons (the memory weighted by w(l) times the rotation read-out), and the
  // pattern match compares each view with the input. Made on first use.
  RowMatrix turned_template, turned_extent;
  std::array<RowMatrix, 3> turned_orient;
  bool turned_made = false;
  auto turnedViews = [&] {
    if (turned_made) return;
    weighTurns(m.templates, wr, turned_template);
    weighTurns(m.extents, wr, turned_extent);
    for (int c = 0; c < 3; ++c) weighTurns(m.orient[c], wr, turned_orient[c]);
    turned_made = true;
  };
  const float cells2 = static_cast<float>(m.cells2);
  const auto& gs = dyn_.gamma_shift;
  const auto& gr = dyn_.gamma_rotation;
  const auto& gp = params_.match.gamma_pattern;

  // Backward pathway (eq. 2), turned by the rotation estimate, correlated at every shift (eq. 5, 6).
  // One object predicted: while the rotation is not known, its orientation and shape predictions
  // blurred over every turn would match whatever is round and feature-rich, so the search compares
  // the prediction turned by every rotation at every place (below). Once the rotation field holds a
  // peak, the prediction turned by the estimate is sharp and right, and tracking goes on with the
  // paper's blend; the rotation's peak detector hands over from one to the other.
  // Several objects and none looked for: each view's own evidence at every place, before any blend
  // (view_search below); the same hand-over once the rotation field holds a peak.
  const bool per_view = !predict && dyn_.view_search && n_allowed > 1;
  const float turn_known = (predict || per_view) ? static_cast<float>(rotation_.peakOutput()) : 1.0f;
  Eigen::VectorXf s_shift = Eigen::VectorXf::Zero(in.hist[kHue].rows());
  if (turn_known < 0.999f) {
    // The search: at every place the prediction turned by every rotation (an L turned every way looks
    // like a disc), the best turn counting: max_r [b(r) . h - e (|h|^2 + |b(r)|^2)], the terms of
    // -e |h - b(r)|^2 with e = 1/2, plus the turn-invariant hue.
    const float e = static_cast<float>(dyn_.shift_energy);
    Eigen::VectorXf s_turn = per_view ? Eigen::VectorXf::Zero(in.hist[kHue].rows())
                                      : Eigen::VectorXf(static_cast<float>(gs[kHue]) *
                                                        (in.hist[kHue] * (m.hue * w) - e * in.hist_norm2[kHue]));
    // The correlations of the input with each view taking part at every searched turn depend on the
    // grid only: computed once per grid (a new frame or mask), weighted by the neurons every
    // iteration. The search tries every view_search_stride-th turn of the rotation field's cells
    // (the turned templates are smooth, rotation_blur); the rotation field itself resolves them all.
    const int cells = static_cast<int>(s_turn.size());
    const int stride = per_view ? std::max(1, std::min(rot, dyn_.view_search_stride)) : 1;
    const int turns = (rot + stride - 1) / stride;
    auto turned = [&](const RowMatrix& mat, int l) { return mat(Eigen::all, Eigen::seqN(l * rot, turns, stride)); };
    if (target_cache_serial_ != grid_serial_ || target_cache_revision_ != memory_revision_ ||
        target_cache_label_ != target_ || target_cache_stride_ != stride) {
      target_corr_.assign(n, Eigen::MatrixXf());
      layout_best_.assign(n, Eigen::VectorXf());
      target_input_energy_ = Eigen::VectorXf::Zero(cells);
      const bool layout = !layout_grid_[0].empty();  // made only while the layout is on
      const float layout_cap = static_cast<float>(dyn_.layoutMissLimit());
      // Every view taking part against every searched turn: many templates at once, where one matrix
      // product over the windows as rows (made once per grid) costs about what a correlation per
      // template does at 32 templates, and less at more.
      if (gs[kShape] != 0) {
        in.patchMatrix(search_patches_);
        in.patchMatrix(search_patches_sq_, true);
      }
      for (int l = 0; l < n; ++l) {
        if (!allowed[l]) continue;
        Eigen::MatrixXf corr = Eigen::MatrixXf::Zero(cells, turns);
        for (int c = 0; c < 3; ++c)
          if (gs[kY + c] != 0) corr.noalias() += static_cast<float>(gs[kY + c]) * (in.hist[kY + c] * RowMatrix(turned(m.orient[c], l)));
        if (gs[kShape] != 0) {
          // The shape's part of -e |h - m(r)|^2 on the view's own cells only (its extent, turned with
          // it): what lies around the object at a place neither helps nor hurts there. The input's
          // energy on those cells, e sum_i E_i h_i^2, is the view's and the turn's own.
          corr.noalias() += static_cast<float>(gs[kShape] / cells2) *
                            (search_patches_ * RowMatrix(turned(m.templates, l)) -
                             e * (search_patches_sq_ * RowMatrix(turned(m.extents, l))));
        }
        if (layout && m.has_layout[l]) {
          Eigen::MatrixXf lc(cells, turns);
          for (int k = 0; k < turns; ++k)
            lc.col(k) = layoutEvidence(layout_grid_, layout_rarity_, m, l * rot + k * stride, params_.histograms.shape_cells,
                                       static_cast<float>(dyn_.layout_tolerance), layout_cap);
          if (dyn_.layout_search_gain > 0) corr += static_cast<float>(dyn_.layout_search_gain) * lc;
          layout_best_[l] = lc.rowwise().maxCoeff();
        }
        target_corr_[l] = std::move(corr);
      }
      for (int c = 0; c < 3; ++c) target_input_energy_ += static_cast<float>(gs[kY + c]) * in.hist_norm2[kY + c];
      target_cache_serial_ = grid_serial_;
      target_cache_revision_ = memory_revision_;
      target_cache_label_ = target_;
      target_cache_stride_ = stride;
    }
    // sum_c gain_c |b_c(r)|^2 of a prediction b (one row per searched turn).
    auto energyOf = [&](auto&& orient_or_template_of) {
      Eigen::RowVectorXf energy = Eigen::RowVectorXf::Zero(turns);
      for (int c = 0; c < 3; ++c)
        if (gs[kY + c] != 0) energy += static_cast<float>(gs[kY + c]) * orient_or_template_of(m.orient[c]);
      if (gs[kShape] != 0) energy += static_cast<float>(gs[kShape] / cells2) * orient_or_template_of(m.templates);
      return energy;
    };
    if (!per_view) {
      // One object predicted: its views blended by the neurons' weights, then compared.
      Eigen::MatrixXf by_turn = Eigen::MatrixXf::Zero(cells, turns);
      for (int l = 0; l < n; ++l)
        if (w(l) != 0) by_turn += w(l) * target_corr_[l];
      const Eigen::RowVectorXf pred_energy = energyOf([&](const RowMatrix& mat) {
        Eigen::MatrixXf pred = Eigen::MatrixXf::Zero(mat.rows(), turns);  // the target turned by every r
        for (int l = 0; l < n; ++l)
          if (w(l) != 0) pred += w(l) * turned(mat, l);
        return Eigen::RowVectorXf(pred.colwise().squaredNorm());
      });
      by_turn.rowwise() -= e * pred_energy;
      by_turn.colwise() -= e * target_input_energy_;
      s_turn += by_turn.rowwise().maxCoeff();
    } else {
      // Each view's own match at its best turn, -e |h - m_l(r)|^2 (hue included), fused over the
      // views by a soft maximum weighted by the neurons' read-out:
      //   s(x) = T log sum_l w_l exp(d_l(x) / T).
      // A textured background that matches the average of all memories but no single one scores
      // low; as the neurons choose, the winner's own match takes over.
      Eigen::MatrixXf d(cells, n);
      for (int l = 0; l < n; ++l) {
        if (!allowed[l] || w(l) <= 0) {
          d.col(l).setConstant(-std::numeric_limits<float>::infinity());
          continue;
        }
        const Eigen::RowVectorXf energy_l = energyOf([&](const RowMatrix& mat) {
          const Eigen::RowVectorXf norms = mat.middleCols(l * rot, rot).colwise().squaredNorm();
          return Eigen::RowVectorXf(norms(Eigen::seqN(0, turns, stride)));
        });
        d.col(l) = (target_corr_[l].rowwise() - e * energy_l).rowwise().maxCoeff() +
                   static_cast<float>(gs[kHue]) * (in.hist[kHue] * m.hue.col(l)).array().matrix() -
                   Eigen::VectorXf::Constant(cells, static_cast<float>(gs[kHue]) * e * m.hue_norm2(l));
      }
      d.colwise() -= e * (target_input_energy_ + static_cast<float>(gs[kHue]) * in.hist_norm2[kHue]);
      const float T = static_cast<float>(dyn_.view_search_temperature);
      const Eigen::VectorXf best = d.rowwise().maxCoeff();
      Eigen::VectorXf acc = Eigen::VectorXf::Zero(cells);
      for (int l = 0; l < n; ++l)
        if (allowed[l] && w(l) > 0) acc.array() += w(l) * ((d.col(l) - best).array() / T).exp();
      s_turn = best.array() + T * acc.array().max(1e-30f).log();
    }
    s_shift = (1 - turn_known) * s_turn;
  }
  if (turn_known > 0.001f) {
    turnedViews();
    Eigen::VectorXf s_blend = static_cast<float>(gs[kHue]) * (in.hist[kHue] * (m.hue * w));
    for (int c = 0; c < 3; ++c)
      s_blend += static_cast<float>(gs[kY + c]) * (in.hist[kY + c] * (turned_orient[c] * w));
    s_blend += static_cast<float>(gs[kShape] / cells2) * in.correlate(bySize(m.to_size, turned_template * w));
    // The paper's blend. The energy term grows with the pattern match's selectivity: while every
    // memory still has a vote the blend matches nothing exactly and pure correlation finds where the
    // features are; as one memory wins, the estimate sharpens to where that memory sits exactly.
    const float selectivity = n_allowed > 1 ? static_cast<float>(neurons_.switchOutput()) : 1.0f;
    if (dyn_.shift_energy != 0 && selectivity > 0) {
      Eigen::VectorXf energy = static_cast<float>(gs[kHue]) * in.hist_norm2[kHue];
      for (int c = 0; c < 3; ++c) energy += static_cast<float>(gs[kY + c]) * in.hist_norm2[kY + c];
      if (gs[kShape] != 0)
        energy += static_cast<float>(gs[kShape] / cells2) * in.correlate(bySize(m.to_size, turned_extent * w), true);
      s_blend -= static_cast<float>(dyn_.shift_energy) * selectivity * energy;
    }
    s_shift += turn_known * s_blend;
  }
  meanFreeNormalised(s_shift);
  // Evidence gates: inputs normalised to a maximum of 1 would turn an empty view into full-strength
  // noise. Each input is scaled down once the feature mass present falls below evidence_fraction of
  // what a memory holds on average (the squared norm of a Hellinger histogram is its mass): an object
  // in view, even half hidden or masked, passes unchanged; a hidden one leaves the fields to their own
  // self-sustained state.
  const float expected_mass = static_cast<float>(dyn_.evidence_fraction) * m.mean_mass;
  auto gate = [&](float mass) { return expected_mass > 0 ? std::min(1.0f, mass / expected_mass) : 1.0f; };
  s_shift *= gate(in.max_mass);

  // Forward pathway (eq. 3), compared with the memories turned by every rotation (cascade, II-D).
  // The read-out (raised to forward_power) is a narrow peak: the places where its weight is below
  // 1e-9 of its largest, which change the sums by less than float rounding, are left out (most of
  // the grid, and there the weights are subnormal numbers, slow to multiply).
  std::array<Eigen::VectorXf, kHistogramChannels> f;
  for (int c = 0; c < kHistogramChannels; ++c) f[c] = Eigen::VectorXf::Zero(in.hist[c].cols());
  const float forward_floor = 1e-9f * ws.maxCoeff();
  for (Eigen::Index p = 0; p < ws.size(); ++p) {
    const float wp_ = ws(p);
    if (!(wp_ > forward_floor)) continue;
    for (int c = 0; c < kHistogramChannels; ++c) f[c].noalias() += wp_ * in.hist[c].row(p).transpose();
  }
  const Eigen::VectorXf fshape_input = in.weightedWindows(ws, forward_floor);  // at the input's size
  const Eigen::VectorXf fshape = bySize(m.to_learned, fshape_input);  // at the learned size
  // The colour layout of the attended window (the grid's cell colours and rarities about the
  // shift read-out's places, weighted by it), for the rotation input and the pattern match.
  const bool layout_seen = !layout_grid_[0].empty() &&
                           (dyn_.layout_rotation_gain > 0 || dyn_.layout_pattern_gain > 0);
  const float tau = static_cast<float>(dyn_.layout_tolerance);
  const float limit = static_cast<float>(dyn_.layoutMissLimit());
  Eigen::MatrixXf lay_window;
  Eigen::VectorXf lay_inside;
  Eigen::ArrayXf lay_common;  // 1 - the window's rarity per cell
  float lay_total = 0;
  if (layout_seen) {
    lay_window = Eigen::MatrixXf::Zero(m.cells2, 3);
    lay_inside = Eigen::VectorXf::Zero(m.cells2);
    Eigen::VectorXf rare = Eigen::VectorXf::Zero(m.cells2);
    lay_total = forAttendedWindow(ws, grid.grid.cols, grid.grid.rows, params_.histograms.shape_cells,
                                  [&](float wp_, int j, int q) {
                                    lay_inside(j) += wp_;
                                    for (int c = 0; c < 3; ++c) lay_window(j, c) += wp_ * layout_grid_[c](q);
                                    rare(j) += wp_ * (layout_rarity_.empty() ? 1.0f : layout_rarity_(q));
                                  });
    for (int j = 0; j < m.cells2; ++j)
      if (lay_inside(j) > 0) {
        lay_window.row(j) /= lay_inside(j);
        rare(j) /= lay_inside(j);
      }
    if (lay_total > 0) lay_inside /= lay_total;
    lay_common = 1.0f - rare.array();
  }
  // The attended window against layouts t0, t1, t2 on cells `on` (each cells^2 x k, one column per
  // layout compared): per column sum_j on_j inside_j fit_j, fit_j = tau - min(d_j^2, miss limit), a
  // fit weighted by its rarity (as layoutEvidence).
  auto windowFits = [&](const auto& on, const auto& t0, const auto& t1, const auto& t2) -> Eigen::VectorXf {
    Eigen::ArrayXXf fit = (t0.array().colwise() - lay_window.col(0).array()).square() +
                          (t1.array().colwise() - lay_window.col(1).array()).square() +
                          (t2.array().colwise() - lay_window.col(2).array()).square();
    fit = tau - fit.min(limit);
    fit -= fit.max(0.0f).colwise() * lay_common;
    return (on.array() * fit).matrix().transpose() * lay_inside;
  };
  float forward_mass = 0;
  for (int c = 0; c < kHistogramChannels; ++c) forward_mass += f[c].squaredNorm();
  const float evidence = gate(forward_mass);
  Eigen::VectorXf s_rot = Eigen::VectorXf::Zero(rot);
  {
    Eigen::RowVectorXf g = Eigen::RowVectorXf::Zero(n * rot);
    for (int c = 0; c < 3; ++c)
      if (gr[kY + c] != 0) g += static_cast<float>(gr[kY + c]) * (f[kY + c].transpose() * m.orient[c]);
    if (gr[kShape] != 0) g += static_cast<float>(gr[kShape] / cells2) * (fshape.transpose() * m.templates);
    if (dyn_.rotation_energy != 0) {
      // Minus the energy of each turned memory: with 0.5, -|f - m(r)|^2 / 2 up to a constant, so a
      // rotation that keeps more template cells in the square is not preferred for that alone.
      Eigen::RowVectorXf energy = Eigen::RowVectorXf::Zero(n * rot);
      for (int c = 0; c < 3; ++c)
        if (gr[kY + c] != 0) energy += static_cast<float>(gr[kY + c]) * m.orient_norm2[c];
      if (gr[kShape] != 0)
        energy += static_cast<float>(gr[kShape] / cells2) *
                  (m.template_norm2 + fshape.cwiseProduct(fshape).transpose() * m.extents);
      g -= static_cast<float>(dyn_.rotation_energy) * energy;
    }
    for (int l = 0; l < n; ++l) s_rot += w(l) * g.segment(l * rot, rot).transpose();
  }
  meanFreeNormalised(s_rot);
  if (layout_seen && dyn_.layout_rotation_gain > 0 && lay_total > 0) {
    // The colour layout as a further channel of the rotation input: the attended window against each
    // view turned by every rotation, as a fraction of what the view's cells could add, weighted by
    // the neurons. Brightness edges and the outline look alike turned by half a circle on many
    // objects (a can, a box), and the forward pathway's histograms take in what lies around the
    // object; the layout compares the view's own cells and where its colours lie.
    // Blurred over the turn (a periodic Gaussian, layout_rotation_blur_deg): the layout tells which
    // half of the circle; the edges say where in it. Colours shift as an object turns in depth, and
    // a sharp layout input would pull the angle with them. Blurred that wide, the layout is needed
    // only every few turns (no further apart than the blur's sigma, at most view_search_stride):
    // the blur interpolates between them.
    const double sigma = dyn_.layout_rotation_blur_deg / (360.0 / rot);
    const int st = sigma > 0 ? std::clamp(static_cast<int>(sigma), 1, std::max(1, dyn_.view_search_stride)) : 1;
    const int turns = (rot + st - 1) / st;
    // Each view's sampled turns at once, as a fraction of what its cells could add.
    Eigen::VectorXf sampled = Eigen::VectorXf::Zero(turns);
    for (int l = 0; l < n; ++l) {
      if (!(w(l) > 0) || !m.has_layout[l]) continue;
      const auto cols = Eigen::seqN(l * rot, turns, st);
      const Eigen::VectorXf sums = windowFits(m.layout_on(Eigen::all, cols), m.layout[0](Eigen::all, cols),
                                              m.layout[1](Eigen::all, cols), m.layout[2](Eigen::all, cols));
      const Eigen::ArrayXf most = tau * m.layout_on_sum(cols).transpose().array().max(1.0f);
      sampled += w(l) * (sums.array() / most).matrix();
    }
    Eigen::VectorXf s_lay(rot);
    if (sigma > 0) {
      for (int r = 0; r < rot; ++r) {
        double sum = 0, total = 0;
        for (int k = 0; k < turns; ++k) {
          int d = std::abs(r - k * st) % rot;
          d = std::min(d, rot - d);
          const double g = std::exp(-0.5 * d * d / (sigma * sigma));
          sum += g * sampled(k);
          total += g;
        }
        s_lay(r) = static_cast<float>(sum / total);
      }
    } else {
      s_lay = sampled;
    }
    // Mean-free but not scaled to 1: a fraction of the cells that fit is a fraction whatever the
    // view, so a layout that tells the turns apart by little (an object turned in depth, a plain
    // one) adds little.
    s_lay.array() -= s_lay.mean();
    s_rot += static_cast<float>(dyn_.layout_rotation_gain) * s_lay;
    meanFreeNormalised(s_rot);
  }
  // The cascade: the rotation is estimated on what the shift estimate selects, so its input grows
  // as the shift field forms its peak.
  if (dyn_.rotation_after_shift) s_rot *= static_cast<float>(shift_->peakOutput());
  s_rot *= evidence;

  // Size (the cascade: shift, then size, then rotation): the attended input compared with the
  // prediction b (the memories turned by the rotation read-out and weighted by the neurons) brought
  // to every size tried.
  Eigen::VectorXf s_size = Eigen::VectorXf::Zero(std::max(sizes, 1));
  if (sizes > 1) {
    // A matched filter on one fixed region, the attended input's whole window at the input's size:
    // s(k) = f . b_k / |b_k| with b_k the prediction brought to size k. The input's energy is the same
    // for every size, so a size too small leaves the object's outer cells unexplained and a size too
    // large spreads the prediction where the object is not; by Cauchy-Schwarz the true size scores
    // highest. (Comparing each size on its own extent instead favours small sizes: a smaller region
    // holds only the object's self-similar middle.)
    turnedViews();
    const Eigen::VectorXf b = turned_template * w;
    for (int k = 0; k < sizes; ++k) {
      const Eigen::VectorXf bk = m.to_size[k] * b;
      const float bn = bk.norm();
      s_size(k) = bn > 1e-12f ? fshape_input.dot(bk) / bn : 0.0f;
    }
    meanFreeNormalised(s_size);
    if (dyn_.rotation_after_shift) s_size *= static_cast<float>(shift_->peakOutput());
    s_size *= evidence;
  }

  // Pattern match (eq. 4, 12): the forward vectors against each memory turned by the rotation estimate.
  // Views left out by the target get the lowest input and never win.
  Eigen::VectorXf s_pat = Eigen::VectorXf::Constant(n, -1.0f);
  if (n_allowed == 1) {
    // nothing to compare with: a lone memory is matched wherever the fields peak
    for (int l = 0; l < n; ++l)
      if (allowed[l]) s_pat(l) = 1.0f;
  } else {
    // On each view's own extent: the attended window's cells (the shift read-out's superposition of
    // the grid's per-cell histogram pieces, one row per template cell), weighted by the receptive
    // field's Gaussian and by the view's extent turned by the rotation read-out, then summed.
    const bool on_extent = dyn_.pattern_on_extent && cell_hist_[kHue].rows() == in.positions;
    const int tcells = params_.histograms.shape_cells;
    std::array<RowMatrix, kHistogramChannels> window;  // cells^2 x feature bins
    const RowMatrix& gauss = window_gauss_;
    if (on_extent) {
      for (int c = 0; c < kHistogramChannels; ++c) window[c] = RowMatrix::Zero(m.cells2, cell_hist_[c].cols());
      forAttendedWindow(ws, grid.grid.cols, grid.grid.rows, tcells, [&](float wp_, int j, int q) {
        for (int c = 0; c < kHistogramChannels; ++c) window[c].row(j) += wp_ * cell_hist_[c].row(q);
      });
    }
    const float power = static_cast<float>(params_.match.histogram_power);
    // The hue weights: how rare each hue is around the attended window (the grid's pixels outside it),
    // so that the hues the surroundings are full of (a textured table) count less in the comparison
    // and the object's own hues, inside the window, keep their weight (on a plain background all do).
    Eigen::VectorXf hue_rarity;
    if (hue_cells_.rows() == in.positions && f[kHue].size() % hue_cells_.cols() == 0) {
      Eigen::RowVectorXf inside = Eigen::RowVectorXf::Zero(hue_cells_.cols());
      float cells_in = 0;
      const float wsum = forAttendedWindow(ws, grid.grid.cols, grid.grid.rows, tcells, [&](float wp_, int, int q) {
        inside += wp_ * hue_cells_.row(q);
        cells_in += wp_;
      });
      if (wsum > 0) {
        inside /= wsum;
        // A fraction of a surround at least as large as the window: where the window covers most of
        // the picture, the few pixels outside it say little about what the scene is full of.
        const float pixels_in = (cells_in / wsum) * hue_pixels_ / static_cast<float>(in.positions);
        const float pixels_out = std::max(hue_pixels_ - pixels_in, pixels_in);
        const double log_common = std::log(dyn_.hue_common_fraction);
        const Eigen::Index bins = hue_cells_.cols();
        hue_rarity.resize(f[kHue].size());
        for (Eigen::Index b = 0; b < bins; ++b) {
          const double out = std::max(1.0, static_cast<double>(hue_total_(b) - inside(b)));
          const double r = std::clamp(std::log(out / std::max(1.0f, pixels_out)) / log_common, 0.0, 1.0);
          for (Eigen::Index k = 0; k < hue_rarity.size() / bins; ++k) hue_rarity(k * bins + b) = static_cast<float>(r);
        }
      }
    }
    // Channel c's forward vector on the cells weighted by `on` (cells^2): per extent, then ^power.
    auto onCells = [&](int c, const Eigen::VectorXf& on) {
      const int bins = static_cast<int>(window[c].cols());
      Eigen::VectorXf out(bins * gauss.cols());
      for (Eigen::Index k = 0; k < gauss.cols(); ++k)
        out.segment(k * bins, bins) = window[c].transpose() * on.cwiseProduct(gauss.col(k));
      out = out.cwiseMax(0.0f);
      if (power == 0.5f) return Eigen::VectorXf(out.array().sqrt());
      return Eigen::VectorXf(out.array().pow(power));
    };
    // The distance of two vectors relative to the energies compared, |a - b| / sqrt(|a|^2 + |b|^2)
    // (0 alike, 1 orthogonal): on its own extent a small view has less mass and fewer cells to get
    // wrong, and the absolute distance would prefer it for its size alone.
    auto relative = [](const Eigen::VectorXf& a, const Eigen::VectorXf& b) -> float {
      return (a - b).norm() / std::max(1e-6f, std::sqrt(a.squaredNorm() + b.squaredNorm()));
    };
    // sim: the whole field, absolute distances (equation 4); sim_ext: each view's own extent.
    Eigen::MatrixXf sim(n, kChannels), sim_ext(n, kChannels);
    turnedViews();
    for (int l = 0; l < n; ++l) {
      const Eigen::VectorXf er = turned_extent.col(l);  // on the object, turned
      const Eigen::VectorXf tr = turned_template.col(l);
      sim(l, kHue) = hue_rarity.size() == f[kHue].size()
                         ? -(hue_rarity.cwiseProduct(f[kHue] - m.hue.col(l))).norm()
                         : -static_cast<float>((f[kHue] - m.hue.col(l)).norm());
      for (int c = 0; c < 3; ++c) {
        const Eigen::VectorXf mr = turned_orient[c].col(l);
        sim(l, kY + c) = -(f[kY + c] - mr).norm();
      }
      sim(l, kShape) = -(er.cwiseProduct(fshape - tr)).norm() / std::sqrt(cells2);  // per cell, as in the matcher
      if (on_extent) {
        sim_ext(l, kHue) = -relative(onCells(kHue, er), m.hue.col(l));
        for (int c = 0; c < 3; ++c) sim_ext(l, kY + c) = -relative(onCells(kY + c, er), turned_orient[c].col(l));
        sim_ext(l, kShape) = -relative(er.cwiseProduct(fshape), er.cwiseProduct(tr));
      }
    }
    // The colour layout at the attended place: while the turn is searched, each view's search evidence
    // at its best turn there; once the rotation field holds its peak, the attended window's cell
    // colours against the view turned by the rotation read-out (the same sum as layoutEvidence).
    Eigen::VectorXf lay;
    const bool layout_pat = dyn_.layout_pattern_gain > 0 && layout_seen;
    if (layout_pat) {
      lay = Eigen::VectorXf::Zero(n);
      const bool searched = target_cache_serial_ == grid_serial_ && static_cast<int>(layout_best_.size()) == n;
      const float tk = searched ? turn_known : 1.0f;
      for (int l = 0; l < n; ++l) {
        if (!m.has_layout[l]) continue;
        float direct = 0;
        if (tk > 0.001f && lay_total > 0)
          direct = windowFits(Eigen::VectorXf(m.layout_on.middleCols(l * rot, rot) * wr),
                              Eigen::VectorXf(m.layout[0].middleCols(l * rot, rot) * wr),
                              Eigen::VectorXf(m.layout[1].middleCols(l * rot, rot) * wr),
                              Eigen::VectorXf(m.layout[2].middleCols(l * rot, rot) * wr))(0);
        float search = 0;
        if (tk < 0.999f && layout_best_[l].size() > 0 && lay_total > 0) search = ws.dot(layout_best_[l]) / ws.sum();
        // As a fraction of what the view's cells could add at most: among the views at one place, a
        // small view is not preferred for missing on fewer cells (the search sums, so that there the
        // larger object that fits wholly wins its place).
        lay(l) = ((1 - tk) * search + tk * direct) / (tau * std::max(1.0f, m.layout_on_sum(l * rot)));
      }
      // A view without a layout neither gains nor loses: it takes the others' mean.
      float sum = 0;
      int with = 0;
      for (int l = 0; l < n; ++l)
        if (allowed[l] && m.has_layout[l]) sum += lay(l), ++with;
      for (int l = 0; l < n; ++l)
        if (!m.has_layout[l]) lay(l) = with > 0 ? sum / with : 0.0f;
    }
    // Mean-free over the views that take part.
    std::vector<int> take;
    for (int l = 0; l < n; ++l)
      if (allowed[l]) take.push_back(l);
    auto fuse = [&](const Eigen::MatrixXf& by_channel) {
      Eigen::VectorXf out = Eigen::VectorXf::Zero(n_allowed);
      for (int c = 0; c < kChannels; ++c) {
        Eigen::VectorXf col(n_allowed);
        for (int k = 0; k < n_allowed; ++k) col(k) = by_channel(take[k], c);
        out += static_cast<float>(gp[c]) * (col.array() - col.mean()).matrix();
      }
      if (layout_pat) {
        Eigen::VectorXf col(n_allowed);
        for (int k = 0; k < n_allowed; ++k) col(k) = lay(take[k]);
        // Only once the shift field holds its peak is the attended place one place.
        out += static_cast<float>(dyn_.layout_pattern_gain * shift_->peakOutput()) * (col.array() - col.mean()).matrix();
      }
      meanFreeNormalised(out);
      return out;
    };
    Eigen::VectorXf fused = fuse(sim);
    if (on_extent) {
      // The cascade: on the extent once the shift field holds its peak (before it, the attended place
      // is not yet one place, and the whole field's absolute match carries how much is there).
      const float p_on = static_cast<float>(shift_->peakOutput());
      fused = (1.0f - p_on) * fused + p_on * fuse(sim_ext);
      meanFreeNormalised(fused);
    }
    fused *= evidence;
    for (int k = 0; k < n_allowed; ++k) s_pat(take[k]) = fused(k);
  }

  // The dynamics: one Euler step each, from the same previous state.
  const double boost = rotation_.peakOutput();
  shift_input_.create(grid.grid.rows, grid.grid.cols);
  std::copy(s_shift.data(), s_shift.data() + s_shift.size(), shift_input_.ptr<float>());
  if (!shift_bias_.empty() && shift_bias_.size() == shift_input_.size()) shift_input_ += shift_bias_;
  scale_input_.create(1, std::max(sizes, 1));
  std::copy(s_size.data(), s_size.data() + s_size.size(), scale_input_.ptr<float>());
  rotation_input_.create(1, rot);
  std::copy(s_rot.data(), s_rot.data() + rot, rotation_input_.ptr<float>());
  pattern_input_.assign(s_pat.data(), s_pat.data() + n);
  shift_->step(shift_input_, dt);
  rotation_.step(rotation_input_, dt);
  if (sizes > 1) scale_.step(scale_input_, dt);
  neurons_.step(pattern_input_, boost, dt);
  ++iteration_;

  // Read out.
  Estimate e;
  e.iteration = iteration_;
  e.activations = neurons_.readout();
  const int winner = neurons_.winner() >= 0 && allowed[neurons_.winner()] ? neurons_.winner() : -1;
  e.view = winner;
  if (e.view < 0)
    for (int l = 0; l < n; ++l)
      if (allowed[l] && (e.view < 0 || e.activations[l] > e.activations[e.view])) e.view = l;
  e.label = memory.views()[e.view].label;
  e.confidence = e.activations[e.view];
  e.shift_peak = shift_->hasPeak();
  e.rotation_peak = rotation_.hasPeak();
  const bool size_peak = sizes <= 1 || scale_.hasPeak();
  if (sizes > 1) {
    const double log_range = std::log(params_.match.scale_range);
    scale_est_ = std::exp(-log_range + 2.0 * log_range * scale_.peakLocation().x / (sizes - 1));
  }
  e.scale = scale_est_;
  grid_pos_ = shift_->peakLocation();
  angle_ = rotation_.peakLocation().x * 360.0 / rot;
  const cv::Point2d map_pt = grid.grid.centre(0, 0) + grid_pos_ * grid.grid.step;
  e.position = maps.toImage(map_pt);
  e.angle_deg = wrapDegrees(angle_ + memory.views()[e.view].angle_deg);

  if (e.shift_peak && e.rotation_peak && size_peak && winner >= 0) {
    // Stability is the winning object's: views of one object may hand the lead to one another.
    const bool same = last_winner_ >= 0 && memory.views()[last_winner_].label == memory.views()[winner].label;
    stable_ = same ? stable_ + 1 : 1;
    last_winner_ = winner;
    if (!decided_ && stable_ >= dyn_.decision_iterations) {
      decided_ = true;
      decided_at_ = iteration_;
    }
  } else {
    stable_ = 0;
    decided_ = false;
    last_winner_ = winner;
  }
  e.decided = decided_;
  e.decided_at = decided_ ? decided_at_ : -1;
  // Once decided, the position is read out precisely (refine.h); the fields keep their own estimate.
  // The search starts where the last read-out found the winner (the field's peak lags a moving image
  // by up to several cells), else at the field's peak; a read-out that drifts farther than
  // max_offset_cells from the field's peak, or finds no fit, falls back to the field. Several
  // iterations on one frame share one read-out.
  if (!decided_ || !params_.refine.enabled) {
    refined_ = {};
  } else {
    if (maps.id == 0 || refined_.maps != maps.id || refined_.view != winner ||
        std::abs(wrapDegrees(angle_ - refined_.angle)) > dyn_.backprojection_turn_deg) {
      // The winner's template at the estimated turn and size (the size read-out is 1 without the
      // size field).
      const cv::Mat1f t = scaleTemplate(rotateTemplate(memory.views()[winner].shape, angle_), scale_est_);
      const int step = params_.histograms.grid_step;
      const double reach = params_.refine.max_offset_cells * step;
      const bool track = refined_.result.valid && refined_.view == winner;
      Refinement r = refinePosition(maps.shape, t, step, track ? refined_.result.map_px : map_pt, params_.refine);
      if (r.valid && cv::norm(r.map_px - map_pt) > reach) r.valid = false;
      if (!r.valid && track) r = refinePosition(maps.shape, t, step, map_pt, params_.refine);
      // An object that looks alike turned by half a circle: the rotation field may switch to the twin
      // angle, whose template fits at the learned point mirrored through the object's centre. While
      // the template at the angle the read-out has been following fits within twin_margin as well, it
      // is kept, so that the position stays the learned point's.
      double angle = angle_;
      if (track && std::abs(wrapDegrees(angle_ - refined_.angle)) > 90.0) {
        const Refinement kept = refinePosition(maps.shape, scaleTemplate(rotateTemplate(memory.views()[winner].shape, refined_.angle), scale_est_),
                                               step, refined_.result.map_px, params_.refine);
        if (kept.valid && cv::norm(kept.map_px - map_pt) <= reach && (!r.valid || kept.score >= r.score - params_.refine.twin_margin))
          r = kept, angle = refined_.angle;
      }
      refined_.maps = maps.id, refined_.view = winner, refined_.angle = angle, refined_.result = r;
    }
    if (refined_.result.valid) e.position = maps.toImage(refined_.result.map_px);
  }
  if (decided_ && dyn_.backprojection) {
    const bool moved = mask_.empty() || mask_view_ != winner || mask_.size() != maps.size() ||
                       cv::norm(grid_pos_ - mask_pos_) > dyn_.backprojection_move_cells ||
                       std::abs(wrapDegrees(angle_ - mask_angle_)) > dyn_.backprojection_turn_deg;
    if (moved) {
      mask_ = backprojectionMask(memory.views()[winner], maps.size());
      mask_view_ = winner;
      mask_pos_ = grid_pos_;
      mask_angle_ = angle_;
    }
  } else {
    mask_.release();
  }
  return e;
}

}  // namespace neurodyn
