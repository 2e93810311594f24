# Written by `rosrun neurodyn calibrate`: the robot in the workspace, from a chessboard
# at the workspace's origin seen from 5 head poses.
parent_frame: workspace
child_frame: base_link
translation: [-0.44983126, -1.15380765e-05, -0.000525356394]   # [m]
rotation_xyzw: [0.000394041174, -1.50532194e-05, 3.06990721e-05, 0.999999922]
views: 5
reprojection_rms_px: 0.0756196035
