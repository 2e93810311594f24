# The chessboard for `calibrate`, centred on the workspace origin, its axes along the
# workspace's (load with catalogue config/calibration_catalogue.yaml).
description: a chessboard on the table at the workspace origin
head: {look_at: [0.0, 0.0, 0.0]}
objects:
  - {object: calib_board, name: board, x: 0.0, y: 0.0, yaw_deg: 0}
