<!-- The simulated workspace: the OSMesa synthetic camera on the simulated robot, with tf.
       roslaunch neurodyn sim.launch scenario:=default     (or pairs, or a path to a scenario YAML)
     Topics: camera/image_raw, camera/camera_info, camera/object_ids, joint_states, gt/poses;
     commands on head/joint_velocity [pan, tilt] and arm/joint_velocity [7 joints] (rad/s,
     std_msgs/Float64MultiArray). tf: workspace -> robot links (robot_state_publisher), gt/<name>. -->
<launch>
  <arg name="scenario" default="default" />
  <arg name="catalogue" default="$(find neurodyn)/config/objects.yaml" />
  <arg name="rate" default="30" />
  <arg name="width" default="640" />
  <arg name="height" default="480" />
  <arg name="manager" default="sim_manager" />
  <arg name="start_manager" default="true" />

  <param name="robot_description" textfile="$(find neurodyn)/urdf/neurodyn_robot.urdf" />

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" />
  <node pkg="nodelet" type="nodelet" name="synthetic_camera"
        args="load neurodyn/SyntheticCamera $(arg manager)" output="screen">
    <param name="scenario" value="$(arg scenario)" />
    <param name="catalogue" value="$(arg catalogue)" />
    <param name="rate" value="$(arg rate)" />
    <param name="width" value="$(arg width)" />
    <param name="height" value="$(arg height)" />
  </node>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher" />
</launch>
