<!-- The scene inventory on the simulation: the scene scenario (the demo's table, five objects; held at
     its start until scenario/hold_at says otherwise) and the recogniser with scene:=true on the table
     view with the camera's depth. Teach it (rviz's Publish Point, or ~learn), then watch ~objects and
     ~objects_markers (rviz/neurodyn.rviz shows them). scripts/scene_capture.sh drives it for a picture. -->
<launch>
  <arg name="rate" default="15" />
  <include file="$(find neurodyn)/launch/sim.launch">
    <arg name="scenario" value="scene" />
    <arg name="rate" value="$(arg rate)" />
    <arg name="hold_at" value="0.0" />
  </include>
  <include file="$(find neurodyn)/launch/recognizer.launch">
    <arg name="image" value="/camera/image_raw" />
    <arg name="camera_info" value="/camera/camera_info" />
    <arg name="memory_dir" value="/tmp/neurodyn_scene_$(anon scene)" />
    <arg name="workspace_frame" value="workspace" />
    <arg name="scene" value="true" />
    <arg name="view" value="table" />
    <arg name="depth" value="true" />
    <arg name="depth_image" value="/camera/depth/image_raw" />
  </include>
</launch>
