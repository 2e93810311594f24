// neurodyn core: every tunable of the recogniser, once, with its default and its unit.
//
// config/recognizer.yaml mirrors these structs section by section; loadParams() reads it. A key the
// file leaves out keeps the default written here; a key that is not listed here is an error (a typo
// must not pass silently).
#pragma once
#include <array>
#include <string>
#include <vector>

namespace neurodyn {

/// The five channels of the paper: four histogram channels and the shape template.
enum Channel : int { kHue = 0, kY = 1, kCr = 2, kCb = 3, kShape = 4 };
constexpr int kHistogramChannels = 4;
constexpr int kChannels = 5;
const char* channelName(int channel);

/// Feature maps (paper II-B, II-C).
struct FeatureParams {
  /// Input pixels per feature-map pixel [px/px]. A 128 x 128 image gives the paper's 64 x 64 maps.
  /// A fixed scale, not a fixed map size, so that an object has the same size in the maps whether it
  /// was learned from a small crop or is found in a large camera image.
  int downsample = 2;
  /// Saturation below which a pixel has "no hue" [0..1].
  double hue_min_saturation = 0.08;
  /// Value (brightness) below which a pixel has "no hue" [0..1]: the hue of near-black pixels is noise.
  double hue_min_value = 0.12;
  /// Scale of the steerable first-derivative-of-Gaussian filters [map px].
  double filter_sigma = 1.0;
  /// Edge magnitude below which a pixel has "no edge" on the Y channel [intensity (0..1) per map px].
  double edge_threshold_y = 0.03;
  /// The same for the colour-opponent channels Cr and Cb, whose contrasts are smaller.
  double edge_threshold_c = 0.015;
  /// Side of the max-pooling window that makes the shape map from the Y edge magnitude [map px];
  /// odd, so that the window is centred on its pixel.
  int shape_pool = 5;
};

/// Localised receptive-field histograms (paper II-A, equation 1) and the recognition grid.
struct HistogramParams {
  int hue_bins = 32;          ///< bins over 360 degrees of hue
  int orientation_bins = 12;  ///< bins over 180 degrees of edge orientation (edges are 180-periodic)
  /// Spatial sigmas of the Gaussian receptive fields [map px]. Each extent gives its own histogram at
  /// the same centre and a channel's vector is their concatenation: a wide field holds an object's
  /// colours when it turns in depth, a narrow one keeps where on the object they are.
  std::vector<double> rf_sigmas{24.0};
  double rf_truncate = 3.0;   ///< the Gaussian is cut at this many sigma
  /// How the grid's histograms are computed. true: each map pixel is shared between its four nearest
  /// grid centres, and a recursive Gaussian runs over those sums per feature bin (the cost does not
  /// depend on the field's size; within 0.5 % of equation (1), see receptive_field.h). false:
  /// equation (1) exactly. Fields narrower than two grid steps are always computed exactly.
  bool recursive_grid = true;
  /// Distance between grid centres [map px]; 4 on a 64 x 64 map gives the paper's 16 x 16 grid.
  int grid_step = 4;
  /// Side of the shape template [grid cells]; odd, so that its centre is a cell.
  int shape_cells = 15;
  /// The learned object's extent (View::extent): template cells above this fraction of the template's
  /// maximum, their convex hull grown by extent_margin_cells [grid cells]. Only cells on the object
  /// count in the shape comparisons, so that what lies around an object neither helps nor hurts.
  /// 0: no extent (every cell counts).
  double extent_threshold = 0.25;
  int extent_margin_cells = 1;
};

/// Channel fusion and the feed-forward matcher (the baseline). Channel order: hue, y, cr, cb, shape.
struct MatchParams {
  /// Rotations tried over the full circle [steps per 360 degrees].
  int rotation_steps = 32;
  /// Fusion weights of the shift and rotation estimate, paper equation (6).
  std::array<double, kChannels> gamma_shift{{20.0, 100.0, 0.0, 0.0, 10.0}};
  /// Fusion weights of the pattern match, paper equation (12).
  std::array<double, kChannels> gamma_pattern{{54.0, 32.0, 28.0, 28.0, 10.0}};
  /// Edge magnitude that counts as a full-contrast edge in the shape channel [intensity per map px]:
  /// the shape map is divided by it, so that shape similarities are on the histograms' scale.
  double shape_reference = 0.25;
  /// The winner's pose is refined by the pattern distance within this many grid cells of its
  /// correlation peak [grid cells].
  int pose_refine_cells = 2;
  /// Histograms are compared after raising every bin to this power (0.5: the Hellinger / Bhattacharyya
  /// form, which keeps one large bin from outweighing many small ones; 1: the raw histograms).
  double histogram_power = 0.5;
  /// Memory templates are turned by Gaussian resampling of this sigma [grid cells], which smooths
  /// every angle alike (0: bilinear, sharp at right angles only, so that those are preferred).
  double rotation_blur = 0.6;
  /// Sizes tried relative to the learned one: scale_steps steps evenly spaced in log size from
  /// 1 / scale_range to scale_range (odd, so that the learned size is a step). 1: no size estimate.
  int scale_steps = 1;
  double scale_range = 1.7;
};

// --- Dynamics (paper II-E): fields, peak detectors, neurons, and the recurrent loop --------------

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

/// Two layers of discrete dynamic neurons, one per memory entry (paper equations 13 to 17).
struct NeuronParams {
  double tau1 = 0.1, tau2 = 0.15;  ///< [s]
  double h = -6.0;                 ///< resting level of both layers: off even with full input
  double boost = 4.0;              ///< h_boost: added once the rotation field has its peak
  double beta = 3.0;               ///< steep enough that many sub-threshold neurons do not add up
  double input_gain = 4.0;         ///< layer 1 input: input_gain * s (s normalised to max 1)
  double exc1 = 1.0, inh1 = 0.5;   ///< layer 1: self-excitation, mutual inhibition
  double feed_gain = 4.0;          ///< layer 2 input: feed_gain * sigma(u1)
  double exc2 = 2.0, inh2 = 3.0;   ///< layer 2: winner-take-all
};

struct DynamicsParams {
  DynamicsParams() {
    shift.layer2.tau = 0.15;     // a quicker shift field keeps up with motion
    rotation.layer2.c_glob = 2.0;  // one angle only: the two of an edge's 180-degree ambiguity compete
    scale.layer2.c_glob = 2.0;     // one size only
    // A narrower first shift layer: its supra-threshold region is the object's whole extent, and the
    // second layer settles on that region's middle rather than on the input's maximum.
    shift.layer1.c_exc = 1.0;
    shift.layer1.c_glob = 0.3;
    shift.input_gain = 5.0;
  }
  TwoLayerFieldParams shift;
  TwoLayerFieldParams rotation;
  /// 1-D field over log size (match.scale_steps cells), between shift and rotation in the cascade.
  TwoLayerFieldParams scale;
  NeuronParams pattern;
  /// Fusion weights of the shift estimate, paper equation (6): hue, y, cr, cb, shape. With receptive
  /// fields as wide as the object, a histogram barely changes while the field slides over the object,
  /// so the shape channel carries the position; the histograms keep the peak on the right object.
  std::array<double, kChannels> gamma_shift{{5.0, 20.0, 0.0, 0.0, 100.0}};
  /// Fusion weights of the rotation estimate (hue carries no rotation): hue, y, cr, cb, shape.
  std::array<double, kChannels> gamma_rotation{{0.0, 100.0, 0.0, 0.0, 500.0}};
  /// The shift input is b'.h(x, y) - shift_energy * |h(x, y)|^2 (eq. 5 with an energy term): 0 is
  /// the paper's pure correlation, which favours places with more features; 0.5 makes it the negative
  /// squared distance up to a constant, which is largest where the memory sits exactly. It is scaled
  /// by how selective the pattern match already is (0 while all memories weigh alike).
  double shift_energy = 0.5;
  /// The rotation input is sum_l w_l (f.m_l(r) - rotation_energy * |m_l(r)|^2): 0 is the paper's pure
  /// correlation, which favours rotations at which a turned template keeps more of its cells (its
  /// corners leave the square); 0.5 makes it the negative squared distance up to a constant.
  double rotation_energy = 0.3;
  /// With one object known (or looked for with Recognizer::setTarget), the shift input compares its
  /// prediction turned by every rotation at every place and keeps the best turn, instead of the
  /// prediction turned by the rotation read-out: at rest that read-out is flat, and the object
  /// blurred over every turn matched its own mirror image (a box learned off its visual centre was
  /// read turned by 180 degrees and 25 px off on the very view it was learned from). With several
  /// objects and no target the paper's blend is kept (the cost grows with the views: 2.7 ms per view
  /// per new 640 x 480 frame). false: the blend always (a target still searches every turn).
  bool one_object_turn_search = true;
  /// With several objects known and none looked for, the shift input is each view's own match at its
  /// best turn at every place (the same comparison as the turn search), fused over the views by a soft
  /// maximum weighted by the pattern read-out, until the rotation field holds a peak: evidence per
  /// memory before it is blended. false: the paper's blend from the first iteration.
  bool view_search = false;
  /// Temperature of that soft maximum, in the units of the shift input before normalisation (the
  /// fused squared distances): small values take the best view alone, large ones average the views.
  double view_search_temperature = 2.0;
  /// The view search tries every view_search_stride-th cell of the rotation field (4 of 32: every
  /// 45 degrees; the turned templates are smooth), its cost divided by as much.
  int view_search_stride = 4;
  /// The colour layout (View::layout) in every view's own search (the view search and the turn
  /// search of one object): at each place and turn, the view's template cells that lie on it (its
  /// extent) each add layout_tolerance minus the squared difference of the input's cell colour from
  /// the view's, (y_weight dY)^2 + dCr^2 + dCb^2, times layout_search_gain [shift input units per
  /// intensity^2]. A cell that fits is evidence for the view and one that does not is evidence
  /// against, so that a larger object that fits wholly outscores a small one that fits on a part of
  /// it, and feature-rich clutter fits no view's colours where they lie. 0: off.
  double layout_search_gain = 0.0;
  /// The pattern match's weight of the same layout evidence at the attended place and turn (with
  /// match.gamma_pattern's channels). 0: off.
  double layout_pattern_gain = 0.0;
  /// The rotation input's weight of the same layout evidence at the attended place: each turn of
  /// each view against the attended window, as the fraction of what the view's cells could add,
  /// weighted by the neurons, made mean-free (not scaled: a layout that tells the turns apart by
  /// little adds little) and added to the edge channels' input, which the fusion scales to 1. The
  /// rotation reads brightness edges and the shape (gamma_rotation), which look alike turned by half
  /// a circle on many objects and take in what lies around the object; the layout compares the
  /// view's own cells and where its colours lie. 0: off.
  double layout_rotation_gain = 0.0;
  /// The layout's rotation input blurred over the turn by a periodic Gaussian of this width [deg]
  /// (0: not blurred): it tells which half of the circle, the edges where in it.
  double layout_rotation_blur_deg = 45.0;
  /// The squared cell difference below which a cell counts for the view [intensity^2].
  double layout_tolerance = 0.02;
  /// A cell that does not fit takes away at most layout_miss_cap * layout_tolerance (a truncated
  /// square: the cells an object turned in depth has changed cost it a bounded amount).
  double layout_miss_cap = 0.5;
  /// Weight of Y against Cr and Cb in the layout's cell difference (0: colour only, brightness free).
  double layout_y_weight = 1.0;
  /// A cell that fits counts by how rare its colour is in the input: fully if at most this fraction
  /// of the grid's cells share it (within sqrt(layout_tolerance)), less the more do, nothing if all do
  /// (colourRarity), so that a view of a colour the scene is full of (a pale object, a pale table) does
  /// not win wherever that colour lies. A miss counts fully. 0: every fit counts fully. In [0, 1).
  double layout_common_fraction = 0.05;
  /// The pattern match's hue histograms compared bin by bin weighted by how rare the bin's hue is
  /// around the attended window: with p the fraction of the pixels outside the window (the shape
  /// template's cells about the shift read-out) that have the hue, the weight log(p) / log(fraction)
  /// clamped to [0, 1] (fully at most this fraction, nothing if all). The hues a textured table or a
  /// cluttered scene is full of then do not decide which object is there, while the object's own
  /// hues, inside the window, keep their weight. The surround counts as at least as large as the
  /// window (a window that covers most of the picture leaves too few pixels outside to tell).
  /// 0: every bin alike. In [0, 1).
  double hue_common_fraction = 0.0;
  /// Whether any comparison reads the colour layout.
  bool layoutOn() const { return layout_search_gain > 0 || layout_pattern_gain > 0 || layout_rotation_gain > 0; }
  /// The largest squared cell difference a miss counts with [intensity^2].
  double layoutMissLimit() const { return layout_tolerance * (1.0 + layout_miss_cap); }
  /// Once the shift field holds its peak, the pattern match compares each view with the input on that
  /// view's own extent (View::extent, turned by the rotation read-out): the forward pathway's
  /// histograms summed over the receptive field's cells that lie on the view, so that what lies
  /// around the object at the attended place (a textured table, a neighbour) neither helps nor hurts
  /// its match; the shift field's peak detector hands over from the whole field to the extent.
  /// false: the whole receptive field, equation (3), for every view alike (the default: a small
  /// view's extent fits inside a larger object, and the parts of an object turned in depth that leave
  /// the learned extent stop counting; doc/evaluation.md has the figures).
  bool pattern_on_extent = false;
  /// The forward pathway weighs the input by the shift read-out raised to this power (L1-normalised
  /// again): 1 is equation (3); larger values narrow the read-out's broad, saturated peak, whose width
  /// otherwise blurs the summed shape template and makes it match turned memories better.
  double forward_power = 8.0;
  /// The fields' and neurons' inputs are scaled down where less feature mass is present than this
  /// fraction of a memory's (mass / (fraction * memory mass), at most 1), so that an empty or hidden
  /// view does not drive them at full strength. 0: no gate.
  double evidence_fraction = 0.25;
  /// Gate the rotation field's input by the shift field's peak detector (shift, then rotation).
  bool rotation_after_shift = true;
  /// A decision needs the same winning object (label) for this many iterations in a row.
  int decision_iterations = 3;
  /// Iterations on one still image before evaluate gives up (undecided).
  int max_iterations = 60;
  /// Time step for still images and fixed-rate simulation [s].
  double dt = 0.04;
  /// Back-projection: template cells above this fraction of the template's maximum are the object.
  double backprojection_threshold = 0.25;
  /// The mask is grown by this margin [map px].
  int backprojection_margin = 6;
  /// The mask is redrawn only when the pose estimate has moved by more than this [grid cells] or
  /// turned by more than backprojection_turn_deg since it was drawn: a mask that follows sub-pixel
  /// jitter would make every iteration recompute the input's grid histograms.
  double backprojection_move_cells = 0.25;
  double backprojection_turn_deg = 3.0;
  bool backprojection = true;
};

/// The precise position read-out once decided (refine.h): the winner's shape template correlated with
/// the shape map at full map resolution around the shift field's peak.
struct RefineParams {
  bool enabled = true;
  /// Half-width of the search window around the shift field's peak [grid cells]: the field's lag
  /// behind a moving object and its sub-cell error must fit within it.
  double search_cells = 5.0;
  /// Below this normalised correlation coefficient (-1..1) the field's own position is kept.
  double min_score = 0.3;
  /// The search starts at the last read-out's position (it follows the image while the field's peak
  /// lags); a read-out farther than this from the field's peak is dropped for the field's [grid cells].
  double max_offset_cells = 10.0;
  /// When the rotation field switches to the twin angle (half a circle away) of an object that looks
  /// alike both ways, the template at the angle followed so far is kept while its fit is within this
  /// margin of the twin's (correlation coefficient): its position is the learned point's.
  double twin_margin = 0.1;
};

/// The scene inventory (scene.h): sequential attention with inhibition of return over the recogniser.
struct SceneParams {
  /// At most this many entries; a new object beyond them is not listed.
  int max_entries = 10;
  /// The inhibition-of-return field on the shift grid: a memory trace of where the entries are.
  /// Without lateral interaction it follows its input with time scale tau and decays to h without it.
  FieldParams inhibition{0.5, -2.0, 4.0, 0.0, 1.0, 0.0, 3.0, 0.0};
  /// Input of the inhibition field where a tracked entry's back-projected shape lies [field units].
  double inhibition_input = 5.0;
  /// The shift input is lowered by this times the inhibition field's output (sigma(u), 0..1), on the
  /// scale of the recogniser's normalised shift input (|s| <= 1).
  double inhibition_strength = 1.5;
  /// A revisit draws on the entry's last place: a Gaussian bump of this height on the shift input ...
  double attraction = 0.3;
  /// ... and this width [grid cells].
  double attraction_sigma_cells = 3.0;
  /// Every entry is revisited at least this often, while the search runs between revisits [s].
  double revisit_period = 0.5;
  /// With at most this many objects (labels) learned, each search attempt looks for one of them, in
  /// turn (top-down, every turn at every place: round objects decide too); with more, for any at once.
  int search_by_label_max = 8;
  /// A search attempt that has not decided after this many iterations ends (and the next begins).
  int search_iterations = 40;
  /// A search's decision is taken once it has held for this many iterations more (the back-projection
  /// has then cut the object out of its surround for the pattern neurons).
  int settle_iterations = 0;
  /// A search's proposal is named by a verification on the input cut to its place (true), or listed
  /// as the search decided it (false).
  bool verify = true;
  /// A verification that has not decided after this many iterations lists nothing.
  int verify_iterations = 40;
  /// The cut: the search's back-projection, and a disc of this many grid cells around the proposal.
  double verify_radius_cells = 3.0;
  /// A search for one label (search_by_label_max) names its object top-down; its decision is listed
  /// without a verification where the view's shape fits the input there at least this well
  /// (correlation, -1..1; above 1: always verified).
  double label_search_fit = 0.8;
  /// A revisit confirms its entry only where the view's shape template, turned as decided, fits the
  /// input's shape map at least this well (normalised correlation coefficient, -1..1): the attraction
  /// alone confirms nothing.
  double confirm_fit = 0.5;
  /// A revisit confirms its entry only within this many grid cells of the entry's last place (its
  /// attraction's reach): a look-alike elsewhere, decided while the object is hidden, is a miss.
  double revisit_reach_cells = 4.0;
  /// A revisit that has not decided after this many iterations is a miss.
  int revisit_iterations = 30;
  /// Tracking between attempts: every entry's view, turned as last confirmed, is fitted to the input's
  /// shape map within track_cells of its last place at least every track_period seconds; a fit of at
  /// least track_fit (correlation, -1..1) confirms it there (a moved object's entry follows it), a
  /// worse one is a miss (a revisit attempt then decides). 0 cells turns tracking off.
  double track_cells = 2.0;
  double track_period = 0.1;
  double track_fit = 0.6;
  /// An entry not confirmed for this long, with a revisit missed since, is LOST [s].
  double lost_after = 1.0;
  /// A LOST entry not confirmed for this long is dropped [s].
  double drop_after = 10.0;
  /// A decision this near an entry of its label is that entry [grid cells].
  double same_place_cells = 4.0;
  /// A search decision where another entry's footprint is above this (0..1) is that entry seen again,
  /// under another label: not listed.
  double footprint_overlap = 0.5;
};

struct Params {
  FeatureParams features;
  HistogramParams histograms;
  MatchParams match;
  DynamicsParams dynamics;
  RefineParams refine;
  SceneParams scene;
};

/// Checks ranges; throws neurodyn::Error naming the first bad parameter.
void validate(const Params& params);
/// The scene section's part of validate().
void validateScene(const SceneParams& scene);

/// Reads a parameter file (see config/recognizer.yaml); throws neurodyn::Error naming file and key.
Params loadParams(const std::string& path);
/// Parses parameters from YAML text; `origin` names the text in errors.
Params parseParams(const std::string& yaml_text, const std::string& origin);
/// Every parameter as YAML, in the file's layout (parseParams reads it back to the same values).
std::string toYaml(const Params& params);

}  // namespace neurodyn
