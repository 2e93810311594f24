histograms:
  rf_sigmas: [12.0, 24.0]
  shape_cells: 9
match:
  rotation_steps: 16
  gamma_shift: {hue: 1.0, y: 2.0, cr: 0.0, cb: 0.0, shape: 3.0}
dynamics:
  dt: 0.02
