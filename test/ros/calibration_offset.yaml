# For test/ros/calibration.test and calibration_tf.test: a calibration deliberately off from the
# simulation's truth (test/ros/calibration_moved.yaml: the robot at -0.462, 0.011, 0 m, yaw 1.2 deg):
# 3.2 cm and 3.2 degrees from it. The launch files must publish exactly this as workspace -> base_link;
# the picture and the gt/ frames must not move with it, and calibrate must not use it.
parent_frame: workspace
child_frame: base_link
translation: [-0.435, -0.004, 0.008]   # [m]
rotation_xyzw: [0.00436264473, -7.6150247e-05, -0.0174522403, 0.999838177]   # yaw -2 deg, roll 0.5 deg
views: 0
reprojection_rms_px: 0
