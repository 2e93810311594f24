#include "neurodyn/core/shape.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"

namespace neurodyn {

float sampleBilinear(const cv::Mat1f& m, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&m](int xx, int yy) -> double {
    if (xx < 0 || yy < 0 || xx >= m.cols || yy >= m.rows) return 0.0;
    return m(yy, xx);
  };
  const double v = (1 - fx) * (1 - fy) * at(x0, y0) + fx * (1 - fy) * at(x0 + 1, y0) +
                   (1 - fx) * fy * at(x0, y0 + 1) + fx * fy * at(x0 + 1, y0 + 1);
  return static_cast<float>(v);
}

cv::Mat1f sampleShapeGrid(const cv::Mat1f& shape_map, const Grid& grid) {
  cv::Mat1f out(grid.rows, grid.cols);
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) {
      const cv::Point2d p = grid.centre(c, r);
      out(r, c) = sampleBilinear(shape_map, p.x, p.y);
    }
  return out;
}

cv::Mat1f shapeTemplate(const cv::Mat1f& shape_map, cv::Point2d centre, double step, int cells) {
  if (cells % 2 != 1) throw Error("shapeTemplate: the template side must be odd");
  const int half = cells / 2;
  cv::Mat1f t(cells, cells);
  for (int r = 0; r < cells; ++r)
    for (int c = 0; c < cells; ++c)
      t(r, c) = sampleBilinear(shape_map, centre.x + (c - half) * step, centre.y + (r - half) * step);
  return t;
}

namespace {

// The mean over a step x step box around every map pixel (the grid cell a centre stands for).
std::array<cv::Mat1f, 3> cellMeans(const std::array<cv::Mat1f, 3>& intensity, double step) {
  if (intensity[0].empty()) throw Error("colour layout: the maps carry no intensities");
  const int k = std::max(1, static_cast<int>(std::lround(2.0 * step)));
  std::array<cv::Mat1f, 3> out;
  for (int c = 0; c < 3; ++c) {
    if (intensity[c].empty()) {
      out[c] = cv::Mat1f(intensity[0].size(), 0.5f);
      continue;
    }
    cv::blur(intensity[c], out[c], cv::Size(k, k), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    out[c] = cv::min(cv::max(out[c], 0.0f), 1.0f);  // rounding may leave [0, 1] by an ulp
  }
  return out;
}

}  // namespace

std::array<cv::Mat1f, 3> colourLayout(const std::array<cv::Mat1f, 3>& intensity, cv::Point2d centre, double step,
                                      int cells) {
  const std::array<cv::Mat1f, 3> means = cellMeans(intensity, step);
  std::array<cv::Mat1f, 3> out;
  for (int c = 0; c < 3; ++c) out[c] = shapeTemplate(means[c], centre, step, cells);
  return out;
}

std::array<cv::Mat1f, 3> sampleLayoutGrid(const std::array<cv::Mat1f, 3>& intensity, const Grid& grid) {
  const std::array<cv::Mat1f, 3> means = cellMeans(intensity, grid.step);
  std::array<cv::Mat1f, 3> out;
  for (int c = 0; c < 3; ++c) out[c] = sampleShapeGrid(means[c], grid);
  return out;
}

cv::Mat1f colourRarity(const std::array<cv::Mat1f, 3>& g, double radius, double common, double span) {
  if (g[0].empty() || g[1].size() != g[0].size() || g[2].size() != g[0].size())
    throw Error("colourRarity: three planes of one size expected");
  if (!(radius > 0) || !(common > 0 && common < 1) || !(span > 0))
    throw Error("colourRarity: radius > 0, common in (0, 1) and span > 0 expected");
  const double width = radius / 2;
  const int bins = std::max(1, static_cast<int>(std::ceil(std::max(span, 1.0) / width)) + 1);
  auto bin = [&](float v) { return std::clamp(static_cast<int>(v / width), 0, bins - 1); };
  const int rows = g[0].rows, cols = g[0].cols;
  std::vector<int> index(static_cast<std::size_t>(rows) * cols);
  std::vector<float> count(static_cast<std::size_t>(bins) * bins * bins, 0.0f);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const int k = (bin(g[0](y, x)) * bins + bin(g[1](y, x))) * bins + bin(g[2](y, x));
      index[static_cast<std::size_t>(y) * cols + x] = k;
      count[k] += 1.0f;
    }
  // The 3 x 3 x 3 box sum, one axis at a time.
  std::vector<float> tmp(count.size());
  const int strides[3] = {bins * bins, bins, 1};
  for (int axis = 0; axis < 3; ++axis) {
    const int st = strides[axis];
    for (std::size_t k = 0; k < count.size(); ++k) {
      const int pos = static_cast<int>(k / st) % bins;
      float v = count[k];
      if (pos > 0) v += count[k - st];
      if (pos < bins - 1) v += count[k + st];
      tmp[k] = v;
    }
    count.swap(tmp);
  }
  const double total = static_cast<double>(rows) * cols, log_common = std::log(common);
  cv::Mat1f out(rows, cols);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const double b = std::max(1.0, static_cast<double>(count[index[static_cast<std::size_t>(y) * cols + x]])) / total;
      out(y, x) = static_cast<float>(std::clamp(std::log(b) / log_common, 0.0, 1.0));
    }
  return out;
}

