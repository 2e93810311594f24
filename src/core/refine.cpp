#include "neurodyn/core/refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "neurodyn/core/error.h"

namespace neurodyn {

namespace {

// The offset of a parabola's vertex through (-1, a), (0, b), (1, c), within (-0.5, 0.5) for a peak.
double parabolicOffset(double a, double b, double c) {
  const double d = a - 2 * b + c;
  if (!(d < 0)) return 0.0;
  return std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
}

}  // namespace

Refinement refinePosition(const cv::Mat1f& shape_map, const cv::Mat1f& templ, int step, cv::Point2d centre,
                          const RefineParams& params) {
  if (templ.empty() || templ.rows != templ.cols || templ.rows % 2 != 1)
    throw Error("refinePosition: the template must be square with an odd side");
  if (step < 1) throw Error("refinePosition: step must be at least 1 map px");
  Refinement out;
  out.map_px = centre;
  if (shape_map.empty() || !std::isfinite(centre.x) || !std::isfinite(centre.y)) return out;

  // At every offset of the window the map is compared at the template's own sampling points (cells
  // `step` map px apart, as the template was taken), so that the learned image itself fits exactly:
  // the normalised correlation coefficient of the cells' samples with the template (what
  // cv::matchTemplate's TM_CCOEFF_NORMED computes with a mask on the cells; written out, as the
  // masked form costs some 4 ms here against 0.1). Outside the map the samples are 0 (no edges).
  const int half = templ.rows / 2, n = templ.rows * templ.cols;
  cv::Mat1f t;
  templ.convertTo(t, CV_32F);
  t -= cv::mean(t)[0];
  const double t_norm = cv::norm(t);
  const float* tp = t.ptr<float>();  // continuous: convertTo made it
  if (!(t_norm > 1e-9)) return out;  // a flat template fits anywhere alike
  const int reach = std::max(1, static_cast<int>(std::ceil(params.search_cells * step)));
  const cv::Point c0(cvRound(centre.x), cvRound(centre.y));
  std::vector<float> s(n);
  auto ncc = [&](int ox, int oy) {
    double sum = 0;
    for (int r = 0, k = 0; r < templ.rows; ++r) {
      const int y = c0.y + oy + (r - half) * step;
      for (int c = 0; c < templ.cols; ++c, ++k) {
        const int x = c0.x + ox + (c - half) * step;
        s[k] = (y >= 0 && y < shape_map.rows && x >= 0 && x < shape_map.cols) ? shape_map(y, x) : 0.0f;
        sum += s[k];
      }
    }
    const double mean = sum / n;
    double dot = 0, ss = 0;
    for (int k = 0; k < n; ++k) {
      const double d = s[k] - mean;
      dot += d * tp[k];
      ss += d * d;
    }
    return ss > 1e-12 ? dot / (std::sqrt(ss) * t_norm) : -1.0;
  };
  // Coarse to fine: every second offset of the window, then every offset within 2 of the best. The
  // shape map is max-pooled over several pixels, so its fit varies slowly enough for the coarse pass.
  const int w = 2 * reach + 1;
  cv::Mat1d score(w, w, std::numeric_limits<double>::quiet_NaN());
  auto at_ = [&](int ox, int oy) -> double {
    double& v = score(oy + reach, ox + reach);
    if (std::isnan(v)) v = ncc(ox, oy);
    return v;
  };
  cv::Point at(0, 0);
  double best = -2;
  for (int oy = -reach; oy <= reach; oy += 2)
    for (int ox = -reach; ox <= reach; ox += 2)
      if (const double v = at_(ox, oy); v > best) best = v, at = cv::Point(ox, oy);
  const cv::Point coarse = at;
  for (int oy = std::max(-reach, coarse.y - 2); oy <= std::min(reach, coarse.y + 2); ++oy)
    for (int ox = std::max(-reach, coarse.x - 2); ox <= std::min(reach, coarse.x + 2); ++ox)
      if (const double v = at_(ox, oy); v > best) best = v, at = cv::Point(ox, oy);
  out.score = best;
  // A maximum on the window's rim is not a peak (the fit goes on rising outside): no refinement.
  if (std::abs(at.x) == reach || std::abs(at.y) == reach) return out;
  if (!(best >= params.min_score)) return out;
  const double dx = parabolicOffset(at_(at.x - 1, at.y), best, at_(at.x + 1, at.y));
  const double dy = parabolicOffset(at_(at.x, at.y - 1), best, at_(at.x, at.y + 1));
  out.map_px = cv::Point2d(c0.x + at.x + dx, c0.y + at.y + dy);
  out.valid = true;
  return out;
}

}  // namespace neurodyn
