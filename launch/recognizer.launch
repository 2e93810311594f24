<!-- The recogniser nodelet under a nodelet manager:
       roslaunch neurodyn recognizer.launch image:=/camera/image_raw
     Its private names are /recognizer/... (recognition, debug/*, markers, learn, forget, list, save,
     load, reset). Teach an object shown alone in the middle of the picture:
       rosservice call /recognizer/learn "{label: cup}"
     manager:=NAME start_manager:=false loads it into a manager that already runs (the camera's). -->
<launch>
  <arg name="image" default="image" />
  <arg name="camera_info" default="camera_info" />
  <arg name="config" default="$(find neurodyn)/config/recognizer.yaml" />
  <!-- "" is $ROS_HOME/neurodyn (~/.ros/neurodyn); the memory is memory.ndm in it -->
  <arg name="memory_dir" default="" />
  <arg name="iterations_per_frame" default="3" />
  <arg name="lost_after_frames" default="10" />
  <arg name="image_timeout" default="1.0" />
  <!-- ~object_pose: the frame whose plane z = table_z the objects lie on ("" turns it off) -->
  <arg name="workspace_frame" default="" />
  <arg name="table_z" default="0.0" />
  <!-- the scene inventory: ~objects, a tf frame per object (doc/scene.md) -->
  <arg name="scene" default="false" />
  <arg name="manager" default="recognizer_manager" />
  <arg name="start_manager" default="true" />

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" />
  <node pkg="nodelet" type="nodelet" name="recognizer" args="load neurodyn/Recognizer $(arg manager)"
        output="screen">
    <remap from="image" to="$(arg image)" />
    <remap from="camera_info" to="$(arg camera_info)" />
    <param name="config" value="$(arg config)" />
    <param name="memory_dir" value="$(arg memory_dir)" />
    <param name="iterations_per_frame" value="$(arg iterations_per_frame)" />
    <param name="lost_after_frames" value="$(arg lost_after_frames)" />
    <param name="image_timeout" value="$(arg image_timeout)" />
    <param name="workspace_frame" value="$(arg workspace_frame)" />
    <param name="table_z" value="$(arg table_z)" />
    <param name="scene" value="$(arg scene)" />
  </node>
</launch>
