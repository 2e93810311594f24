<!-- Runs the evaluate tool on a manifest and ends when it is done:
       roslaunch neurodyn evaluate.launch manifest:=/path/manifest.csv out:=/tmp/results.csv
     The same as rosrun neurodyn evaluate; the recogniser nodelet's launch files come with it. -->
<launch>
  <arg name="manifest" />
  <arg name="mode" default="feedforward" />
  <arg name="config" default="$(find neurodyn)/config/recognizer.yaml" />
  <arg name="out" default="/tmp/neurodyn_results.csv" />
  <node pkg="neurodyn" type="evaluate" name="evaluate" output="screen" required="true"
        args="--manifest $(arg manifest) --mode $(arg mode) --config $(arg config) --out $(arg out)" />
</launch>
