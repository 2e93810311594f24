#include "neurodyn/core/features.h"

#include <atomic>
#include <cmath>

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

}  // namespace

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

  cv::Mat small, smallf;
  if (mw == image.cols && mh == image.rows)
    small = image;
  else
    cv::resize(image, small, cv::Size(mw, mh), 0, 0, cv::INTER_AREA);
  small.convertTo(smallf, CV_32F, 1.0 / 255.0);

  const cv::Size size(mw, mh);
  if (maps.colour) {
    // Hue: OpenCV's float HSV gives H in [0, 360) degrees, S and V in [0, 1].
    cv::Mat hsv;
    cv::cvtColor(smallf, hsv, cv::COLOR_BGR2HSV);
    maps.hue.create(size);
    for (int y = 0; y < mh; ++y) {
      const cv::Vec3f* px = hsv.ptr<cv::Vec3f>(y);
      float* out = maps.hue[y];
      for (int x = 0; x < mw; ++x) {
        const bool has_hue =
            px[x][1] >= params.hue_min_saturation && px[x][2] >= params.hue_min_value;
        float h = px[x][0];
        if (h >= 360.0f) h -= 360.0f;
        out[x] = has_hue ? h : kNoFeature;
      }
    }
    cv::Mat ycrcb;
    cv::cvtColor(smallf, ycrcb, cv::COLOR_BGR2YCrCb);
    std::array<cv::Mat1f, 3> planes;
    cv::split(ycrcb, planes.data());
    for (int c = 0; c < 3; ++c) {
      const SteerableBasis b = steerableBasis(planes[c], params.filter_sigma);
      const double thr = c == 0 ? params.edge_threshold_y : params.edge_threshold_c;
      maps.orientation[c] = b.orientation(thr);
      maps.magnitude[c] = b.magnitude();
    }
  } else {
    maps.hue = cv::Mat1f(size, kNoFeature);
    const SteerableBasis b = steerableBasis(cv::Mat1f(smallf), params.filter_sigma);
    maps.orientation[0] = b.orientation(params.edge_threshold_y);
    maps.magnitude[0] = b.magnitude();
    for (int c = 1; c < 3; ++c) {
      maps.orientation[c] = cv::Mat1f(size, kNoFeature);
      maps.magnitude[c] = cv::Mat1f::zeros(size);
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
