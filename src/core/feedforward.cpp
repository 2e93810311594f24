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
  const int hb = channelBins(kHue, params_.histograms), ob = channelBins(kY, params_.histograms);
  const int cells = params_.histograms.shape_cells;
  hue_.resize(hb, n);
  for (auto& o : orient_) o.resize(ob, n * rot);
  templates_.resize(cells * cells, n * rot);
  for (int l = 0; l < n; ++l) {
    const View& v = views[l];
    const float power = static_cast<float>(params_.match.histogram_power);
    for (int j = 0; j < hb; ++j) hue_(j, l) = std::pow(v.hist[kHue][j], power);
    for (int r = 0; r < rot; ++r) {
      const double angle = r * 360.0 / rot;
      const int col = l * rot + r;
      for (int c = 0; c < 3; ++c) {
        const std::vector<float> h = rotateHistogramBlocks(v.hist[kY + c], angle, kOrientationRange,
                                                           static_cast<int>(params_.histograms.rf_sigmas.size()));
        for (int j = 0; j < ob; ++j) orient_[c](j, col) = std::pow(h[j], power);
      }
      const cv::Mat1f t = rotateTemplate(v.shape, angle) / params_.match.shape_reference;
      for (int i = 0; i < cells * cells; ++i) templates_(i, col) = t(i / cells, i % cells);
    }
  }
  hue_norm2_ = hue_.colwise().squaredNorm();
  for (int c = 0; c < 3; ++c) orient_norm2_[c] = orient_[c].colwise().squaredNorm();
  template_norm2_ = templates_.colwise().squaredNorm();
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
  const float cells2 = static_cast<float>(cells * cells);
  const auto& gs = params_.match.gamma_shift;
  const auto& gp = params_.match.gamma_pattern;

  // Correlations of equation (5), positions x (views * rotations): each memory (turned) against the
  // input at every shift. Hue has no rotation. The shape correlation is the mean product per cell.
  const float power = static_cast<float>(params_.match.histogram_power);
  std::array<Matrix, kHistogramChannels> in;
  for (int c = 0; c < kHistogramChannels; ++c) in[c] = asEigen(g.hist[c]).array().pow(power).matrix();
  const Matrix& hue_in = in[kHue];
  const Matrix hue_dot = hue_in * hue_;
  const Matrix* orient_in[3] = {&in[kY], &in[kCr], &in[kCb]};
  std::array<Matrix, 3> orient_dot;
  for (int c = 0; c < 3; ++c) orient_dot[c] = *orient_in[c] * orient_[c];
  const Matrix patches = shapePatches(g.shape, cells) / static_cast<float>(params_.match.shape_reference);
  const Matrix shape_dot = (patches * templates_) / cells2;

  // Shift and rotation: fused correlations, equation (6). (Subtracting each channel's mean over the
  // shifts, as equation (6) does for the dynamics, moves every score of a memory alike and leaves
  // the feed-forward argmax where it is.)
  Matrix shift = static_cast<float>(gs[kShape]) * shape_dot;
  for (int c = 0; c < 3; ++c) shift += static_cast<float>(gs[kY + c]) * orient_dot[c];
  for (int l = 0; l < n; ++l)
    shift.middleCols(l * rot, rot).colwise() += static_cast<float>(gs[kHue]) * hue_dot.col(l);

  // Per memory: its best shift and rotation, then the pattern match there, equation (4) per channel.
  std::vector<Eigen::Index> best_p(n), best_col(n);
  Eigen::MatrixXd sim(n, kChannels);
  const Eigen::VectorXf hue_n = hue_in.rowwise().squaredNorm();
  std::array<Eigen::VectorXf, 3> orient_n;
  for (int c = 0; c < 3; ++c) orient_n[c] = orient_in[c]->rowwise().squaredNorm();
  const Eigen::VectorXf patch_n = patches.rowwise().squaredNorm() / cells2;
  auto dist = [](double in2, double mem2, double dot) { return std::sqrt(std::max(0.0, in2 + mem2 - 2 * dot)); };
  for (int l = 0; l < n; ++l) {
    Eigen::Index p, r;
    shift.middleCols(l * rot, rot).maxCoeff(&p, &r);
    const Eigen::Index col = l * rot + r;
    best_p[l] = p;
    best_col[l] = col;
    sim(l, kHue) = -dist(hue_n(p), hue_norm2_(l), hue_dot(p, l));
    for (int c = 0; c < 3; ++c)
      sim(l, kY + c) = -dist(orient_n[c](p), orient_norm2_[c](col), orient_dot[c](p, col));
    sim(l, kShape) = -dist(patch_n(p), template_norm2_(col) / cells2, shape_dot(p, col));
  }
  // Pattern match, equation (12): mean-free over the memory entries, weighted, summed.
  const Eigen::RowVectorXd mean = sim.colwise().mean();
  Eigen::VectorXd fused = Eigen::VectorXd::Zero(n);
  for (int c = 0; c < kChannels; ++c) fused += gp[c] * (sim.col(c).array() - mean(c)).matrix();

  MatchResult result;
  result.view_scores.assign(fused.data(), fused.data() + n);
  Eigen::Index l;
  result.score = fused.maxCoeff(&l);

  // Pose of the winner: correlation finds where the memory's features are, but it favours places
  // with more of them; the pattern distance (equation 4) is what is smallest where the memory sits
  // exactly. So the winner's pose is the best fused pattern similarity over every rotation and the
  // grid cells within pose_refine_cells of its correlation peak.
  const int cols = g.grid.cols, rows = g.grid.rows;
  const int p0 = static_cast<int>(best_p[l]);
  const int reach = params_.match.pose_refine_cells;
  auto pattern = [&](int pp, int rr) {
    const int cc = static_cast<int>(l) * rot + rr;
    double v = -gp[kHue] * dist(hue_n(pp), hue_norm2_(l), hue_dot(pp, l));
    for (int c = 0; c < 3; ++c)
      v -= gp[kY + c] * dist(orient_n[c](pp), orient_norm2_[c](cc), orient_dot[c](pp, cc));
    v -= gp[kShape] * dist(patch_n(pp), template_norm2_(cc) / cells2, shape_dot(pp, cc));
    return v;
  };
  const int gc0 = p0 % cols, gr0 = p0 / cols;
  int gc = gc0, gr = gr0, r = static_cast<int>(best_col[l] % rot);
  double peak = -std::numeric_limits<double>::infinity();
  for (int rr = std::max(0, gr0 - reach); rr <= std::min(rows - 1, gr0 + reach); ++rr)
    for (int cc = std::max(0, gc0 - reach); cc <= std::min(cols - 1, gc0 + reach); ++cc)
      for (int k = 0; k < rot; ++k) {
        const double v = pattern(cc + rr * cols, k);
        if (v > peak) peak = v, gc = cc, gr = rr, r = k;
      }
  // Sub-grid position and sub-step angle from the neighbours of that peak.
  auto at = [&](int cc, int rr) { return pattern(cc + rr * cols, r); };
  double dx = 0, dy = 0, dr = 0;
  if (gc > 0 && gc + 1 < cols) dx = parabolicOffset(at(gc - 1, gr), peak, at(gc + 1, gr));
  if (gr > 0 && gr + 1 < rows) dy = parabolicOffset(at(gc, gr - 1), peak, at(gc, gr + 1));
  const int pk = gc + gr * cols;
  if (rot >= 3) dr = parabolicOffset(pattern(pk, (r + rot - 1) % rot), peak, pattern(pk, (r + 1) % rot));
  const cv::Point2d centre = g.grid.centre(gc, gr);
  const View& view = memory.views()[l];
  result.view = static_cast<int>(l);
  result.label = view.label;
  result.position = maps.toImage({centre.x + dx * g.grid.step, centre.y + dy * g.grid.step});
  result.angle_deg = wrapDegrees((r + dr) * 360.0 / rot + view.angle_deg);
  return result;
}

}  // namespace neurodyn
