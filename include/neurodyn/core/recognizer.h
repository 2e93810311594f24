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
#include "neurodyn/core/refine.h"

namespace neurodyn {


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
  double scale = 1;             ///< the object's size relative to the learned view's [ratio]
  bool shift_peak = false, rotation_peak = false;
  std::vector<double> activations;  ///< pattern read-out weight of every memory entry
};

class Recognizer {
public:
  explicit Recognizer(const Params& params);

  /// Back to resting level (the memory is untouched; the target stays).
  void reset();
  /// Top-down selection (paper II-E: the backward pathway predicts what is looked for): from now on
  /// only the views labelled `label` take part in the backward pathway, the rotation estimate and
  /// the pattern match, so the fields settle on that object even among other known ones. An empty
  /// label looks for any learned object. The fields return to rest. Throws neurodyn::Error when no
  /// view of `memory` has that label (nothing changes then).
  void setTarget(const std::string& label, const Memory& memory);
  /// An additive bias on the fused shift input (grid rows x cols, the shift field's size), applied
  /// after normalisation in every step from now on: negative where places are to be left alone
  /// (inhibition of return), positive where attention is drawn. An empty matrix removes it. A bias of
  /// another size than the input's grid is ignored.
  void setShiftBias(const cv::Mat1f& bias) { shift_bias_ = bias.clone(); }
  const cv::Mat1f& shiftBias() const { return shift_bias_; }
  /// The label looked for ("" for any).
  const std::string& target() const { return target_; }
  /// One iteration of the loop on this input. Throws neurodyn::Error for an empty memory or another
  /// layout, or a dt that is not a positive number.
  Estimate step(const FeatureMaps& maps, const Memory& memory, double dt);

  const TwoLayerField* shiftField() const { return shift_.get(); }
  const TwoLayerField& rotationField() const { return rotation_; }
  /// The size field over log size (match.scale_steps cells, 1 / scale_range .. scale_range).
  const TwoLayerField& scaleField() const { return scale_; }
  const NeuronAssembly& neurons() const { return neurons_; }
  /// The fused, normalised inputs of the last step: shift (grid rows x cols), rotation (1 x steps),
  /// pattern match (one per memory entry).
  const cv::Mat1f& shiftInput() const { return shift_input_; }
  const cv::Mat1f& rotationInput() const { return rotation_input_; }
  const cv::Mat1f& scaleInput() const { return scale_input_; }
  const std::vector<double>& patternInput() const { return pattern_input_; }
  /// The back-projection mask of the current decision, applied in the next step (map resolution;
  /// empty while undecided).
  const cv::Mat1b& mask() const { return mask_; }
  const Params& params() const { return params_; }
  const DynamicsParams& dynamics() const { return dyn_; }

private:
  cv::Mat1b backprojectionMask(const View& view, cv::Size map_size) const;

  Params params_;
  DynamicsParams dyn_;
  std::string target_;
  MemoryBank bank_;
  std::unique_ptr<TwoLayerField> shift_;  // sized by the input's grid, made on first use
  TwoLayerField rotation_;
  TwoLayerField scale_;
  double scale_est_ = 1.0;       // last size estimate [ratio to the learned size]
  NeuronAssembly neurons_;
  int iteration_ = 0;
  int last_winner_ = -1, stable_ = 0, decided_at_ = -1;
  bool decided_ = false;
  cv::Point2d grid_pos_;         // last estimate, in grid cells
  double angle_ = 0;             // last rotation estimate [deg]
  cv::Mat1b mask_;
  int mask_view_ = -1;           // the view, position [cells] and angle [deg] the mask was drawn for
  cv::Point2d mask_pos_;
  double mask_angle_ = 0;
  cv::Mat1f shift_input_, rotation_input_, scale_input_;
  cv::Mat1f shift_bias_;
  std::vector<double> pattern_input_;
  // The input's grid and bank, kept while the same feature maps and mask come again (a still image,
  // or several iterations per video frame): recomputed only when the maps or the mask change.
  std::uint64_t grid_source_ = 0;
  cv::Mat1b grid_mask_;
  std::unique_ptr<GridFeatures> grid_;
  std::unique_ptr<InputBank> input_;
  // The grid's per-cell histogram pieces (cellHistograms; positions x feature bins per channel), for
  // the pattern match on each view's extent; empty when that is off.
  std::array<RowMatrix, kHistogramChannels> cell_hist_;
  // The grid's colour layout (sampleLayoutGrid: Y, Cr, Cb per grid cell, Y times layout_y_weight);
  // empty when the layout is off or the maps carry no intensities.
  std::array<cv::Mat1f, 3> layout_grid_;
  cv::Mat1f layout_rarity_;  // colourRarity of layout_grid_ (empty: every fit counts fully)
  // The grid's hue pieces (cellHistograms of the hue map: positions x hue bins), their sum and the map's
  // pixel count, for the pattern match's hue weights (empty: off).
  RowMatrix hue_cells_;
  Eigen::RowVectorXf hue_total_;
  float hue_pixels_ = 0;
  RowMatrix window_gauss_;  // template cells^2 x extents: the fields' Gaussian at each cell's centre
  // The last precise read-out (refine.h) and what it was made from: maps, view, angle.
  struct {
    std::uint64_t maps = 0;
    int view = -1;
    double angle = 0;
    Refinement result;
  } refined_;
  const Memory* memory_ = nullptr;
  std::uint64_t memory_revision_ = 0;
  std::uint64_t grid_serial_ = 0;  // counts the grids made
  // Looking for a target: per view of it, the input's correlation with the view at every turn
  // (positions x rotations, channel weights applied), for grid grid_serial_; and the input's energy.
  std::vector<Eigen::MatrixXf> target_corr_;
  // The colour layout's part of it, per view, at the view's best searched turn (positions,
  // unweighted; empty: none), for the pattern match while the turn is searched.
  std::vector<Eigen::VectorXf> layout_best_;
  Eigen::VectorXf target_input_energy_;
  // The grid's windows and their squares as matrix rows (InputBank::patchMatrix) for that search,
  // made with its correlations and kept as storage for the next grid's.
  RowMatrix search_patches_, search_patches_sq_;
  std::uint64_t target_cache_serial_ = 0, target_cache_revision_ = 0;
  int target_cache_stride_ = 0;
  std::string target_cache_label_;
};

}  // namespace neurodyn
