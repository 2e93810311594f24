# Issue 6: the controllers' parameters (launch/servo.launch). Units in the comments.
gaze_controller:
  rate: 30.0                 # [Hz] control cycle
  max_age: 1.0               # [s] an estimate older than this holds the head still (the filter
                             # carries a younger one forward; 0.5 stalled the head under load)
  workspace_frame: workspace # the table is its plane z = table_z
  table_z: 0.0               # [m]
  head_base_link: head_mount
  head_end_link: head_tilt_link   # ViSP's e: cVe from tf (camera_optical_frame vs this), eJe from KDL
  max_velocity: [0.2, 0.2]   # [rad/s] pan, tilt; the command is scaled as a whole (0.2: the image
                             # moves at most some 105 px/s, which the recogniser follows under load;
                             # at 0.3 it lost the box once in four runs at 4 to 5 answers per s)
  gain_at_zero: 6.0          # vpAdaptiveGain lambda(0) [1/s], near the centre
  gain_at_infinity: 1.5      # lambda(inf) [1/s], far off: 5.0 / 3.0 turned the image faster than the
  slope_at_zero: 60.0        # lambda'(0)   recogniser followed (6 answers/s): it lost the box
  filter: true               # the object's table point from a constant-velocity Kalman filter (false: as measured)
  filter_position_noise: 0.002     # [m] one recognised table point's error (Kalman filter, constant velocity)
  filter_acceleration_noise: 0.1   # [m/s^2] the object's acceleration the filter allows (higher: quicker, noisier velocity)
  filter_reset_distance: 0.08      # [m] a point this far from the prediction restarts the filter
  feedforward: true          # the filtered table velocity fed forward (ViSP's moving-target term) ...
  feedforward_max_error: 20.0  # [px] ... once the object is this near the centre
grasp_approach:
  rate: 30.0                 # [Hz]
  max_age: 1.0               # [s] of the object pose
  workspace_frame: workspace
  arm_base_link: base_link
  gripper_link: gripper_frame
  offset: 0.15               # [m] above the object along the table normal
  yaw_offset: 0.0            # [rad] added to the object's yaw
  symmetric_gripper: true    # yaw and yaw + pi grasp alike
  stop_translation: 0.002    # [m] reached below this ...
  stop_rotation_deg: 0.5     # [deg] ... and this
  timeout: 30.0              # [s] approaching longer aborts
  latch_target: true         # hold the target from an approach's start (through aborts for lost
                             # recognition and stale poses, and once reached) ...
  latch_release_after: 5.0   # [s] ... until no pose came for this long, so the arm seen over the
                             # object cannot drag it (servo_grasp_recognized.test)
  gain_at_zero: 1.5
  gain_at_infinity: 0.6
  slope_at_zero: 10.0
