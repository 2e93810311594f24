<!-- launch/servo.launch for the demo (scripts/demo.py starts it per phase), with the head's
     speed limit of config/demo.yaml (gaze_max_velocity, rad/s; this file's default 1.0, servo.yaml's
     0.2): the recogniser follows an object over a few pixels a frame, and a faster turn moves the
     picture by tens. Every launch of it loads config/servo.yaml whole: scripts/demo.py passes the same
     gaze arguments to each, and starts one only once the last is up. -->
<launch>
  <arg name="gaze" default="true" />
  <arg name="grasp" default="true" />
  <arg name="manager" default="servo_manager" />
  <arg name="object_pose" default="/recognizer/object_pose" />
  <arg name="require_recognition" default="true" />
  <arg name="gaze_max_velocity" default="[1.0, 1.0]" />
  <!-- further gaze_controller parameters over config/servo.yaml's, a YAML map (config/demo.yaml's gaze) -->
  <arg name="gaze_params" default="{}" />
  <arg name="symmetry" default="1" />
  <include file="$(find neurodyn)/launch/servo.launch">
    <arg name="gaze" value="$(arg gaze)" />
    <arg name="grasp" value="$(arg grasp)" />
    <arg name="manager" value="$(arg manager)" />
    <arg name="object_pose" value="$(arg object_pose)" />
    <arg name="require_recognition" value="$(arg require_recognition)" />
    <arg name="symmetry" value="$(arg symmetry)" />
  </include>
  <rosparam param="gaze_controller/max_velocity" subst_value="true">$(arg gaze_max_velocity)</rosparam>
  <rosparam param="gaze_controller" subst_value="true">$(arg gaze_params)</rosparam>
</launch>
