#include "neurodyn/core/features.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"

namespace neurodyn {

namespace {

constexpr int kMinMapSide = 8;  // smaller maps cannot hold a receptive field

// 1-D Gaussian g and its derivative kernel d, normalised so that sum(g) = 1 and a unit ramp gives a
// derivative of exactly 1 under cv::sepFilter2D (which correlates).
void derivativeKernels(double sigma, cv::Mat1f& g, cv::Mat1f& d) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  g.create(2 * radius + 1, 1);
  d.create(2 * radius + 1, 1);
  double gsum = 0, dnorm = 0;
  for (int i = -radius; i <= radius; ++i) {
    const double v = std::exp(-0.5 * i * i / (sigma * sigma));
    g(i + radius) = static_cast<float>(v);
    gsum += v;
    dnorm += i * i * v;
  }
  for (int i = -radius; i <= radius; ++i) {
    d(i + radius) = static_cast<float>(i * g(i + radius) / dnorm);
    g(i + radius) = static_cast<float>(g(i + radius) / gsum);
  }
}

// OpenCV's standard allocation (cv::fastMalloc, one UMatData per block), except that a freed block is
// kept and handed to the next request of the same size.
class RecyclingAllocator : public cv::MatAllocator {
  static constexpr size_t kAutoStep = 0x7fffffff;  // CV_AUTOSTEP of OpenCV's C API

public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data0, size_t* step, cv::AccessFlag,
                         cv::UMatUsageFlags) const override {
    size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; i--) {
      if (step) {
        if (data0 && step[i] != kAutoStep) {
          CV_Assert(total <= step[i]);
          total = step[i];
        } else {
          step[i] = total;
        }
      }
      total *= sizes[i];
    }
    uchar* data = static_cast<uchar*>(data0);
    if (!data) data = take(total);
    if (!data) data = static_cast<uchar*>(cv::fastMalloc(total));
    cv::UMatData* u = new cv::UMatData(this);
    u->data = u->origdata = data;
    u->size = total;
    if (data0) u->flags |= cv::UMatData::USER_ALLOCATED;
    return u;
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override { return u != nullptr; }
  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) give(u->origdata, u->size);
    u->origdata = nullptr;
    delete u;
  }

private:
  static constexpr size_t kKeepBytes = 64u << 20;  // at most this much is kept unused
  struct Block {
    uchar* data;
    size_t size;
  };
  uchar* take(size_t size) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (size_t i = free_.size(); i-- > 0;)
      if (free_[i].size == size) {
        uchar* d = free_[i].data;
        free_.erase(free_.begin() + static_cast<std::ptrdiff_t>(i));
        kept_ -= size;
        return d;
      }
    return nullptr;
  }
  void give(uchar* data, size_t size) const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (kept_ + size <= kKeepBytes) {
        free_.push_back({data, size});
        kept_ += size;
        return;
      }
    }
    cv::fastFree(data);
  }
  mutable std::mutex mutex_;
  mutable std::vector<Block> free_;
  mutable size_t kept_ = 0;
};

// GCC keeps a loop of float compares scalar unless it may assume they raise no floating-point
// exception (they cannot here: every value is finite); clang vectorises these loops as they are.
#if defined(__GNUC__) && !defined(__clang__)
#define NEURODYN_VECTOR_COMPARES __attribute__((optimize("no-trapping-math")))
#else
#define NEURODYN_VECTOR_COMPARES
#endif

// The edge orientation [0, 180) of a gradient angle [0, 360) degrees, or kNoFeature where the
// magnitude is below threshold (a loop the compiler can vectorise).
NEURODYN_VECTOR_COMPARES void orientationRow(const float* __restrict mag, const float* __restrict ang, float thr, int n,
                    float* __restrict out) {
  for (int x = 0; x < n; ++x) {
    // The edge runs perpendicular to the gradient; an edge has no sign, so fold onto [0, 180):
    // a in [90, 450) less 180 once or twice (both subtractions are exact). Written without
    // short-circuits, so that the compiler turns the loop into vector compares and blends.
    const float a = ang[x] + 90.0f;
    float folded = a - 180.0f * static_cast<float>(a >= 180.0f);
    folded -= 180.0f * static_cast<float>(folded >= 180.0f);
    const bool edge = (mag[x] >= thr) & (mag[x] != 0.0f);
    out[x] = edge ? folded : kNoFeature;
  }
}

