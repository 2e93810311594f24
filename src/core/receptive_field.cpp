#include "neurodyn/core/receptive_field.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <opencv2/core/utility.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {

double gauss1d(double d, double sigma, double truncate) {
  if (std::abs(d) > truncate * sigma) return 0.0;
  return std::exp(-0.5 * d * d / (sigma * sigma)) / (std::sqrt(2.0 * CV_PI) * sigma);
}

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// K(i, g) = gauss1d(i - centre_g): weights of map coordinate i for each grid centre g.
RowMatrix weights1d(int n, int count, double first, double step, double sigma, double truncate) {
  RowMatrix k = RowMatrix::Zero(n, count);
  for (int i = 0; i < n; ++i)
    for (int g = 0; g < count; ++g)
      k(i, g) = static_cast<float>(gauss1d(i - (first + g * step), sigma, truncate));
  return k;
}

// --- Recursive Gaussian on the grid's lattice ------------------------------------------------------
// Deriche's fourth-order recursive Gaussian: h[n] = sum over four complex poles r_k p_k^|n|, run as a
// causal recursion from the first element plus an anti-causal one from the last. Zero state at
// either start is exact for a line that is zero outside it, so no padding is needed. The poles and
// residues are Deriche's fit to exp(-x^2 / 2) (the constants ITK's RecursiveGaussianImageFilter uses):
// (1.3530 cos 0.6681x + 1.8151 sin 0.6681x) e^-1.3932x + (-0.3531 cos 2.0787x + 0.0902 sin 2.0787x) e^-1.3732x,
// within 0.3 % of the Gaussian's peak everywhere. Its tails beyond 3 sigma fall faster than the
// Gaussian's (a lattice sigma of 6 gives a variance of 33.8, not 36), so sigma is the fit's own, not
// one matched by variance: the receptive fields are cut at rf_truncate sigma anyway.
struct RecursiveGaussian {
  double n[4] = {0, 0, 0, 0};  // causal:      y+[k] = sum n_i x[k-i] - sum d_i y+[k-i]
  double m[5] = {0, 0, 0, 0, 0};  // anti-causal: y-[k] = sum m_i x[k+i] - sum d_i y-[k+i], i >= 1
  double d[5] = {1, 0, 0, 0, 0};
};

RecursiveGaussian dericheCoefficients(double sigma) {
  using C = std::complex<double>;
  const C p1 = std::exp(C(-1.3932, 0.6681) / sigma), p2 = std::exp(C(-1.3732, 2.0787) / sigma);
  const C pole[4] = {p1, std::conj(p1), p2, std::conj(p2)};
  const C res[4] = {C(1.3530, -1.8151) / 2.0, C(1.3530, 1.8151) / 2.0, C(-0.3531, -0.0902) / 2.0,
                    C(-0.3531, 0.0902) / 2.0};
  // Polynomials in z^-1: D = prod (1 - p_k z^-1), N = sum r_k prod over j != k of (1 - p_j z^-1).
  auto times = [](std::vector<C> a, C p) {
    a.push_back(0.0);
    for (std::size_t i = a.size() - 1; i > 0; --i) a[i] -= p * a[i - 1];
    return a;
  };
  std::vector<C> den{1.0};
  for (const C& p : pole) den = times(den, p);
  std::vector<C> num(4, 0.0);
  for (int k = 0; k < 4; ++k) {
    std::vector<C> t{res[k]};
    for (int j = 0; j < 4; ++j)
      if (j != k) t = times(t, pole[j]);
    for (int i = 0; i < 4; ++i) num[i] += t[i];
  }
  RecursiveGaussian g;
  for (int i = 0; i <= 4; ++i) g.d[i] = den[i].real();
  for (int i = 0; i < 4; ++i) g.n[i] = num[i].real();
  for (int i = 1; i <= 3; ++i) g.m[i] = g.n[i] - g.n[0] * g.d[i];
  g.m[4] = -g.n[0] * g.d[4];
  // Unit sum: the causal part's DC gain N(1) / D(1), the anti-causal part's the same less h[0] = n0.
  double n1 = 0, d1 = 0;
  for (int i = 0; i < 4; ++i) n1 += g.n[i];
  for (int i = 0; i <= 4; ++i) d1 += g.d[i];
  const double gain = (2.0 * n1 - g.n[0] * d1) / d1;
  for (double& v : g.n) v /= gain;
  for (double& v : g.m) v /= gain;
  return g;
}

