<!-- The recogniser nodelet under a nodelet manager:
       roslaunch neurodyn recognizer.launch image:=/camera/image_raw
     Its private names are /recognizer/... (recognition, debug/*, markers, learn, forget, list, save,
     load, reset). Teach an object shown alone in the middle of the picture:
       rosservice call /recognizer/learn "{label: cup}"
     manager:=NAME start_manager:=false loads it into a manager that already runs (the camera's).
     bond:=false (the default) loads it without nodelet's bond (the loader's no-bond option): on a
     starved computer the bond's heartbeat (Debian's bondcpp: 1 s period, 4 s timeout, not settable per
     bond) times out and the manager unloads a recogniser that works; without it a clean stop of the
     launch still unloads it (the loader asks the manager to). doc/reliability.md says why. -->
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
  <!-- camera: the recogniser works on the camera image; table: on the table-rectified view (needs
       workspace_frame, camera_info and tf), table_mm_per_px a pixel, table_width x table_height m -->
  <arg name="view" default="camera" />
  <arg name="table_mm_per_px" default="2.0" />
  <arg name="table_width" default="0.96" />
  <arg name="table_height" default="0.72" />
  <!-- the frame whose x axis points up in the table view; "" for the camera's heading at each frame -->
  <arg name="table_up_frame" default="base_link" />
  <!-- depth:=true subscribes depth_image (registered to image; 32FC1 m or 16UC1 mm) for the pose and
       for the height learned with a view; depth_for_pose:=false uses it for the heights only -->
  <arg name="depth" default="false" />
  <arg name="depth_image" default="depth/image_raw" />
  <arg name="depth_for_pose" default="true" />
  <!-- the scene inventory: ~objects, a tf frame per object (doc/scene.md) -->
  <arg name="scene" default="false" />
  <!-- loop iterations per image with the scene on (0: iterations_per_frame) -->
  <arg name="scene_iterations_per_frame" default="6" />
  <arg name="manager" default="recognizer_manager" />
  <arg name="start_manager" default="true" />
  <arg name="bond" default="false" />

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" />
  <node pkg="nodelet" type="nodelet" name="recognizer" args="$(eval 'load neurodyn/Recognizer ' + manager + ('' if bond else ' --no-bond'))"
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
    <remap from="depth/image_raw" to="$(arg depth_image)" />
    <param name="view" value="$(arg view)" />
    <param name="table_view/metres_per_pixel" value="$(eval arg('table_mm_per_px') / 1000.0)" />
    <param name="table_view/width" value="$(arg table_width)" />
    <param name="table_view/height" value="$(arg table_height)" />
    <param name="table_view/up_frame" value="$(arg table_up_frame)" />
    <param name="depth" value="$(arg depth)" />
    <param name="depth_for_pose" value="$(arg depth_for_pose)" />
    <param name="scene" value="$(arg scene)" />
    <param name="scene_iterations_per_frame" value="$(arg scene_iterations_per_frame)" />
  </node>
</launch>
