#include "neurodyn/core/dynamics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/bank.h"  // parabolicOffset
#include "neurodyn/core/error.h"

namespace neurodyn {

namespace {

cv::Mat1f gaussian1d(double sigma, int radius) {
  cv::Mat1f k(1, 2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    const double v = sigma > 0 ? std::exp(-0.5 * i * i / (sigma * sigma)) : (i == 0 ? 1.0 : 0.0);
    k(i + radius) = static_cast<float>(v);
    sum += v;
  }
  return k / sum;
}

int radiusFor(double sigma, int cells, bool periodic) {
  int r = static_cast<int>(std::ceil(3.0 * sigma));
  if (periodic) r = std::min(r, (cells - 1) / 2);
  return std::max(0, r);
}

// Circular convolution of a 1-D row with a centred kernel.
cv::Mat1f circularConvolve(const cv::Mat1f& row, const cv::Mat1f& k) {
  const int n = row.cols, r = k.cols / 2;
  cv::Mat1f out(1, n, 0.0f);
  for (int i = 0; i < n; ++i) {
    double s = 0;
    for (int j = -r; j <= r; ++j) s += k(j + r) * row(((i + j) % n + n) % n);
    out(i) = static_cast<float>(s);
  }
  return out;
}

// Gaussian smoothing of a field's output, wrapping a periodic field, zero beyond a bounded one.
cv::Mat1f smooth(const cv::Mat1f& m, double sigma, bool periodic) {
  const cv::Mat1f kx = gaussian1d(sigma, radiusFor(sigma, m.cols, periodic));
  if (periodic) return circularConvolve(m, kx);
  const cv::Mat1f ky = m.rows > 1 ? gaussian1d(sigma, radiusFor(sigma, m.rows, false)) : cv::Mat1f(1, 1, 1.0f);
  cv::Mat1f out;
  cv::sepFilter2D(m, out, CV_32F, kx, ky, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  return out;
}

}  // namespace

cv::Mat1f sigmoid(const cv::Mat1f& u, double beta) {
  cv::Mat1f e;
  cv::exp(-beta * u, e);
  cv::Mat1f out = 1.0 / (1.0 + e);
  return out;
}

Field::Field(cv::Size size, const FieldParams& params, bool periodic)
    : params_(params), periodic_(periodic) {
  if (size.width < 1 || size.height < 1) throw Error("Field: empty size");
  if (periodic && size.height != 1) throw Error("Field: only a 1-D field can be periodic");
  if (params.tau <= 0) throw Error("Field: tau must be > 0");
  u_.create(size);
  const int rex = radiusFor(params.sigma_exc, size.width, periodic);
  const int rin = radiusFor(params.sigma_inh, size.width, periodic);
  kx_ = gaussian1d(params.sigma_exc, rex) * params.c_exc;
  kx_inh_ = gaussian1d(params.sigma_inh, rin) * params.c_inh;
  if (size.height > 1) {
    ky_ = gaussian1d(params.sigma_exc, radiusFor(params.sigma_exc, size.height, false));
    ky_inh_ = gaussian1d(params.sigma_inh, radiusFor(params.sigma_inh, size.height, false));
  } else {
    ky_ = cv::Mat1f(1, 1, 1.0f);
    ky_inh_ = cv::Mat1f(1, 1, 1.0f);
  }
  reset();
}

void Field::reset() { u_.setTo(params_.h); }

cv::Mat1f Field::lateral(const cv::Mat1f& out) const {
  if (periodic_) return circularConvolve(out, kx_) - circularConvolve(out, kx_inh_);
  cv::Mat1f exc, inh;
  cv::sepFilter2D(out, exc, CV_32F, kx_, ky_, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  cv::sepFilter2D(out, inh, CV_32F, kx_inh_, ky_inh_, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  return exc - inh;
}

void Field::step(const cv::Mat1f& input, double dt) {
  if (input.size() != u_.size()) throw Error("Field::step: input of another size than the field");
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("Field::step: dt must be a positive number");
  const cv::Mat1f out = output();
  const double global = params_.c_glob * cv::sum(out)[0];
  cv::Mat1f du = -u_ + params_.h + input + lateral(out) - global;
  u_ += du * (dt / params_.tau);
}

TwoLayerField::TwoLayerField(cv::Size size, const TwoLayerFieldParams& params, bool periodic)
    : params_(params), periodic_(periodic), l1_(size, params.layer1, periodic),
      l2_(size, params.layer2, periodic), p_(params.peak.h) {}

void TwoLayerField::reset() {
  l1_.reset();
  l2_.reset();
  p_ = params_.peak.h;
}

void TwoLayerField::step(const cv::Mat1f& input, double dt) {
  // Both layers and the detector update from the same previous state.
  const cv::Mat1f out1 = l1_.output();
  const double sum2 = cv::sum(l2_.output())[0];
  const cv::Mat1f feed = params_.feed_sigma > 0 ? smooth(out1, params_.feed_sigma, periodic_) : out1;
  l1_.step(input * params_.input_gain, dt);
  l2_.step(feed * params_.feed_gain, dt);
  const auto& pk = params_.peak;
  p_ += (dt / pk.tau) * (-p_ + pk.h + pk.gain * sum2);
}

cv::Mat1f TwoLayerField::readout() const {
  const double s = peakOutput();
  cv::Mat1f w = l1_.output() * (1.0 - s) + l2_.output() * s;
  const double norm = cv::sum(w)[0];
  if (norm > 0) w /= norm;
  return w;
}

cv::Point2d TwoLayerField::peakLocation() const {
  // The maximum of the read-out layer's activation, refined by a parabola through it and its two
  // neighbours along each axis (wrapping a periodic field). The activation, not the output: the
  // sigmoid flattens a peak's top, and the centroid of a flat top follows the region's outline.
  const Field& layer = hasPeak() ? l2_ : l1_;
  const cv::Mat1f& u = layer.activation();
  cv::Point best;
  cv::minMaxLoc(u, nullptr, nullptr, nullptr, &best);
  const int w = u.cols, h = u.rows;
  double dx = 0, dy = 0;
  if (periodic_ && w >= 3)
    dx = parabolicOffset(u(best.y, (best.x + w - 1) % w), u(best), u(best.y, (best.x + 1) % w));
  else if (best.x > 0 && best.x + 1 < w)
    dx = parabolicOffset(u(best.y, best.x - 1), u(best), u(best.y, best.x + 1));
  if (best.y > 0 && best.y + 1 < h) dy = parabolicOffset(u(best.y - 1, best.x), u(best), u(best.y + 1, best.x));
  double x = best.x + dx;
  if (periodic_) x = std::fmod(x + w, static_cast<double>(w));
  return {x, best.y + dy};
}

NeuronAssembly::NeuronAssembly(const NeuronParams& params, int count) : params_(params) {
  resize(count);
}

void NeuronAssembly::resize(int count) {
  u1_.assign(count, params_.h);
  u2_.assign(count, params_.h);
}

void NeuronAssembly::reset() { resize(size()); }

void NeuronAssembly::step(const std::vector<double>& input, double boost, double dt) {
  if (static_cast<int>(input.size()) != size()) throw Error("NeuronAssembly::step: input size");
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("NeuronAssembly::step: dt must be a positive number");
  const int n = size();
  const double b = params_.beta;
  std::vector<double> s1(n), s2(n);
  double sum1 = 0, sum2 = 0;
  for (int l = 0; l < n; ++l) {
    s1[l] = sigmoid(u1_[l], b);
    s2[l] = sigmoid(u2_[l], b);
    sum1 += s1[l];
    sum2 += s2[l];
  }
  const double rest = params_.h + boost * params_.boost;
  for (int l = 0; l < n; ++l) {
    const double du1 = -u1_[l] + rest - params_.inh1 * (sum1 - s1[l]) + params_.exc1 * s1[l] +
                       params_.input_gain * input[l];
    const double du2 = -u2_[l] + rest - params_.inh2 * (sum2 - s2[l]) + params_.exc2 * s2[l] +
                       params_.feed_gain * s1[l];
    u1_[l] += du1 * dt / params_.tau1;
    u2_[l] += du2 * dt / params_.tau2;
  }
}

double NeuronAssembly::switchOutput() const {
  if (u2_.empty()) return 0.0;
  return sigmoid(*std::max_element(u2_.begin(), u2_.end()), params_.beta);
}

std::vector<double> NeuronAssembly::readout() const {
  const int n = size();
  std::vector<double> w(n);
  const double s = switchOutput();
  double norm = 0;
  for (int l = 0; l < n; ++l) {
    w[l] = (1 - s) * sigmoid(u1_[l], params_.beta) + s * sigmoid(u2_[l], params_.beta);
    norm += w[l];
  }
  if (norm > 0)
    for (double& v : w) v /= norm;
  return w;
}

int NeuronAssembly::winner() const {
  if (u2_.empty()) return -1;
  const auto it = std::max_element(u2_.begin(), u2_.end());
  return *it > 0.0 ? static_cast<int>(it - u2_.begin()) : -1;
}

}  // namespace neurodyn
