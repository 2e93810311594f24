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

namespace neurodyn {

/// Logistic output sigma(u) = 1 / (1 + exp(-beta u)).
inline double sigmoid(double u, double beta) { return 1.0 / (1.0 + std::exp(-beta * u)); }
cv::Mat1f sigmoid(const cv::Mat1f& u, double beta);

struct FieldParams {
  double tau = 0.1;          ///< time scale [s]
  double h = -3.0;           ///< resting level
  double beta = 4.0;         ///< sigmoid steepness
  double c_exc = 1.0;        ///< local excitation strength
  double sigma_exc = 1.0;    ///< local excitation width [field cells]
  double c_inh = 0.5;        ///< broader inhibition strength
  double sigma_inh = 3.0;    ///< inhibition width [field cells]
  double c_glob = 0.0;       ///< global inhibition per unit of summed output
};

/// The lateral kernel, normalised so that each Gaussian sums to its strength: (2 r + 1) cells per axis.
cv::Mat1f lateralKernel1d(const FieldParams& p, int radius);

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

/// A discrete peak detector (paper equation 9): tau dp/dt = -p + h + gain * sum(sigma(u)).
struct PeakDetectorParams {
  double tau = 0.05;    ///< [s]
  double h = -1.0;      ///< resting level: a summed output above |h| / gain makes a peak
  double gain = 1.0;
  double beta = 4.0;
};

struct TwoLayerFieldParams {
  /// Input-driven, weak interaction: self-sustained once supra-threshold, but not alone.
  FieldParams layer1{0.1, -3.0, 4.0, 2.0, 1.0, 1.0, 3.0, 0.0};
  /// Interaction-dominated, slower, strong competition: a single peak survives.
  FieldParams layer2{0.2, -2.0, 4.0, 8.0, 1.0, 1.0, 6.0, 0.15};
  double input_gain = 4.0;       ///< the first layer's input is input_gain * s (s normalised to |s| <= 1)
  double feed_gain = 10.0;       ///< layer 2 input: feed_gain * smoothed sigma(u1) (smoothing sums to 1)
  double feed_sigma = 1.0;       ///< Gaussian smoothing of layer 1's output [field cells]
  PeakDetectorParams peak;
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
  /// Where the read-out peaks: the weighted centroid of the supra-threshold cells connected to the
  /// maximum of the read-out layer (sub-cell precision; periodic fields wrap). Coordinates in cells.
  cv::Point2d peakLocation() const;

private:
  TwoLayerFieldParams params_;
  bool periodic_;
  Field l1_, l2_;
  double p_;
};

/// Two layers of discrete dynamic neurons, one per memory entry (paper equations 13 to 17).
struct NeuronParams {
  double tau1 = 0.1, tau2 = 0.15;  ///< [s]
  double h = -6.0;                 ///< resting level of both layers: off even with full input
  double boost = 4.0;              ///< h_boost: added once the rotation field has its peak
  double beta = 1.5;               ///< graded outputs, so that layer 2 sees input differences
  double input_gain = 4.0;         ///< layer 1 input: input_gain * s (s normalised to max 1)
  double exc1 = 1.0, inh1 = 0.5;   ///< layer 1: self-excitation, mutual inhibition
  double feed_gain = 4.0;          ///< layer 2 input: feed_gain * sigma(u1)
  double exc2 = 2.0, inh2 = 3.0;   ///< layer 2: winner-take-all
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