// The inner loops of filterLine, as functions so that the compiler may take the rows as not
// overlapping (restrict on parameters) and vectorise them; with GCC on x86-64 also in an AVX2 build
// chosen at load time where the processor has it (no FMA: the same sums on every processor).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define NEURODYN_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NEURODYN_VECTOR_CLONES
#endif
NEURODYN_VECTOR_CLONES void causalRow(float* __restrict o, const float* __restrict x0, const float* __restrict x1,
               const float* __restrict x2, const float* __restrict x3, const float* __restrict y1,
               const float* __restrict y2, const float* __restrict y3, const float* __restrict y4, int width,
               const float* __restrict c) {
  const float n0 = c[0], n1 = c[1], n2 = c[2], n3 = c[3], d1 = c[4], d2 = c[5], d3 = c[6], d4 = c[7];
  for (int i = 0; i < width; ++i)
    o[i] = n0 * x0[i] + n1 * x1[i] + n2 * x2[i] + n3 * x3[i] - d1 * y1[i] - d2 * y2[i] - d3 * y3[i] - d4 * y4[i];
}

NEURODYN_VECTOR_CLONES void antiCausalRow(float* __restrict o, float* __restrict a0, const float* __restrict x1,
                   const float* __restrict x2, const float* __restrict x3, const float* __restrict x4,
                   const float* __restrict a1, const float* __restrict a2, const float* __restrict a3,
                   const float* __restrict a4, int width, const float* __restrict c) {
  const float m1 = c[0], m2 = c[1], m3 = c[2], m4 = c[3], d1 = c[4], d2 = c[5], d3 = c[6], d4 = c[7];
  for (int i = 0; i < width; ++i) {
    const float v = m1 * x1[i] + m2 * x2[i] + m3 * x3[i] + m4 * x4[i] - d1 * a1[i] - d2 * a2[i] - d3 * a3[i] -
                    d4 * a4[i];
    a0[i] = v;
    o[i] += v;
  }
}

// Filters n vectors of `width` floats, `stride` floats apart, element by element along the vectors'
// sequence, from `in` to `out` (same layout, not overlapping). tmp holds 6 * width floats.
void filterLine(const float* in, float* out, int n, std::ptrdiff_t stride, int width, const RecursiveGaussian& g,
                float* tmp) {
  const float causal[8] = {static_cast<float>(g.n[0]), static_cast<float>(g.n[1]), static_cast<float>(g.n[2]),
                           static_cast<float>(g.n[3]), static_cast<float>(g.d[1]), static_cast<float>(g.d[2]),
                           static_cast<float>(g.d[3]), static_cast<float>(g.d[4])};
  const float anti[8] = {static_cast<float>(g.m[1]), static_cast<float>(g.m[2]), static_cast<float>(g.m[3]),
                         static_cast<float>(g.m[4]), causal[4], causal[5], causal[6], causal[7]};
  float* zero = tmp + 5 * width;
  std::fill(tmp, tmp + 6 * width, 0.0f);
  auto x = [&](int k) -> const float* { return k >= 0 && k < n ? in + k * stride : zero; };
  auto y = [&](int k) -> const float* { return k >= 0 ? out + k * stride : zero; };
  for (int k = 0; k < n; ++k)
    causalRow(out + k * stride, x(k), x(k - 1), x(k - 2), x(k - 3), y(k - 1), y(k - 2), y(k - 3), y(k - 4), width,
              causal);
  // The anti-causal part's last four outputs in a ring of five: y-[k] goes to slot k % 5, apart from
  // the four it is computed from.
  auto ring = [&](int k) -> float* { return tmp + (k % 5) * width; };
  for (int k = n - 1; k >= 0; --k)
    antiCausalRow(out + k * stride, ring(k), x(k + 1), x(k + 2), x(k + 3), x(k + 4), ring(k + 1), ring(k + 2),
                  ring(k + 3), ring(k + 4), width, anti);
}

// featureBin of a row of values into out, in float arithmetic so that the compiler can vectorise it
// (a value within a float's rounding below a bin's upper edge may land in the next bin).
void binRow(const float* __restrict v, int n, double range, int bins, int* __restrict out) {
  const float r = static_cast<float>(range), fb = static_cast<float>(bins);
  for (int x = 0; x < n; ++x) {
    const float q = v[x] * fb / r;
    int b = static_cast<int>(q < 0.0f ? 0.0f : q);  // truncation is floor for q >= 0
    b = b >= bins ? b - bins : b;
    out[x] = v[x] < 0.0f ? -1 : b;
  }
}

