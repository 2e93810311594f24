<!-- The camera's computer of test/cli/test_two_machines.sh (its own network namespace, ROS_MASTER_URI
     the robot's computer): the synthetic camera without the robot's tf (sim.launch robot:=false) and
     the recogniser beside it, as launch/recognizer.launch gives it. -->
<launch>
  <arg name="scenario" />
  <arg name="memory_dir" />
  <include file="$(find neurodyn)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)" />
    <arg name="robot" value="false" />
  </include>
  <include file="$(find neurodyn)/launch/recognizer.launch">
    <arg name="image" value="/camera/image_raw" />
    <arg name="camera_info" value="/camera/camera_info" />
    <arg name="memory_dir" value="$(arg memory_dir)" />
    <arg name="workspace_frame" value="workspace" />
  </include>
</launch>