cv::Mat1f scaleMatrix(int cells, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw Error("scaleMatrix: the factor must be a positive number");
  const int n = cells * cells;
  cv::Mat1f m(n, n, 0.0f);
  const double c = (cells - 1) / 2.0;
  // Shrinking averages: the source is sampled with a tent as wide as a destination cell covers.
  const double reach = std::max(1.0, 1.0 / factor);
  for (int r = 0; r < cells; ++r)
    for (int q = 0; q < cells; ++q) {
      const double sx = c + (q - c) / factor, sy = c + (r - c) / factor;
      float* row = m.ptr<float>(q + r * cells);
      double total = 0;
      for (int yy = static_cast<int>(std::floor(sy - reach)); yy <= static_cast<int>(std::ceil(sy + reach)); ++yy)
        for (int xx = static_cast<int>(std::floor(sx - reach)); xx <= static_cast<int>(std::ceil(sx + reach)); ++xx) {
          const double w = std::max(0.0, 1.0 - std::abs(xx - sx) / reach) * std::max(0.0, 1.0 - std::abs(yy - sy) / reach);
          if (w <= 0) continue;
          total += w;
          if (xx >= 0 && yy >= 0 && xx < cells && yy < cells) row[xx + yy * cells] += static_cast<float>(w);
        }
      if (total > 0)
        for (int i = 0; i < n; ++i) row[i] = static_cast<float>(row[i] / total);
    }
  return m;
}

cv::Mat1f scaleTemplate(const cv::Mat1f& templ, double factor) {
  if (templ.rows != templ.cols) throw Error("scaleTemplate: the template must be square");
  if (factor == 1.0) return templ.clone();  // scaleMatrix(n, 1) is the identity, exactly
  const cv::Mat1f m = scaleMatrix(templ.rows, factor);
  cv::Mat1f flat = templ.isContinuous() ? templ.reshape(1, templ.rows * templ.cols) : templ.clone().reshape(1, templ.rows * templ.cols);
  cv::Mat1f out = m * flat;
  return out.reshape(1, templ.rows).clone();
}

cv::Mat1f objectExtent(const cv::Mat1f& templ, double threshold, int margin_cells) {
  cv::Mat1f all(templ.size(), 1.0f);
  double top = 0;
  if (!templ.empty()) cv::minMaxLoc(templ, nullptr, &top);
  if (!(top > 0)) return all;
  std::vector<cv::Point> cells;
  for (int r = 0; r < templ.rows; ++r)
    for (int c = 0; c < templ.cols; ++c)
      if (templ(r, c) > threshold * top) cells.emplace_back(c, r);
  if (cells.size() < 3) return all;
  std::vector<cv::Point> hull;
  cv::convexHull(cells, hull);
  cv::Mat1b inside(templ.size(), uchar(0));
  cv::fillConvexPoly(inside, hull, cv::Scalar(1));
  if (margin_cells > 0)
    cv::dilate(inside, inside, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * margin_cells + 1, 2 * margin_cells + 1)));
  cv::Mat1f extent;
  inside.convertTo(extent, CV_32F);
  return extent;
}