// One axis of the lattice: grid centre g sits at lattice index g - first; map coordinate x at
// u = (x - origin) / step lies between indices cell[x] and cell[x] + 1, a fraction frac[x] of the way.
struct LatticeAxis {
  int first = 0;  // lattice index 0 is grid index `first` (<= 0)
  int size = 0;
  std::vector<int> cell;
  std::vector<float> frac;
  LatticeAxis(int n, double origin, double step, int count) : cell(n), frac(n) {
    const int lo = std::min(0, static_cast<int>(std::floor((0 - origin) / step)));
    const int hi = std::max(count - 1, static_cast<int>(std::floor((n - 1 - origin) / step)) + 1);
    first = lo;
    size = hi - lo + 1;
    for (int x = 0; x < n; ++x) {
      const double u = (x - origin) / step;
      const double k = std::floor(u);
      cell[x] = static_cast<int>(k) - lo;
      frac[x] = static_cast<float>(u - k);
    }
  }
};

}  // namespace

int featureBin(float value, double range, int bins) {
  if (value < 0.0f) return -1;
  int b = static_cast<int>(std::floor(value * bins / range));
  if (b >= bins) b -= bins;  // a value at the top of a periodic range
  return b;
}

Grid Grid::over(cv::Size map, int step) {
  Grid g;
  g.step = step;
  g.cols = std::max(1, map.width / step);
  g.rows = std::max(1, map.height / step);
  g.x0 = ((map.width - 1) - (g.cols - 1) * step) / 2.0;
  g.y0 = ((map.height - 1) - (g.rows - 1) * step) / 2.0;
  return g;
}

int featureBins(int c, const HistogramParams& p) { return c == kHue ? p.hue_bins : p.orientation_bins; }

int channelBins(int c, const HistogramParams& p) {
  return featureBins(c, p) * static_cast<int>(p.rf_sigmas.size());
}

std::vector<float> receptiveFieldHistograms(const cv::Mat1f& map, int c, cv::Point2d centre,
                                            const HistogramParams& p) {
  std::vector<float> out;
  for (double sigma : p.rf_sigmas) {
    const auto h = receptiveFieldHistogram(map, FeatureMaps::range(c), featureBins(c, p), centre, sigma,
                                           p.rf_truncate);
    out.insert(out.end(), h.begin(), h.end());
  }
  return out;
}

std::vector<float> receptiveFieldHistogram(const cv::Mat1f& map, double range, int bins,
                                           cv::Point2d centre, double sigma, double truncate) {
  std::vector<double> h(bins, 0.0);
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x) {
      const int b = featureBin(map(y, x), range, bins);
      if (b < 0) continue;
      h[b] += gauss1d(x - centre.x, sigma, truncate) * gauss1d(y - centre.y, sigma, truncate);
    }
  return std::vector<float>(h.begin(), h.end());
}

cv::Mat1f gridHistograms(const cv::Mat1f& map, double range, int bins, const Grid& grid,
                         double sigma, double truncate) {
  if (map.empty()) throw Error("gridHistograms: empty feature map");
  const RowMatrix kx = weights1d(map.cols, grid.cols, grid.x0, grid.step, sigma, truncate);
  const RowMatrix ky = weights1d(map.rows, grid.rows, grid.y0, grid.step, sigma, truncate);
  // Support of each x: the grid columns its weight reaches.
  std::vector<int> lo(map.cols), hi(map.cols);
  for (int x = 0; x < map.cols; ++x) {
    lo[x] = grid.cols;
    hi[x] = -1;
    for (int g = 0; g < grid.cols; ++g)
      if (kx(x, g) != 0.0f) {
        lo[x] = std::min(lo[x], g);
        hi[x] = std::max(hi[x], g);
      }
  }
  // a(y, b * cols + g) = sum over x in row y with bin b of kx(x, g)
  RowMatrix a = RowMatrix::Zero(map.rows, bins * grid.cols);
  for (int y = 0; y < map.rows; ++y) {
    const float* f = map[y];
    float* ay = a.row(y).data();
    for (int x = 0; x < map.cols; ++x) {
      const int b = featureBin(f[x], range, bins);
      if (b < 0) continue;
      float* dst = ay + b * grid.cols;
      const float* w = kx.row(x).data();
      for (int g = lo[x]; g <= hi[x]; ++g) dst[g] += w[g];
    }
  }
  // r(gy, b * cols + gx) = sum over y of ky(y, gy) * a(y, b * cols + gx)
  const RowMatrix r = ky.transpose() * a;
  cv::Mat1f out(grid.size(), bins);
  for (int gy = 0; gy < grid.rows; ++gy)
    for (int gx = 0; gx < grid.cols; ++gx) {
      float* row = out[gx + gy * grid.cols];
      for (int b = 0; b < bins; ++b) row[b] = r(gy, b * grid.cols + gx);
    }
  return out;
}

