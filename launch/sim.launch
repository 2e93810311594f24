<!-- The simulated workspace: the OSMesa synthetic camera on the simulated robot, with tf.
       roslaunch neurodyn sim.launch scenario:=default     (or pairs, or a path to a scenario YAML)
     Topics: camera/image_raw, camera/camera_info, camera/object_ids, joint_states, gt/poses;
     commands on head/joint_velocity [pan, tilt] and arm/joint_velocity [7 joints] (rad/s,
     std_msgs/Float64MultiArray). tf (launch/robot.launch): workspace -> base_link from the calibration
     file (calibration:=FILE, default config/calibration.yaml), base_link -> the robot's links
     (robot_state_publisher); from the simulation's own truth: workspace -> gt/<name> for each object
     and workspace -> gt/base_link (where the robot truly stands: the scenario's `robot:`, which the
     camera renders from; a calibration file that is off moves tf's base_link, not the picture).
     robot:=false leaves out robot.launch (robot_description, robot_state_publisher, the calibration),
     for a camera computer whose robot's tf comes from the robot's computer (one master for both). -->
<launch>
  <arg name="scenario" default="default" />
  <arg name="catalogue" default="$(find neurodyn)/config/objects.yaml" />
  <arg name="rate" default="30" />
  <!-- simulated seconds per second: below 1, slow motion (frames still 1 / rate simulated s apart) -->
  <arg name="time_scale" default="1.0" />
  <arg name="width" default="640" />
  <arg name="height" default="480" />
  <arg name="manager" default="sim_manager" />
  <arg name="start_manager" default="true" />
  <arg name="calibration" default="$(find neurodyn)/config/calibration.yaml" />
  <arg name="robot" default="true" />
  <!-- camera/depth/image_raw: 32FC1 (m) or 16UC1 (mm) -->
  <arg name="depth_encoding" default="32FC1" />
  <!-- the scenario's clock holds at this time [s] from the start ("": it runs) until scenario/hold_at -->
  <arg name="hold_at" default="" />

  <include if="$(arg robot)" file="$(find neurodyn)/launch/robot.launch">
    <arg name="calibration" value="$(arg calibration)" />
  </include>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" />
  <node pkg="nodelet" type="nodelet" name="synthetic_camera"
        args="load neurodyn/SyntheticCamera $(arg manager)" output="screen">
    <param name="scenario" value="$(arg scenario)" />
    <param name="catalogue" value="$(arg catalogue)" />
    <param name="rate" value="$(arg rate)" />
    <param name="time_scale" value="$(arg time_scale)" type="double" />
    <param name="width" value="$(arg width)" />
    <param name="height" value="$(arg height)" />
    <param name="depth_encoding" value="$(arg depth_encoding)" />
    <param if="$(eval arg('hold_at') != '')" name="hold_at" value="$(arg hold_at)" type="double" />
  </node>
</launch>
