#include "neurodyn/core/feedforward.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "neurodyn/core/error.h"
#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const Matrix>;

ConstMap asEigen(const cv::Mat1f& m) {
  CV_Assert(m.isContinuous());
  return ConstMap(m.ptr<float>(), m.rows, m.cols);
}

// Negative Euclidean distance, equation (4), between every row of h (P x B) and every column of m.
Matrix negativeDistances(const ConstMap& h, const Matrix& m) {
  Matrix d = h * m;
  const Eigen::VectorXf hn = h.rowwise().squaredNorm();
  const Eigen::RowVectorXf mn = m.colwise().squaredNorm();
  for (int p = 0; p < d.rows(); ++p)
    for (int n = 0; n < d.cols(); ++n)
      d(p, n) = -std::sqrt(std::max(0.0f, hn(p) + mn(n) - 2.0f * d(p, n)));
  return d;
}

// Rows: grid cells; columns: the cells x cells window around each, zero outside the grid.
Matrix shapePatches(const cv::Mat1f& grid_shape, int cells) {
  const int half = cells / 2;
  Matrix patches = Matrix::Zero(grid_shape.rows * grid_shape.cols, cells * cells);
  for (int r = 0; r < grid_shape.rows; ++r)
    for (int c = 0; c < grid_shape.cols; ++c) {
      float* row = patches.row(c + r * grid_shape.cols).data();
      for (int i = 0; i < cells; ++i) {
        const int rr = r + i - half;
        if (rr < 0 || rr >= grid_shape.rows) continue;
        for (int j = 0; j < cells; ++j) {
          const int cc = c + j - half;
          if (cc >= 0 && cc < grid_shape.cols) row[j + i * cells] = grid_shape(rr, cc);
        }
      }
    }
  return patches;
}

// Sub-sample offset of a peak from its two neighbours (parabola through three points), in [-0.5, 0.5].
double parabolicOffset(double left, double centre, double right) {
  const double denom = left - 2.0 * centre + right;
  if (!(denom < 0.0)) return 0.0;
  return std::clamp(0.5 * (left - right) / denom, -0.5, 0.5);
}

void subtractBlockMeans(Matrix& m, int views, int rotations) {
  for (int l = 0; l < views; ++l) {
    auto block = m.middleCols(l * rotations, rotations);
    block.array() -= block.mean();
  }
}

}  // namespace

double wrapDegrees(double a) {
  a = std::fmod(a, 360.0);
  if (a <= -180.0) a += 360.0;
  if (a > 180.0) a -= 360.0;
  return a;
}

FeedForwardMatcher::FeedForwardMatcher(const Params& params) : params_(params) { validate(params_); }

void FeedForwardMatcher::prepare(const Memory& memory) {
  if (prepared_for_ == &memory && prepared_revision_ == memory.revision()) return;
  const auto& views = memory.views();
  const int n = static_cast<int>(views.size());
  const int rot = params_.match.rotation_steps;
  const int hb = params_.histograms.hue_bins, ob = params_.histograms.orientation_bins;
  const int cells = params_.histograms.shape_cells;
  hue_.resize(hb, n);
  for (auto& o : orient_) o.resize(ob, n * rot);
  templates_.resize(cells * cells, n * rot);
  for (int l = 0; l < n; ++l) {
    const View& v = views[l];
    for (int j = 0; j < hb; ++j) hue_(j, l) = v.hist[kHue][j];
    for (int r = 0; r < rot; ++r) {
      const double angle = r * 360.0 / rot;
      const int col = l * rot + r;
      for (int c = 0; c < 3; ++c) {
        const std::vector<float> h = rotateHistogram(v.hist[kY + c], angle, kOrientationRange);
        for (int j = 0; j < ob; ++j) orient_[c](j, col) = h[j];
      }
      cv::Mat1f t = rotateTemplate(v.shape, angle);
      const double norm = cv::norm(t);
      if (norm > 1e-12) t /= norm;
      for (int i = 0; i < cells * cells; ++i) templates_(i, col) = t(i / cells, i % cells);
    }
  }
  views_ = n;
  prepared_for_ = &memory;
  prepared_revision_ = memory.revision();
}

