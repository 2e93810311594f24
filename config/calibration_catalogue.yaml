# The calibration target, a printed chessboard lying on the table (scenario calibration).
# 8 x 8 squares of 3 cm on a 24 cm board, 6 mm thick (the catalogue takes nothing under 5 mm): 7 x 7 inner corners, 3 cm apart.
objects:
  - {name: calib_board, shape: box, size: [0.24, 0.24, 0.006], colour: [245, 245, 245], colour2: [15, 15, 15], pattern: checks, rest: upright}
