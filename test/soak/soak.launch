<!-- The soak run (make soak): the synthetic camera at 30 fps on the default scenario (a ball
     rolling round a square for ever, a hand passing at the start), the recogniser in a manager of
     its own (so that its resident memory is its own), and scripts/soak.py driving learn and forget
     and measuring. soak.py counts frames by their sequence numbers and reads the recogniser's own
     counters (diagnostics); roscpp's topic statistics stay off (enable_statistics): with them on,
     roscpp deadlocked the camera's manager within minutes (a bond heartbeat's publish and a statistics
     publish inside a subscription take the topic manager's and the subscription's locks in opposite
     order: a lock-order inversion in roscpp). -->
<launch>
  <arg name="duration" default="600" />
  <arg name="window" default="60" />
  <arg name="out" default="" />
  <arg name="soak_args" default="" />
  <!-- A nodelet's `nodelet load` client and its manager exchange bond heartbeats and unload the nodelet
       after 4 s without one. On a shared 2-core machine (load average 15 and more) that timed out in 3
       of 5 soak runs within 2 minutes. recognizer.launch loads the recogniser without a bond; the
       camera's loader (sim.launch) keeps its bond, whose heartbeat timeout the soak turns off
       (bondcpp's global switch) so that a starved camera is not unloaded either. -->
  <param name="/bond_disable_heartbeat_timeout" value="true" />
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