MatchResult FeedForwardMatcher::match(const FeatureMaps& maps, const Memory& memory) {
  return match(sampleGrid(maps, params_.histograms), maps, memory);
}

MatchResult FeedForwardMatcher::match(const GridFeatures& g, const FeatureMaps& maps,
                                      const Memory& memory) {
  if (memory.empty()) throw Error("match: the memory is empty; learn an object first");
  const std::string diff = memory.layout().difference(MemoryLayout::of(params_));
  if (!diff.empty()) throw Error("match: the memory was made with other parameters: " + diff);
  prepare(memory);

  const int rot = params_.match.rotation_steps;
  const int n = views_;
  const int cells = params_.histograms.shape_cells;
  const auto& gamma = params_.match.gamma_pattern;
  const int positions = g.grid.size();

  // Per-channel similarities, positions x (views * rotations); hue has no rotation.
  Matrix hue = negativeDistances(asEigen(g.hist[kHue]), hue_);
  std::array<Matrix, 3> orient;
  for (int c = 0; c < 3; ++c) orient[c] = negativeDistances(asEigen(g.hist[kY + c]), orient_[c]);
  const Matrix patches = shapePatches(g.shape, cells);
  Matrix shape = patches * templates_;
  const Eigen::VectorXf pn = patches.rowwise().norm();
  for (int p = 0; p < positions; ++p) {
    const float s = pn(p) > 1e-9f ? 1.0f / pn(p) : 0.0f;
    shape.row(p) *= s;
  }
  if (params_.match.mean_free) {
    for (int l = 0; l < n; ++l) hue.col(l).array() -= hue.col(l).mean();
    for (auto& o : orient) subtractBlockMeans(o, n, rot);
    subtractBlockMeans(shape, n, rot);
  }

  Matrix fused = static_cast<float>(gamma[kShape]) * shape;
  for (int c = 0; c < 3; ++c) fused += static_cast<float>(gamma[kY + c]) * orient[c];
  for (int l = 0; l < n; ++l)
    fused.middleCols(l * rot, rot).colwise() += static_cast<float>(gamma[kHue]) * hue.col(l);

  MatchResult result;
  result.view_scores.assign(n, -std::numeric_limits<double>::infinity());
  Eigen::Index best_p = 0, best_col = 0;
  float best = -std::numeric_limits<float>::infinity();
  for (int l = 0; l < n; ++l) {
    Eigen::Index p, r;
    const float v = fused.middleCols(l * rot, rot).maxCoeff(&p, &r);
    result.view_scores[l] = v;
    if (v > best) {
      best = v;
      best_p = p;
      best_col = l * rot + r;
    }
  }
  const int l = static_cast<int>(best_col / rot);
  const int r = static_cast<int>(best_col % rot);
  const int gc = static_cast<int>(best_p % g.grid.cols), gr = static_cast<int>(best_p / g.grid.cols);

  // Sub-grid position and sub-step angle from the neighbours of the peak.
  auto at = [&](int cc, int rr) { return fused(cc + rr * g.grid.cols, best_col); };
  double dx = 0, dy = 0;
  if (gc > 0 && gc + 1 < g.grid.cols) dx = parabolicOffset(at(gc - 1, gr), best, at(gc + 1, gr));
  if (gr > 0 && gr + 1 < g.grid.rows) dy = parabolicOffset(at(gc, gr - 1), best, at(gc, gr + 1));
  double dr = 0;
  if (rot >= 3) {
    const float left = fused(best_p, l * rot + (r + rot - 1) % rot);
    const float right = fused(best_p, l * rot + (r + 1) % rot);
    dr = parabolicOffset(left, best, right);
  }
  const cv::Point2d centre = g.grid.centre(gc, gr);
  const cv::Point2d map_pt(centre.x + dx * g.grid.step, centre.y + dy * g.grid.step);

  const View& view = memory.views()[l];
  result.view = l;
  result.label = view.label;
  result.position = maps.toImage(map_pt);
  result.angle_deg = wrapDegrees((r + dr) * 360.0 / rot + view.angle_deg);
  result.score = best;
  return result;
}

}  // namespace neurodyn
