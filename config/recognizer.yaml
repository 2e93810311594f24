# neurodyn recogniser parameters. Mirrors include/neurodyn/core/params.h, where each one is defined
# once with its default and unit; a key left out keeps that default, an unknown key is an error.

features:                    # feature maps, paper II-B and II-C
  downsample: 2              # input px per feature-map px (a 128 px image gives 64 x 64 maps)
  hue_min_saturation: 0.08   # [0..1] below: "no hue"
  hue_min_value: 0.12        # [0..1] below: "no hue" (near-black pixels have no stable hue)
  filter_sigma: 1.0          # steerable filter scale [map px]
  edge_threshold_y: 0.03     # "no edge" below this Y edge magnitude [intensity per map px]
  edge_threshold_c: 0.015    # the same for Cr and Cb
  shape_pool: 5              # max-pooling window of the shape map [map px], odd

histograms:                  # receptive-field histograms, paper II-A, equation (1)
  hue_bins: 32               # over 360 deg
  orientation_bins: 12       # over 180 deg
  rf_sigmas: [24.0]          # receptive-field Gaussian sigmas [map px]; one histogram per extent
  rf_truncate: 3.0           # Gaussian cut at this many sigma
  recursive_grid: true       # grid histograms by a recursive Gaussian on grid-cell sums (false: eq. (1) exactly)
  grid_step: 4               # grid spacing [map px]; 64 x 64 map -> the paper's 16 x 16 grid
  shape_cells: 15            # shape template side [grid cells], odd
  extent_threshold: 0.25     # the learned object's extent: template cells above this fraction of its
  extent_margin_cells: 1     # maximum, their convex hull grown by this margin [grid cells]; 0: all cells

match:                       # channel fusion and the feed-forward baseline
  rotation_steps: 32         # rotations tried per 360 deg
  gamma_shift: {hue: 20.0, y: 100.0, cr: 0.0, cb: 0.0, shape: 10.0}     # paper equation (6)
  gamma_pattern: {hue: 54.0, y: 32.0, cr: 28.0, cb: 28.0, shape: 10.0}  # eq. (12); paper: hue 27
  shape_reference: 0.25      # edge magnitude of a full-contrast edge [intensity per map px]
  pose_refine_cells: 2       # winner's pose refined by pattern distance within this reach [grid cells]
  histogram_power: 0.5       # bins compared as h^power (0.5: Hellinger form, 1: raw)
  rotation_blur: 0.6         # memory templates turned by Gaussian resampling, every angle alike [cells]
  scale_steps: 1             # sizes tried, log-spaced from 1/scale_range to scale_range (odd; 1: no size field)
  scale_range: 1.7           # [ratio to the learned size]

dynamics:                    # the recurrent loop, paper II-D to II-F; times in s, field sizes in cells
  dt: 0.04                   # time step for still images and fixed-rate simulation [s]
  max_iterations: 60         # evaluate gives up on a still image after this many (undecided)
  decision_iterations: 3     # a decision needs the same winning object this many iterations in a row
  gamma_shift: {hue: 5.0, y: 20.0, cr: 0.0, cb: 0.0, shape: 100.0}      # eq. (6) in the loop
  gamma_rotation: {hue: 0.0, y: 100.0, cr: 0.0, cb: 0.0, shape: 500.0} # hue carries no rotation
  shift_energy: 0.5          # shift input b'.h - energy * |h|^2, scaled by the match's selectivity
  rotation_energy: 0.3       # rotation input f.m(r) - energy * |m(r)|^2 (0.5: negative squared distance)
  one_object_turn_search: true  # one object known or looked for: shift input at the best turn per place
  view_search: false         # several objects, none looked for: each view's own evidence at its best turn (off: the blend)
  view_search_temperature: 2.0   # soft maximum over the views [units of the fused squared distance]
  view_search_stride: 4      # the view search tries every 4th rotation cell (every 45 deg)
  layout_search_gain: 0.0    # colour layout in each view's own search [per intensity^2] (0: off; config/cluttered.yaml)
  layout_pattern_gain: 0.0   # colour layout at the attended place in the pattern match (0: off)
  layout_rotation_gain: 0.0  # colour layout at the attended place in the rotation input (0: off)
  layout_rotation_blur_deg: 45.0  # that input blurred over the turn [deg]: which half, not where in it
  layout_tolerance: 0.02     # a layout cell fits below this squared colour difference [intensity^2]
  layout_miss_cap: 0.5       # a cell that does not fit costs at most this times the tolerance
  layout_y_weight: 1.0       # weight of Y against Cr and Cb in the cell difference (0: colour only)
  layout_common_fraction: 0.05  # a fit counts fully if at most this fraction of the input shares its colour, less if more do (0: always fully)
  hue_common_fraction: 0.0   # pattern match: a hue bin counts fully if at most this fraction of the pixels around the attended window has it, less if more do (0: every bin alike)
  pattern_on_extent: false   # true: the pattern match reads the input on each view's own extent only
  forward_power: 8.0         # forward pathway weighted by (shift read-out)^power, L1-normalised
  evidence_fraction: 0.25    # inputs weaken below this fraction of a memory's feature mass (0: off)
  rotation_after_shift: true # rotation input gated by the shift field's peak detector (cascade)
  backprojection: true       # once decided, the winner's shape at the estimated pose masks the input
  backprojection_threshold: 0.25   # template cells above this fraction of its maximum are the object
  backprojection_margin: 6   # the mask grows by this margin [map px]
  backprojection_move_cells: 0.25  # the mask is redrawn when the pose moved more than this [grid cells]
  backprojection_turn_deg: 3.0     # ... or turned more than this [deg]
  shift:                     # 2-D two-layer field on the receptive-field grid
    layer1: {tau: 0.1, h: -3.0, beta: 4.0, c_exc: 1.0, sigma_exc: 1.0, c_inh: 1.0, sigma_inh: 3.0, c_glob: 0.3}
    layer2: {tau: 0.15, h: -2.0, beta: 4.0, c_exc: 8.0, sigma_exc: 1.0, c_inh: 1.0, sigma_inh: 6.0, c_glob: 0.15}
    input_gain: 5.0          # layer 1 input = input_gain * fused input (normalised to max 1)
    feed_gain: 10.0          # layer 2 input = feed_gain * smoothed sigma(u1)
    feed_sigma: 1.0          # smoothing of layer 1's output [cells]
    peak: {tau: 0.05, h: -1.0, gain: 1.0, beta: 4.0}   # eq. (9)
  rotation:                  # 1-D periodic two-layer field over 360 deg (match.rotation_steps cells)
    layer1: {tau: 0.1, h: -3.0, beta: 4.0, c_exc: 2.0, sigma_exc: 1.0, c_inh: 1.0, sigma_inh: 3.0, c_glob: 0.0}
    layer2: {tau: 0.2, h: -2.0, beta: 4.0, c_exc: 8.0, sigma_exc: 1.0, c_inh: 1.0, sigma_inh: 6.0, c_glob: 2.0}
    input_gain: 4.0
    feed_gain: 10.0
    feed_sigma: 1.0
    peak: {tau: 0.05, h: -1.0, gain: 1.0, beta: 4.0}
  scale:                     # 1-D two-layer field over log size (match.scale_steps cells)
    layer1: {tau: 0.1, h: -3.0, beta: 4.0, c_exc: 2.0, sigma_exc: 1.0, c_inh: 1.0, sigma_inh: 3.0, c_glob: 0.0}
    layer2: {tau: 0.2, h: -2.0, beta: 4.0, c_exc: 8.0, sigma_exc: 1.0, c_inh: 1.0, sigma_inh: 6.0, c_glob: 2.0}
    input_gain: 4.0
    feed_gain: 10.0
    feed_sigma: 1.0
    peak: {tau: 0.05, h: -1.0, gain: 1.0, beta: 4.0}
  pattern:                   # two layers of dynamic neurons, eq. (13) to (17)
    tau1: 0.1
    tau2: 0.15
    h: -6.0                  # off even with full input ...
    boost: 4.0               # ... until the rotation field's peak releases this boost
    beta: 3.0                # steep enough that hundreds of sub-threshold neurons do not add up
    input_gain: 4.0
    exc1: 1.0
    inh1: 0.5
    feed_gain: 4.0
    exc2: 2.0
    inh2: 3.0

