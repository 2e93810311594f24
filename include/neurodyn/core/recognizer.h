// neurodyn core: the recurrent loop of pattern superposition (paper II-B, II-D, II-E, II-F).
//
// Each step() is one iteration on the current input:
//   backward pathway  b  = sum_l w^p_l m_l                  (eq. 2), turned by the rotation estimate,
//                     C^s(x, y) = b' . h(x, y)               (eq. 5) for every channel and shift;
//   forward pathway   f  = sum_xy W^s_xy h(x, y)             (eq. 3),
//                     C^r(r) = f . (sum_l w^p_l turn(m_l, r)) for every rotation (the cascade, II-D),
//                     c^p_l = -|f - sum_r W^r_r turn(m_l, r)| (eq. 4) for every memory entry;
//   each made mean-free, fused with its weights (eq. 6, 12), normalised to |s| <= 1, and fed to the
//   shift field (2-D, on the receptive-field grid), the rotation field (1-D, periodic over 360 degrees)
//   and the pattern neurons; their read-outs (eq. 10, 11, 15 to 17) weight the next iteration.
// Once a decision has formed, the winner's shape, placed at the estimated shift and rotation, masks
// the input (back-projection, II-F).
//
// The state persists between calls, so a video stream is tracked; reset() returns to rest. dt is
// always passed in.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/bank.h"
#include "neurodyn/core/dynamics.h"
#include "neurodyn/core/features.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"

namespace neurodyn {

struct DynamicsParams {
  DynamicsParams() { shift.layer2.tau = 0.15; }  // a quicker shift field keeps up with motion
  TwoLayerFieldParams shift;
  TwoLayerFieldParams rotation;
  NeuronParams pattern;
  /// Fusion weights of the shift estimate, paper equation (6): hue, y, cr, cb, shape. With receptive
  /// fields as wide as the object, a histogram barely changes while the field slides over the object,
  /// so the shape channel carries the position; the histograms keep the peak on the right object.
  std::array<double, kChannels> gamma_shift{{5.0, 20.0, 0.0, 0.0, 100.0}};
  /// Fusion weights of the rotation estimate (hue carries no rotation): hue, y, cr, cb, shape.
  std::array<double, kChannels> gamma_rotation{{0.0, 100.0, 0.0, 0.0, 1000.0}};
  /// The shift input is b'.h(x, y) - shift_energy * |h(x, y)|^2 (eq. 5 with an energy term): 0 is
  /// the paper's pure correlation, which favours places with more features; 0.5 makes it the negative
  /// squared distance up to a constant, which is largest where the memory sits exactly. It is scaled
  /// by how selective the pattern match already is (0 while all memories weigh alike).
  double shift_energy = 0.5;
  /// Gate the rotation field's input by the shift field's peak detector (shift, then rotation).
  bool rotation_after_shift = true;
  /// A decision needs the same winner for this many iterations in a row.
  int decision_iterations = 3;
  /// Iterations on one still image before evaluate gives up (undecided).
  int max_iterations = 60;
  /// Time step for still images and fixed-rate simulation [s].
  double dt = 0.04;
  /// Back-projection: template cells above this fraction of the template's maximum are the object.
  double backprojection_threshold = 0.25;
  /// The mask is grown by this margin [map px].
  int backprojection_margin = 6;
  bool backprojection = true;
};

/// What one iteration reads out.
struct Estimate {
  int iteration = 0;            ///< iterations since reset()
  bool decided = false;         ///< all second layers hold a peak and the winner is stable
  int decided_at = -1;          ///< the iteration at which the current decision formed
  int view = -1;                ///< the strongest memory entry (layer 2 if it has a winner, else 1)
  std::string label;
  double confidence = 0;        ///< its share of the pattern read-out, 0..1
  cv::Point2d position;         ///< the object's centre in the input image [px]
  double angle_deg = 0;         ///< (-180, 180], ccw as displayed, relative to the canonical view
  bool shift_peak = false, rotation_peak = false;
  std::vector<double> activations;  ///< pattern read-out weight of every memory entry
};

class Recognizer {
public:
  Recognizer(const Params& params, const DynamicsParams& dynamics = DynamicsParams());

  /// Back to resting level (the memory is untouched).
  void reset();
  /// One iteration of the loop on this input. Throws neurodyn::Error for an empty memory or another
  /// layout, or a dt that is not a positive number.
  Estimate step(const FeatureMaps& maps, const Memory& memory, double dt);

  const TwoLayerField* shiftField() const { return shift_.get(); }
  const TwoLayerField& rotationField() const { return rotation_; }
  const NeuronAssembly& neurons() const { return neurons_; }
  /// The back-projection mask of the current decision, applied in the next step (map resolution;
  /// empty while undecided).
  const cv::Mat1b& mask() const { return mask_; }
  const Params& params() const { return params_; }
  const DynamicsParams& dynamics() const { return dyn_; }

private:
  cv::Mat1b backprojectionMask(const View& view, cv::Size map_size) const;

  Params params_;
  DynamicsParams dyn_;
  MemoryBank bank_;
  std::unique_ptr<TwoLayerField> shift_;  // sized by the input's grid, made on first use
  TwoLayerField rotation_;
  NeuronAssembly neurons_;
  int iteration_ = 0;
  int last_winner_ = -1, stable_ = 0, decided_at_ = -1;
  bool decided_ = false;
  cv::Point2d grid_pos_;         // last estimate, in grid cells
  double angle_ = 0;             // last rotation estimate [deg]
  cv::Mat1b mask_;
  // The unmasked input's grid, kept while the same feature maps come again (a still image, or
  // several iterations per video frame): recomputed only when the maps or the mask change.
  std::uint64_t grid_source_ = 0;
  std::unique_ptr<GridFeatures> grid_;
  const Memory* memory_ = nullptr;
  std::uint64_t memory_revision_ = 0;
};

}  // namespace neurodyn
