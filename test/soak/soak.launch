<!-- Issue 8's soak run (make soak): the synthetic camera at 30 fps on the default scenario (a ball
     rolling round a square for ever, a hand passing at the start), the recogniser in a manager of
     its own (so that its resident memory is its own), and scripts/soak.py driving learn and forget
     and measuring. -->
<launch>
  <arg name="duration" default="600" />
  <arg name="window" default="60" />
  <arg name="out" default="" />
  <include file="$(find neurodyn)/launch/sim.launch">
    <arg name="rate" value="30" />
  </include>
  <include file="$(find neurodyn)/launch/recognizer.launch">
    <arg name="image" value="/camera/image_raw" />
    <arg name="camera_info" value="/camera/camera_info" />
    <arg name="memory_dir" value="/tmp/neurodyn_soak_$(anon memory)" />
  </include>
  <node pkg="neurodyn" type="soak.py" name="soak" output="screen" required="true"
        args="--duration $(arg duration) --window $(arg window) --out '$(arg out)'" />
</launch>