std::vector<cv::Mat1f> recursiveGridHistograms(const std::vector<HistogramSource>& channels, const Grid& grid,
                                               const std::vector<double>& sigmas, double truncate) {
  if (channels.empty() || sigmas.empty()) throw Error("recursiveGridHistograms: no channel or no extent");
  const int nch = static_cast<int>(channels.size());
  const int nsig = static_cast<int>(sigmas.size());
  std::vector<int> offset(nch + 1, 0);
  for (int c = 0; c < nch; ++c) {
    const HistogramSource& src = channels[c];
    if (!src.map || src.map->empty()) throw Error("recursiveGridHistograms: empty feature map");
    if (src.map->size() != channels[0].map->size())
      throw Error("recursiveGridHistograms: feature maps of different sizes");
    if (src.bins < 1) throw Error("recursiveGridHistograms: a channel needs at least one bin");
    offset[c + 1] = offset[c] + src.bins;
  }
  if (grid.size() < 1 || !(grid.step >= 1)) throw Error("recursiveGridHistograms: empty grid");
  const int nb = offset[nch];  // every channel's bins side by side in one vector per lattice cell
  const cv::Size size = channels[0].map->size();

  std::vector<cv::Mat1f> out(nch);
  for (int c = 0; c < nch; ++c) {
    out[c].allocator = mapAllocator();  // a new frame's histograms reuse a dropped frame's blocks
    out[c].create(grid.size(), channels[c].bins * nsig);
  }
  // Extents narrower than two steps: a field that spans few lattice cells is not a smooth function on
  // the lattice, so equation (1) is evaluated exactly.
  std::vector<int> recursive;
  for (int e = 0; e < nsig; ++e) {
    if (sigmas[e] >= 2.0 * grid.step) {
      recursive.push_back(e);
      continue;
    }
    for (int c = 0; c < nch; ++c) {
      const int bins = channels[c].bins;
      gridHistograms(*channels[c].map, channels[c].range, bins, grid, sigmas[e], truncate)
          .copyTo(out[c].colRange(e * bins, (e + 1) * bins));
    }
  }
  if (recursive.empty()) return out;

  const LatticeAxis ax(size.width, grid.x0, grid.step, grid.cols);
  const LatticeAxis ay(size.height, grid.y0, grid.step, grid.rows);
  const std::ptrdiff_t row_floats = static_cast<std::ptrdiff_t>(ax.size) * nb;
  const std::size_t total = static_cast<std::size_t>(row_floats) * ay.size;
  // Kept between calls: a fresh megabyte a frame costs its page faults.
  thread_local std::vector<float> sums, across, filtered;
  sums.assign(total, 0.0f);
  across.resize(total);
  filtered.resize(total);
  // A thread_local's name means another vector on a worker thread: the loops get plain pointers.
  float* const sum = sums.data();
  float* const mid = across.data();
  float* const res = filtered.data();

  // Bilinear sharing of each pixel between its four lattice neighbours, per channel (each channel
  // writes its own bins, so channels run in parallel).
  cv::parallel_for_(cv::Range(0, nch), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      const HistogramSource& src = channels[c];
      const int bins = src.bins;
      std::vector<int> bin(size.width);
      for (int y = 0; y < size.height; ++y) {
        const float fy = ay.frac[y];
        const float wy0 = 1.0f - fy, wy1 = fy;
        float* r0 = sum + ay.cell[y] * row_floats + offset[c];
        float* r1 = r0 + row_floats;
        binRow((*src.map)[y], size.width, src.range, bins, bin.data());
        // Neighbouring pixels of one bin between the same two lattice columns are summed first, so
        // that a uniform stretch writes the lattice once per column, not once per pixel.
        std::ptrdiff_t run = -1;
        float s0 = 0, s1 = 0;
        auto flush = [&] {
          if (run < 0) return;
          r0[run] += wy0 * s0;
          r0[run + nb] += wy0 * s1;
          r1[run] += wy1 * s0;
          r1[run + nb] += wy1 * s1;
        };
        for (int x = 0; x < size.width; ++x) {
          const int b = bin[x];
          if (b < 0) continue;
          const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(ax.cell[x]) * nb + b;
          if (k != run) {
            flush();
            run = k;
            s0 = s1 = 0;
          }
          s0 += 1.0f - ax.frac[x];
          s1 += ax.frac[x];
        }
        flush();
      }
    }
  });

  // The filter's weights sum to 1 over lattice cells, equation (1)'s to 1 over map pixels (step^2 of
  // them to a cell), and the truncated Gaussian keeps erf(t / sqrt 2) of its mass on either axis.
  const double kept = std::erf(truncate / std::sqrt(2.0));
  const float scale = static_cast<float>(kept * kept / (grid.step * grid.step));
  for (std::size_t i = 0; i < recursive.size(); ++i) {
    const int e = recursive[i];
    // The bilinear sharing is a tent of one lattice cell (variance 1/6 cell^2) on top of the filter.
    const double s = sigmas[e] / grid.step;
    const RecursiveGaussian g = dericheCoefficients(std::sqrt(s * s - 1.0 / 6.0));
    // Along x: each lattice row is ax.size vectors of nb bins.
    cv::parallel_for_(cv::Range(0, ay.size), [&](const cv::Range& r) {
      std::vector<float> tmp(6 * nb);
      for (int row = r.start; row < r.end; ++row)
        filterLine(sum + row * row_floats, mid + row * row_floats, ax.size, nb, nb, g, tmp.data());
    });
    // Along y: the lattice rows are vectors of row_floats, split into chunks of columns.
    const int chunk = 512;
    const int chunks = static_cast<int>((row_floats + chunk - 1) / chunk);
    cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& r) {
      std::vector<float> tmp(6 * chunk);
      for (int k = r.start; k < r.end; ++k) {
        const std::ptrdiff_t begin = static_cast<std::ptrdiff_t>(k) * chunk;
        const int width = static_cast<int>(std::min<std::ptrdiff_t>(chunk, row_floats - begin));
        filterLine(mid + begin, res + begin, ay.size, row_floats, width, g, tmp.data());
      }
    });
    for (int gy = 0; gy < grid.rows; ++gy)
      for (int gx = 0; gx < grid.cols; ++gx) {
        const float* v = res + (gy - ay.first) * row_floats + static_cast<std::ptrdiff_t>(gx - ax.first) * nb;
        for (int c = 0; c < nch; ++c) {
          const int bins = channels[c].bins;
          float* o = out[c][gx + gy * grid.cols] + e * bins;
          // Deriche's fit dips a hair below zero far out in its tails; a histogram is never negative
          // (and the matchers take its square root).
          for (int b = 0; b < bins; ++b) o[b] = std::max(0.0f, scale * v[offset[c] + b]);
        }
      }
  }
  return out;
}

