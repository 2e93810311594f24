<!-- Issue 8's soak run (make soak): the synthetic camera at 30 fps on the default scenario (a ball
     rolling round a square for ever, a hand passing at the start), the recogniser in a manager of
     its own (so that its resident memory is its own), and scripts/soak.py driving learn and forget
     and measuring. roscpp's topic statistics are on, in windows of about 1 s, so that soak.py can tell
     frames dropped in the recogniser's input queue from frames that never reached it. -->
<launch>
  <arg name="duration" default="600" />
  <arg name="window" default="60" />
  <arg name="out" default="" />
  <arg name="soak_args" default="" />
  <!-- A nodelet's `nodelet load` client and its manager exchange bond heartbeats and unload the nodelet
       after 4 s without one. On this shared 2-core machine (load average 15 and more while other work
       runs) that timed out in 3 of 5 soak runs within the first 2 minutes and unloaded the recogniser,
       so the soak measured nothing after it. The soak is about the recogniser, so it turns the
       heartbeat timeout off (bondcpp's global switch); recognizer.launch keeps the default. -->
  <param name="/bond_disable_heartbeat_timeout" value="true" />
  <param name="/enable_statistics" value="true" />
  <param name="/statistics_window_max_size" value="1" />
  <include file="$(find neurodyn)/launch/sim.launch">
    <arg name="rate" value="30" />
  </include>
  <include file="$(find neurodyn)/launch/recognizer.launch">
    <arg name="image" value="/camera/image_raw" />
    <arg name="camera_info" value="/camera/camera_info" />
    <arg name="memory_dir" value="/tmp/neurodyn_soak_$(anon memory)" />
  </include>
  <node pkg="neurodyn" type="soak.py" name="soak" output="screen" required="true"
        args="--duration $(arg duration) --window $(arg window) --out '$(arg out)' $(arg soak_args)" />
</launch>
