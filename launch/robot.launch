<!-- The robot's tf, for the simulation and for a real robot alike: its URDF (rooted at
     base_link) as robot_description, robot_state_publisher turning joint_states into the links' tf,
     and the calibration (launch/calibration.launch) placing base_link in the workspace.
       roslaunch neurodyn robot.launch [urdf:=FILE] [calibration:=FILE]
     A real robot: its driver publishes joint_states (head_pan_joint, head_tilt_joint, arm_joint_1..7)
     and the camera driver camera/image_raw + camera_info in camera_optical_frame; this file gives the
     rest of tf, workspace -> base_link -> ... -> camera_optical_frame, gripper_frame.
     sim.launch includes it, the synthetic camera publishing joint_states. -->
<launch>
  <arg name="urdf" default="$(find neurodyn)/urdf/neurodyn_robot.urdf" />
  <arg name="calibration" default="$(find neurodyn)/config/calibration.yaml" />
  <param name="robot_description" textfile="$(arg urdf)" />
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher" />
  <include file="$(find neurodyn)/launch/calibration.launch">
    <arg name="calibration" value="$(arg calibration)" />
  </include>
</launch>
