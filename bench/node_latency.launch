<!-- Latency of the recogniser nodelet, image message to recognition message (make bench-node):
     the nodelet's manager on core 0, the bench node that feeds and times it on core 1, a fresh memory.
     cpus:=0,1 threads:=2 gives the manager both cores and OpenCV two threads (the recogniser's
     `threads` parameter). Ends when the bench node is done (required). -->
<launch>
  <arg name="frames" default="1000" />
  <arg name="views" default="30" />
  <arg name="coil" default="" />
  <arg name="iterations_per_frame" default="3" />
  <arg name="cpus" default="0" />
  <arg name="threads" default="1" />
  <node pkg="nodelet" type="nodelet" name="bench_manager" args="manager" launch-prefix="taskset -c $(arg cpus)"
        output="screen" />
  <node pkg="nodelet" type="nodelet" name="recognizer" args="load neurodyn/Recognizer bench_manager"
        output="screen">
    <param name="memory_dir" value="/tmp/neurodyn_bench_$(anon memory)" />
    <param name="iterations_per_frame" value="$(arg iterations_per_frame)" />
    <param name="image_timeout" value="0" />
    <param name="threads" value="$(arg threads)" />
  </node>
  <node pkg="neurodyn" type="bench_node_latency" name="bench_node_latency" required="true" output="screen"
        launch-prefix="taskset -c 1">
    <param name="frames" value="$(arg frames)" />
    <param name="views" value="$(arg views)" />
    <param name="coil" value="$(arg coil)" />
  </node>
</launch>
