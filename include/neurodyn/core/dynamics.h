// neurodyn core: dynamic neural fields and dynamic neurons (paper section II-E), as reusable parts.
//
// Each part holds its parameters and state and advances by one Euler step given dt; it never reads a
// clock. The field equation (paper equation 7):
//
//   tau du/dt = -u + h + s + [w * sigma(u)] - c_glob * sum(sigma(u))
//
// with a lateral kernel w of local excitation and broader inhibition (two Gaussians), built once from
// the parameters. A field is 1-D or 2-D; a 1-D field can be periodic (the rotation field).
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/params.h"

namespace neurodyn {

/// Logistic output sigma(u) = 1 / (1 + exp(-beta u)).
inline double sigmoid(double u, double beta) { return 1.0 / (1.0 + std::exp(-beta * u)); }
cv::Mat1f sigmoid(const cv::Mat1f& u, double beta);



class Field {
public:
  /// A field of size (cols x rows); rows == 1 makes it 1-D. `periodic` wraps a 1-D field.
  Field(cv::Size size, const FieldParams& params, bool periodic = false);
  /// Back to the resting level.
  void reset();
  /// One Euler step of equation (7) with input s (same size as the field) and dt [s].
  void step(const cv::Mat1f& input, double dt);
  const cv::Mat1f& activation() const { return u_; }
  cv::Mat1f output() const { return sigmoid(u_, params_.beta); }
  const FieldParams& params() const { return params_; }
  cv::Size size() const { return u_.size(); }
  bool periodic() const { return periodic_; }
  /// The lateral interaction of an output pattern (kernel convolution), exposed for tests.
  cv::Mat1f lateral(const cv::Mat1f& output) const;

private:
  FieldParams params_;
  bool periodic_;
  cv::Mat1f u_;
  cv::Mat1f kx_, ky_;       // separable parts of each Gaussian: excitation and inhibition
  cv::Mat1f kx_inh_, ky_inh_;
};



/// Two-layer field with peak detector and read-out switch (paper equations 7 to 11).
class TwoLayerField {
public:
  TwoLayerField(cv::Size size, const TwoLayerFieldParams& params, bool periodic = false);
  void reset();
  /// One Euler step of both layers and the detector; `input` is the fused, normalised input.
  void step(const cv::Mat1f& input, double dt);
  /// sigma(u_peak): 0 while layer 2 holds no peak, near 1 once it does.
  double peakOutput() const { return sigmoid(p_, params_.peak.beta); }
  bool hasPeak() const { return peakOutput() > 0.5; }
  /// Equations (10, 11): (1 - sigma(p)) sigma(u1) + sigma(p) sigma(u2), L1-normalised.
  cv::Mat1f readout() const;
  const Field& layer1() const { return l1_; }
  const Field& layer2() const { return l2_; }
  cv::Size size() const { return l1_.size(); }
  /// Where the read-out peaks: the maximum of the read-out layer's activation, with a parabolic
  /// sub-cell offset along each axis (periodic fields wrap). Coordinates in cells.
  cv::Point2d peakLocation() const;

private:
  TwoLayerFieldParams params_;
  bool periodic_;
  Field l1_, l2_;
  double p_;
};


class NeuronAssembly {
public:
  explicit NeuronAssembly(const NeuronParams& params, int count = 0);
  void resize(int count);  ///< resets
  void reset();
  /// One Euler step. `boost` in [0, 1] gates h_boost (sigma of the rotation field's peak detector).
  void step(const std::vector<double>& input, double boost, double dt);
  int size() const { return static_cast<int>(u1_.size()); }
  const std::vector<double>& layer1() const { return u1_; }
  const std::vector<double>& layer2() const { return u2_; }
  /// Equations (15 to 17): the read-out weights w^p, L1-normalised.
  std::vector<double> readout() const;
  /// sigma(max u2): the read-out switch of equations (15, 16), 0 until layer 2 has a winner.
  double switchOutput() const;
  /// Index of the most active layer-2 neuron, or -1 while none is above threshold.
  int winner() const;

private:
  NeuronParams params_;
  std::vector<double> u1_, u2_;
};

}  // namespace neurodyn