// Hue [0, 360) where saturation and value suffice, else kNoFeature, from a row of interleaved H, S, V.
NEURODYN_VECTOR_COMPARES void hueRow(const float* __restrict hsv, float min_s, float min_v, int n, float* __restrict out) {
  for (int x = 0; x < n; ++x) {
    const float h = hsv[3 * x], s = hsv[3 * x + 1], v = hsv[3 * x + 2];
    const float hue = h - 360.0f * static_cast<float>(h >= 360.0f);
    const bool enough = (s >= min_s) & (v >= min_v);
    out[x] = enough ? hue : kNoFeature;
  }
}

// One channel's edge magnitude and orientation maps (steerableBasis, its magnitude() and
// orientation(), in fewer passes): the vertical derivative's sign is folded into its kernel.
void edgeMaps(const cv::Mat1f& channel, const cv::Mat1f& g, const cv::Mat1f& d, const cv::Mat1f& minus_d,
              double threshold, cv::Mat1f& magnitude, cv::Mat1f& orientation) {
  cv::Mat1f dx, dy, angle;
  dx.allocator = dy.allocator = angle.allocator = mapAllocator();
  cv::sepFilter2D(channel, dx, CV_32F, d, g, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::sepFilter2D(channel, dy, CV_32F, g, minus_d, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::cartToPolar(dx, dy, magnitude, angle, true);
  orientation.create(channel.size());
  const float thr = static_cast<float>(threshold);
  for (int y = 0; y < channel.rows; ++y) orientationRow(magnitude[y], angle[y], thr, channel.cols, orientation[y]);
}

}  // namespace

cv::Mat1b seenMapMask(const cv::Mat1b& seen, const FeatureMaps& maps, const FeatureParams& params) {
  if (seen.size() != maps.input_size) throw Error("seenMapMask: the mask is not of the input image's size");
  cv::Mat1b small;
  // A map pixel counts as seen only where every input pixel it averages is.
  cv::resize(seen != 0, small, maps.size(), 0, 0, cv::INTER_AREA);
  cv::Mat1b out = small == 255;
  const int r = static_cast<int>(std::ceil(3.0 * params.filter_sigma)) + params.shape_pool / 2 + 1;
  // The image's own edges are no border of the picture: outside the image counts as seen.
  cv::erode(out, out, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}), {-1, -1}, 1,
            cv::BORDER_CONSTANT, cv::Scalar(255));
  return out;
}

FeatureMaps maskedMaps(const FeatureMaps& maps, const cv::Mat1b& keep) {
  if (keep.size() != maps.size()) throw Error("maskedMaps: the mask is not of the maps' size");
  FeatureMaps out = maps;
  // The mask's runs, once for all maps: per row, the ends of its alternately cut and kept runs, the
  // first one cut (and empty where the row begins kept). A back-projection mask is one kept run a row.
  std::vector<int> ends, row_start(keep.rows + 1, 0);
  for (int y = 0; y < keep.rows; ++y) {
    const uchar* m = keep[y];
    bool kept = false;
    for (int x = 0; x < keep.cols; ++x)
      if ((m[x] != 0) != kept) {
        ends.push_back(x);
        kept = !kept;
      }
    ends.push_back(keep.cols);
    row_start[y + 1] = static_cast<int>(ends.size());
  }
  // The map where the mask lets it through, `none` elsewhere: run by run, a copy or a fill.
  auto apply = [&](const cv::Mat1f& in, float none) {
    if (in.empty()) return in;
    cv::Mat1f o;
    o.allocator = mapAllocator();
    o.create(in.size());
    for (int y = 0; y < in.rows; ++y) {
      const float* a = in[y];
      float* b = o[y];
      int x = 0;
      bool kept = false;
      for (int k = row_start[y]; k < row_start[y + 1]; ++k, kept = !kept) {
        const int e = ends[k];
        if (kept) std::copy(a + x, a + e, b + x);
        else std::fill(b + x, b + e, none);
        x = e;
      }
    }
    return o;
  };
  out.hue = apply(maps.hue, kNoFeature);
  for (int c = 0; c < 3; ++c) out.orientation[c] = apply(maps.orientation[c], kNoFeature);
  out.shape = apply(maps.shape, 0.0f);
  return out;
}

