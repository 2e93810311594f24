<!-- The demo's nodes (make demo starts this, then scripts/demo.py drives it; scripts/demo.sh).
       roslaunch neurodyn demo.launch out:=DIR
     The synthetic camera on scenario demo, held at scenario time 0 until the driver lets it run
     (scenario/hold_at); the recogniser with a fresh memory in DIR/memory and the pose on the table;
     rosbag of the run into DIR/demo.bag. The driver starts the controllers (launch/servo.launch) when
     the objects have been taught, and rviz under Xvfb. -->
<launch>
  <arg name="out" />
  <arg name="scenario" default="demo" />
  <arg name="record" default="true" />
  <arg name="view" default="table" />
  <!-- the recogniser on the table-rectified view, with the synthetic camera's registered depth -->
  <arg name="depth" default="true" />
  <arg name="depth_for_pose" default="true" />
  <arg name="table_up_frame" default="base_link" />
  <!-- the recogniser's parameters, e.g. $(find neurodyn)/config/cluttered.yaml -->
  <arg name="config" default="$(find neurodyn)/config/recognizer.yaml" />

  <param name="synthetic_camera/hold_at" value="0.0" />
  <include file="$(find neurodyn)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)" />
  </include>
  <include file="$(find neurodyn)/launch/recognizer.launch">
    <arg name="image" value="/camera/image_raw" />
    <arg name="camera_info" value="/camera/camera_info" />
    <arg name="memory_dir" value="$(arg out)/memory" />
    <arg name="config" value="$(arg config)" />
    <arg name="workspace_frame" value="workspace" />
    <arg name="view" value="$(arg view)" />
    <arg name="depth" value="$(arg depth)" />
    <arg name="depth_image" value="/camera/depth/image_raw" />
    <arg name="depth_for_pose" value="$(arg depth_for_pose)" />
    <arg name="table_up_frame" value="$(arg table_up_frame)" />
  </include>
  <!-- recognition, poses, joints, tf, controllers' states and commands, diagnostics, and the overlay
       as 320 px JPEG at 5 Hz (published by the driver): a few MB a minute -->
  <node if="$(arg record)" pkg="rosbag" type="record" name="demo_record"
        args="--lz4 -O $(arg out)/demo.bag
              /recognizer/recognition /recognizer/object_pose /recognizer/markers
              /joint_states /tf /tf_static /gt/poses /scenario/time /camera/camera_info
              /gaze_controller/state /grasp_approach/state /grasp_approach/grasp_target
              /head/joint_velocity /arm/joint_velocity /demo/overlay/compressed /demo/scene_markers
              /diagnostics" />
</launch>
