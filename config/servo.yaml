# The controllers' parameters (launch/servo.launch). Units in the comments.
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
  camera_frame: camera_optical_frame  # the second look's line of sight starts here (tf)
  offset: 0.15               # [m] the pre-grasp back from the object's table point along the approach
  yaw_offset: 0.0            # [rad] added to the object's yaw
  symmetric_gripper: true    # a two-finger gripper: yaw and yaw + pi grasp alike
  symmetry: 1                # the object's turn symmetry order (1: none, 2: alike turned by half a
                             # circle, 0: any angle, sampled every 30 deg) ...
  symmetry_by_label: {}      # ... or per recognised label, e.g. {mug: 0, juice: 2}
  max_tilt_deg: 30.0         # [deg] equivalent grasps tilt the approach from vertical up to this ...
  tilt_steps: 3              # ... in this many steps; the least tilted reachable tier is taken
  table_z: 0.0               # [m] the table plane in workspace_frame
  table_margin: 0.02         # [m] every link point of the arm stays this far above it
  second_look: true          # pause at a look pose out of the camera's line of sight and confirm
  look_height: 0.10          # [m] the look pose above the pre-grasp ...
  look_aside: 0.15           # [m] ... and moved aside by up to 2 x this, the clearest candidate
  look_settle: 0.5           # [s] still at the look pose before its poses count ...
  look_window: 1.0           # [s] ... then gathered for this long (their median is the second look)
  look_wait_max: 4.0         # [s] no pose by then: aborted
  moved_tolerance: 0.03      # [m] a second look this far from the first is refused ...
  moved_tolerance_deg: 15.0  # [deg] ... or turned this far (modulo the symmetry)
  stop_translation: 0.002    # [m] reached below this ...
  stop_rotation_deg: 0.5     # [deg] ... and this
  timeout: 30.0              # [s] approaching longer aborts
  latch_target: true         # hold the first look from an approach's start (through aborts for lost
                             # recognition and stale poses, and once reached) ...
  latch_release_after: 5.0   # [s] ... until no pose came for this long, so the arm seen over the
                             # object cannot drag it (servo_grasp_recognized.test)
  gain_at_zero: 3.0          # vpAdaptiveGain lambda(0) [1/s] (1.5: 11 to 15 s per approach)
  gain_at_infinity: 1.0      # lambda(inf) [1/s]
  slope_at_zero: 20.0        # lambda'(0)
  joint_limit_rho: 0.1       # vpServo::secondaryTaskJointLimitAvoidance: acts within this fraction
  joint_limit_rho1: 0.3      #   of a joint's range from its limit, fully by rho * (1 + rho1)
  joint_limit_lambda: 0.7    #   its gain relative to the pose task's velocity
  goal_gain: 0.8             # [1/s] null-space pull towards the chosen grasp's joint solution
