# Issue 6: the controllers' parameters (launch/servo.launch). Units in the comments.
gaze_controller:
  rate: 30.0                 # [Hz] control cycle
  max_age: 0.5               # [s] an estimate older than this holds the head still
  workspace_frame: workspace # the table is its plane z = table_z
  table_z: 0.0               # [m]
  head_base_link: head_mount
  head_end_link: head_tilt_link   # ViSP's e: cVe from tf (camera_optical_frame vs this), eJe from KDL
  max_velocity: [1.0, 1.0]   # [rad/s] pan, tilt; the command is scaled as a whole
  gain_at_zero: 3.0          # vpAdaptiveGain lambda(0) [1/s] (4.0 overshot to 51 px once, under load)
  gain_at_infinity: 1.5      # lambda(inf) [1/s] (2.5 with 6.0 at zero oscillated: 30 s to settle)
  slope_at_zero: 30.0        # lambda'(0)
  feedforward: false         # a moving object's table velocity fed forward (off: see README) ...
  velocity_window: 1.0       # [s] ... estimated over this long ...
  feedforward_max_error: 20.0  # [px] ... once it is this near the centre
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
                             # recognition, and once reached) until the pose goes stale, so the arm seen
                             # over the object cannot drag it (servo_grasp_recognized.test)
  gain_at_zero: 1.5
  gain_at_infinity: 0.6
  slope_at_zero: 10.0
