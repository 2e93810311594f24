#include "neurodyn/core/feedforward.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "neurodyn/core/error.h"

namespace neurodyn {

FeedForwardMatcher::FeedForwardMatcher(const Params& params) : params_(params) { validate(params_); }

MatchResult FeedForwardMatcher::match(const FeatureMaps& maps, const Memory& memory) {
  return match(sampleGrid(maps, params_.histograms), maps, memory);
}

MatchResult FeedForwardMatcher::match(const GridFeatures& g, const FeatureMaps& maps,
                                      const Memory& memory) {
  if (memory.empty()) throw Error("match: the memory is empty; learn an object first");
  const std::string diff = memory.layout().difference(MemoryLayout::of(params_));
  if (!diff.empty()) throw Error("match: the memory was made with other parameters: " + diff);
  bank_.update(memory, params_);
  const MemoryBank& m = bank_;
  const InputBank in(g, params_);

  const int rot = m.rotations;
  const int n = m.views;
  const float cells2 = static_cast<float>(m.cells2);
  const auto& gs = params_.match.gamma_shift;
  const auto& gp = params_.match.gamma_pattern;

  // Correlations of equation (5), positions x (views * rotations): each memory (turned) against the
  // input at every shift. Hue has no rotation. The shape correlation is the mean product per cell.
  const RowMatrix hue_dot = in.hist[kHue] * m.hue;
  std::array<RowMatrix, 3> orient_dot;
  for (int c = 0; c < 3; ++c) orient_dot[c] = in.hist[kY + c] * m.orient[c];
  // Every view at every turn against every window: one matrix product over the windows as rows.
  RowMatrix patches;
  in.patchMatrix(patches);
  const RowMatrix shape_dot = (patches * m.templates) / cells2;
  const Eigen::VectorXf patch_n = patches.rowwise().squaredNorm() / cells2;  // per cell

  // Shift and rotation: fused correlations, equation (6). (Subtracting each channel's mean over the
  // shifts, as equation (6) does for the dynamics, moves every score of a memory alike and leaves
  // the feed-forward argmax where it is.)
  RowMatrix shift = static_cast<float>(gs[kShape]) * shape_dot;
  for (int c = 0; c < 3; ++c) shift += static_cast<float>(gs[kY + c]) * orient_dot[c];
  for (int l = 0; l < n; ++l)
    shift.middleCols(l * rot, rot).colwise() += static_cast<float>(gs[kHue]) * hue_dot.col(l);

  // Per memory: its best shift and rotation, then the pattern match there, equation (4) per channel.
  std::vector<Eigen::Index> best_p(n), best_col(n);
  Eigen::MatrixXd sim(n, kChannels);
  const auto& hue_n = in.hist_norm2[kHue];
  // Negative distance of view l (column col = l * rot + r) at grid cell pp, per channel (eq. 4).
  auto similarities = [&](int l, Eigen::Index pp, Eigen::Index col, double* out) {
    out[kHue] = -distanceFrom(hue_n(pp), m.hue_norm2(l), hue_dot(pp, l));
    for (int c = 0; c < 3; ++c)
      out[kY + c] = -distanceFrom(in.hist_norm2[kY + c](pp), m.orient_norm2[c](col), orient_dot[c](pp, col));
    out[kShape] = -distanceFrom(patch_n(pp), m.template_norm2(col) / cells2, shape_dot(pp, col));
  };
  for (int l = 0; l < n; ++l) {
    Eigen::Index p, r;
    shift.middleCols(l * rot, rot).maxCoeff(&p, &r);
    best_p[l] = p;
    best_col[l] = l * rot + r;
    double s[kChannels];
    similarities(l, p, best_col[l], s);
    for (int c = 0; c < kChannels; ++c) sim(l, c) = s[c];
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
    double s[kChannels];
    similarities(static_cast<int>(l), pp, l * rot + rr, s);
    double v = 0;
    for (int c = 0; c < kChannels; ++c) v += gp[c] * s[c];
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