cv::Mat1f cellHistograms(const cv::Mat1f& map, double range, int bins, const Grid& grid) {
  if (map.empty()) throw Error("cellHistograms: empty feature map");
  cv::Mat1f out(grid.size(), bins, 0.0f);
  std::vector<int> col(map.cols);
  for (int x = 0; x < map.cols; ++x) col[x] = std::clamp(static_cast<int>(std::lround((x - grid.x0) / grid.step)), 0, grid.cols - 1);
  std::vector<int> bin(map.cols);
  for (int y = 0; y < map.rows; ++y) {
    const int row = std::clamp(static_cast<int>(std::lround((y - grid.y0) / grid.step)), 0, grid.rows - 1);
    binRow(map[y], map.cols, range, bins, bin.data());
    for (int x = 0; x < map.cols; ++x)
      if (bin[x] >= 0) out(col[x] + row * grid.cols, bin[x]) += 1.0f;
  }
  return out;
}

GridFeatures sampleGrid(const FeatureMaps& maps, const HistogramParams& p) {
  GridFeatures gf;
  gf.map_size = maps.size();
  gf.grid = Grid::over(maps.size(), p.grid_step);
  if (p.recursive_grid) {
    std::vector<HistogramSource> sources(kHistogramChannels);
    for (int c = 0; c < kHistogramChannels; ++c)
      sources[c] = {&maps.channel(c), FeatureMaps::range(c), featureBins(c, p)};
    std::vector<cv::Mat1f> hist = recursiveGridHistograms(sources, gf.grid, p.rf_sigmas, p.rf_truncate);
    for (int c = 0; c < kHistogramChannels; ++c) gf.hist[c] = hist[c];
  } else {
    for (int c = 0; c < kHistogramChannels; ++c) {
      std::vector<cv::Mat> extents;
      for (double sigma : p.rf_sigmas)
        extents.push_back(gridHistograms(maps.channel(c), FeatureMaps::range(c), featureBins(c, p), gf.grid,
                                         sigma, p.rf_truncate));
      cv::hconcat(extents, gf.hist[c]);
    }
  }
  gf.shape = sampleShapeGrid(maps.shape, gf.grid);
  return gf;
}

}  // namespace neurodyn
