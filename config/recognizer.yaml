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
  grid_step: 4               # grid spacing [map px]; 64 x 64 map -> the paper's 16 x 16 grid
  shape_cells: 15            # shape template side [grid cells], odd

match:                       # channel fusion and the feed-forward baseline
  rotation_steps: 32         # rotations tried per 360 deg
  gamma_shift: {hue: 20.0, y: 100.0, cr: 0.0, cb: 0.0, shape: 10.0}     # paper equation (6)
  gamma_pattern: {hue: 54.0, y: 32.0, cr: 28.0, cb: 28.0, shape: 10.0}  # eq. (12); paper: hue 27
  shape_reference: 0.25      # edge magnitude of a full-contrast edge [intensity per map px]
  pose_refine_cells: 2       # winner's pose refined by pattern distance within this reach [grid cells]
  histogram_power: 0.5       # bins compared as h^power (0.5: Hellinger form, 1: raw)