TemplateRotation::TemplateRotation(cv::Size size, double angle_deg, double blur_cells) : size_(size) {
  if (!(blur_cells > 0)) throw Error("TemplateRotation: blur_cells must be > 0");
  // Each output cell takes the Gaussian-weighted mean of the input cells around the point warpAffine
  // would sample (the same turn); cells outside the template count as zero. The weights depend only
  // on the size, angle and blur, so they are computed once and applied to every template.
  const double cx = (size.width - 1) / 2.0, cy = (size.height - 1) / 2.0;
  const double a = angle_deg * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
  const double inv2s2 = 0.5 / (blur_cells * blur_cells);
  const int reach = static_cast<int>(std::ceil(3.0 * blur_cells));
  start_.push_back(0);
  for (int r = 0; r < size.height; ++r)
    for (int q = 0; q < size.width; ++q) {
      const double x = q - cx, y = r - cy;
      const double sx = ca * x - sa * y + cx, sy = sa * x + ca * y + cy;
      const int x0 = static_cast<int>(std::lround(sx)), y0 = static_cast<int>(std::lround(sy));
      double wsum = 0;
      const std::size_t first = weights_.size();
      for (int yy = y0 - reach; yy <= y0 + reach; ++yy)
        for (int xx = x0 - reach; xx <= x0 + reach; ++xx) {
          const double w = std::exp(-((xx - sx) * (xx - sx) + (yy - sy) * (yy - sy)) * inv2s2);
          wsum += w;
          if (xx >= 0 && yy >= 0 && xx < size.width && yy < size.height && w > 1e-6) {
            index_.push_back(xx + yy * size.width);
            weights_.push_back(static_cast<float>(w));
          }
        }
      for (std::size_t k = first; k < weights_.size(); ++k) weights_[k] = static_cast<float>(weights_[k] / wsum);
      start_.push_back(static_cast<int>(weights_.size()));
    }
}

cv::Mat1f TemplateRotation::apply(const cv::Mat1f& templ) const {
  if (templ.size() != size_) throw Error("TemplateRotation: template of another size");
  CV_Assert(templ.isContinuous());
  cv::Mat1f out(size_);
  const float* in = templ.ptr<float>();
  float* o = out.ptr<float>();
  for (int cell = 0; cell < size_.area(); ++cell) {
    float v = 0;
    for (int k = start_[cell]; k < start_[cell + 1]; ++k) v += weights_[k] * in[index_[k]];
    o[cell] = v;
  }
  return out;
}

cv::Mat1f rotateTemplate(const cv::Mat1f& templ, double angle_deg, double blur_cells) {
  if (blur_cells > 0) return TemplateRotation(templ.size(), angle_deg, blur_cells).apply(templ);
  const cv::Point2f c((templ.cols - 1) / 2.0f, (templ.rows - 1) / 2.0f);
  const cv::Mat rot = cv::getRotationMatrix2D(c, angle_deg, 1.0);
  cv::Mat1f out;
  cv::warpAffine(templ, out, rot, templ.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  return out;
}

double cosineSimilarity(const cv::Mat1f& a, const cv::Mat1f& b) {
  const double d = cv::norm(a) * cv::norm(b);
  return d > 1e-12 ? a.dot(b) / d : 0.0;
}

std::vector<float> rotateHistogram(const std::vector<float>& h, double angle_deg, double range_deg) {
  const int n = static_cast<int>(h.size());
  std::vector<float> out(n, 0.0f);
  if (n == 0) return out;
  double shift = angle_deg * n / range_deg;  // in bins
  shift = std::fmod(shift, static_cast<double>(n));
  if (shift < 0) shift += n;
  const int whole = static_cast<int>(std::floor(shift));
  const double frac = shift - whole;
  for (int j = 0; j < n; ++j) {
    // out[j] = h[j - shift], linearly between its two neighbours
    const int a = ((j - whole) % n + n) % n;
    const int b = ((j - whole - 1) % n + n) % n;
    out[j] = static_cast<float>((1 - frac) * h[a] + frac * h[b]);
  }
  return out;
}

std::vector<float> rotateHistogramBlocks(const std::vector<float>& h, double angle_deg, double range_deg,
                                         int blocks) {
  if (blocks <= 0 || h.size() % blocks != 0) throw Error("rotateHistogramBlocks: bad block count");
  const std::size_t n = h.size() / blocks;
  std::vector<float> out;
  out.reserve(h.size());
  for (int b = 0; b < blocks; ++b) {
    const auto r = rotateHistogram(std::vector<float>(h.begin() + b * n, h.begin() + (b + 1) * n), angle_deg,
                                   range_deg);
    out.insert(out.end(), r.begin(), r.end());
  }
  return out;
}

}  // namespace neurodyn
