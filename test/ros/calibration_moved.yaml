# For test/ros/calibration.test and calibration_tf.test: the chessboard of
# config/scenarios/calibration.yaml, with the robot standing 12 mm further back, 11 mm to the left and
# turned by 1.2 degrees from where config/calibration.yaml puts it: the simulation's own truth, which
# calibrate must recover from the board and the head's kinematics alone (tf's workspace -> base_link
# is then test/ros/calibration_offset.yaml, deliberately wrong).
description: the calibration chessboard, the robot moved
head: {look_at: [0.0, 0.0, 0.0]}
robot: {x: -0.462, y: 0.011, z: 0.0, yaw_deg: 1.2}
objects:
  - {object: calib_board, name: board, x: 0.0, y: 0.0, yaw_deg: 0}