cv::MatAllocator* mapAllocator() {
  static RecyclingAllocator* const allocator = new RecyclingAllocator;  // outlives every map
  return allocator;
}

SteerableBasis steerableBasis(const cv::Mat1f& channel, double sigma) {
  cv::Mat1f g, d;
  derivativeKernels(sigma, g, d);
  SteerableBasis b;
  cv::sepFilter2D(channel, b.dx, CV_32F, d, g, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::Mat1f dy_down;
  cv::sepFilter2D(channel, dy_down, CV_32F, g, d, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  b.dy = -dy_down;  // image rows grow downwards; the display convention counts upwards
  return b;
}

cv::Mat1f SteerableBasis::steer(double theta_deg) const {
  const double t = theta_deg * CV_PI / 180.0;
  cv::Mat1f r = static_cast<float>(std::cos(t)) * dx + static_cast<float>(std::sin(t)) * dy;
  return r;
}

cv::Mat1f SteerableBasis::magnitude() const {
  cv::Mat1f m;
  cv::magnitude(dx, dy, m);
  return m;
}

cv::Mat1f SteerableBasis::orientation(double threshold) const {
  // cartToPolar is OpenCV's vectorised atan2 (about 0.3 degrees accurate, far below a bin's 15).
  cv::Mat1f mag, ang;
  cv::cartToPolar(dx, dy, mag, ang, true);
  cv::Mat1f out(dx.size());
  const float thr = static_cast<float>(threshold);
  for (int y = 0; y < dx.rows; ++y) {
    const float* m = mag[y];
    const float* g = ang[y];
    float* o = out[y];
    for (int x = 0; x < dx.cols; ++x) {
      if (m[x] < thr || m[x] == 0.0f) {
        o[x] = kNoFeature;
        continue;
      }
      // The edge runs perpendicular to the gradient; an edge has no sign, so fold onto [0, 180).
      float a = g[x] + 90.0f;
      while (a >= 180.0f) a -= 180.0f;
      if (a < 0.0f) a = 0.0f;
      o[x] = a;
    }
  }
  return out;
}

double wrapDegrees(double a) {
  a = std::fmod(a, 360.0);
  if (a <= -180.0) a += 360.0;
  if (a > 180.0) a -= 360.0;
  return a;
}

cv::Point2d FeatureMaps::toMap(cv::Point2d p) const {
  return {(p.x + 0.5) / scale_x - 0.5, (p.y + 0.5) / scale_y - 0.5};
}

cv::Point2d FeatureMaps::toImage(cv::Point2d p) const {
  return {(p.x + 0.5) * scale_x - 0.5, (p.y + 0.5) * scale_y - 0.5};
}

FeatureMaps computeFeatures(const cv::Mat& image, const FeatureParams& params) {
  if (image.empty()) throw Error("computeFeatures: the image is empty");
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1))
    throw Error("computeFeatures: expected an 8-bit BGR or mono image, got type " +
                cv::typeToString(image.type()));
  const int mw = static_cast<int>(std::lround(image.cols / static_cast<double>(params.downsample)));
  const int mh = static_cast<int>(std::lround(image.rows / static_cast<double>(params.downsample)));
  if (mw < kMinMapSide || mh < kMinMapSide)
    throw Error("computeFeatures: image of " + std::to_string(image.cols) + " x " +
                std::to_string(image.rows) + " px is too small for downsample " +
                std::to_string(params.downsample));

  static std::atomic<std::uint64_t> next_id{1};
  FeatureMaps maps;
  maps.id = next_id++;
  maps.input_size = image.size();
  maps.scale_x = image.cols / static_cast<double>(mw);
  maps.scale_y = image.rows / static_cast<double>(mh);
  maps.colour = image.channels() == 3;

  // Every map and temporary comes from mapAllocator(): a stream of frames reuses the blocks of the
  // frames before instead of faulting in fresh pages for each.
  cv::MatAllocator* const pool = mapAllocator();
  auto pooled = [pool](std::initializer_list<cv::Mat*> mats) {
    for (cv::Mat* m : mats) m->allocator = pool;
  };
  pooled({&maps.hue, &maps.shape});
  for (int c = 0; c < 3; ++c) pooled({&maps.orientation[c], &maps.magnitude[c]});
  cv::Mat small, smallf;
  pooled({&small, &smallf});
  if (mw == image.cols && mh == image.rows)
    small = image;
  else
    cv::resize(image, small, cv::Size(mw, mh), 0, 0, cv::INTER_AREA);
  small.convertTo(smallf, CV_32F, 1.0 / 255.0);

  cv::Mat1f g, d;
  derivativeKernels(params.filter_sigma, g, d);
  const cv::Mat1f minus_d = -d;  // image rows grow downwards; the display convention counts upwards
  const cv::Size size(mw, mh);
  if (maps.colour) {
    cv::Mat ycrcb;
    std::array<cv::Mat, 3> planes;
    pooled({&ycrcb, &planes[0], &planes[1], &planes[2]});
    cv::cvtColor(smallf, ycrcb, cv::COLOR_BGR2YCrCb);
    cv::split(ycrcb, planes.data());
    for (int c = 0; c < 3; ++c) maps.intensity[c] = cv::Mat1f(planes[c]);
    // Hue and the three channels' edges are independent: one task each (cv::setNumThreads decides
    // how many run at once).
    cv::parallel_for_(cv::Range(0, 4), [&](const cv::Range& r) {
      for (int task = r.start; task < r.end; ++task) {
        if (task == 0) {
          // Hue: OpenCV's float HSV gives H in [0, 360) degrees, S and V in [0, 1].
          // The hue map is read from the interleaved HSV image (no split into planes).
          cv::Mat hsv;
          pooled({&hsv});
          cv::cvtColor(smallf, hsv, cv::COLOR_BGR2HSV);
          maps.hue.create(size);
          const float min_s = static_cast<float>(params.hue_min_saturation);
          const float min_v = static_cast<float>(params.hue_min_value);
          for (int y = 0; y < mh; ++y) hueRow(hsv.ptr<float>(y), min_s, min_v, mw, maps.hue[y]);
        } else {
          const int c = task - 1;
          edgeMaps(cv::Mat1f(planes[c]), g, d, minus_d, c == 0 ? params.edge_threshold_y : params.edge_threshold_c,
                   maps.magnitude[c], maps.orientation[c]);
        }
      }
    });
  } else {
    maps.hue.create(size);
    maps.hue.setTo(kNoFeature);
    edgeMaps(cv::Mat1f(smallf), g, d, minus_d, params.edge_threshold_y, maps.magnitude[0], maps.orientation[0]);
    maps.intensity[0] = cv::Mat1f(smallf);
    for (int c = 1; c < 3; ++c) {
      maps.orientation[c].create(size);
      maps.orientation[c].setTo(kNoFeature);
      maps.magnitude[c].create(size);
      maps.magnitude[c].setTo(0.0f);
    }
  }
  // Shape: max-pooling of the black/white edge magnitude (a max filter at map resolution; the
  // receptive-field grid samples it).
  const cv::Mat kernel =
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(params.shape_pool, params.shape_pool));
  cv::dilate(maps.magnitude[0], maps.shape, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar(0));
  return maps;
}

}  // namespace neurodyn