refine:                      # precise position once decided: the winner's shape template correlated with
  enabled: true              # the shape map at full map resolution around the shift field's peak
  search_cells: 5.0          # search window half-width [grid cells]: the image may move this far between answers
  min_score: 0.3             # correlation coefficient below which the field's position is kept
  max_offset_cells: 10.0     # the search starts at the last read-out; one farther than this from the
                             # field's peak is dropped for the field's [grid cells]
  twin_margin: 0.1           # the angle followed is kept over its twin (half a circle) within this fit margin

scene:                       # the scene inventory: sequential attention with inhibition of return (scene.h)
  max_entries: 10            # at most this many objects listed
  inhibition:                # the inhibition-of-return field on the shift grid: a memory trace of the entries'
                             # places (no lateral interaction: it rises where they are, decays with tau elsewhere)
    {tau: 0.5, h: -2.0, beta: 4.0, c_exc: 0.0, sigma_exc: 1.0, c_inh: 0.0, sigma_inh: 3.0, c_glob: 0.0}
  inhibition_input: 5.0      # its input on a tracked entry's back-projected shape [field units]
  inhibition_strength: 1.5   # shift input lowered by this times its output (normalised shift input: |s| <= 1)
  attraction: 0.3            # a revisit raises the shift input at the entry's last place by this ...
  attraction_sigma_cells: 3.0  # ... with a Gaussian of this width [grid cells]
  revisit_period: 0.5        # every entry revisited at least this often [s]; the search runs in between
  search_by_label_max: 8     # with at most this many objects learned, a search looks for one at a time, in turn
  search_iterations: 40      # a search attempt undecided after this many iterations ends
  settle_iterations: 0       # a search's decision is taken once it has held this many iterations more
  verify: true               # a search's proposal is named again on the input cut to its place
  verify_iterations: 40      # ... within this many iterations, else nothing is listed
  verify_radius_cells: 3.0   # the cut: the search's back-projection and a disc of this radius [grid cells]
  label_search_fit: 0.8      # a search for one label lists without verification where its shape fits this well
  confirm_fit: 0.5           # a revisit confirms only where the shape template fits this well (correlation, -1..1)
  revisit_reach_cells: 4.0   # ... and only this near the entry's last place [grid cells]
  revisit_iterations: 30     # a revisit undecided after this many iterations is a miss
  track_cells: 2.0           # tracking between attempts: each entry's shape template fitted within this
                             # many grid cells of its last place (0: off) ...
  track_period: 0.1          # ... at least this often [s]; ...
  track_fit: 0.6             # ... a fit this good (correlation, -1..1) confirms it there, a worse is a miss
  lost_after: 1.0            # not confirmed for this long, and a revisit missed since: LOST [s]
  drop_after: 10.0           # not confirmed for this long: dropped [s]
  same_place_cells: 4.0      # a decision this near an entry of its label is that entry [grid cells]
  footprint_overlap: 0.5     # a search decision on another entry's footprint (above this) is not listed
