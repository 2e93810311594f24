<!-- The controllers under a nodelet manager.
       roslaunch neurodyn servo.launch recognition:=/recognizer/recognition object_pose:=/recognizer/object_pose
     GazeController: recognition + camera_info + joint_states + tf -> head/joint_velocity.
     GraspApproach: object_pose (+ recognition) + joint_states + tf -> /grasp_approach/grasp_target,
     and with drive_arm:=true (the simulation) arm/joint_velocity; /grasp_approach/state.
     Parameters: config/servo.yaml. manager:=NAME start_manager:=false loads them into a running manager. -->
<launch>
  <arg name="recognition" default="/recognizer/recognition" />
  <arg name="object_pose" default="/recognizer/object_pose" />
  <arg name="camera_info" default="/camera/camera_info" />
  <arg name="config" default="$(find neurodyn)/config/servo.yaml" />
  <arg name="gaze" default="true" />
  <arg name="grasp" default="true" />
  <arg name="drive_arm" default="true" />
  <arg name="require_recognition" default="true" />
  <!-- the object's turn symmetry order for the grasp (1: none, 2: half a turn, 0: any angle) -->
  <arg name="symmetry" default="1" />
  <arg name="manager" default="servo_manager" />
  <arg name="start_manager" default="true" />

  <!-- the sections gaze_controller: and grasp_approach: are the nodelets' private parameters -->
  <rosparam command="load" file="$(arg config)" />
  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" />
  <node if="$(arg gaze)" pkg="nodelet" type="nodelet" name="gaze_controller"
        args="load neurodyn/GazeController $(arg manager)" output="screen">
    <remap from="recognition" to="$(arg recognition)" />
    <remap from="camera_info" to="$(arg camera_info)" />
  </node>
  <node if="$(arg grasp)" pkg="nodelet" type="nodelet" name="grasp_approach"
        args="load neurodyn/GraspApproach $(arg manager)" output="screen">
    <param name="drive_arm" value="$(arg drive_arm)" />
    <param name="require_recognition" value="$(arg require_recognition)" />
    <param name="symmetry" value="$(arg symmetry)" />
    <remap from="recognition" to="$(arg recognition)" />
    <remap from="object_pose" to="$(arg object_pose)" />
  </node>
</launch>
