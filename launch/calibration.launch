<!-- Where the robot stands in the workspace, from the calibration file, as a static tf2
     transform workspace -> base_link (scripts/publish_calibration.py), so that the table plane is known
     in the camera frame at every head pose (tf chains it with the head's joints).
       roslaunch neurodyn calibration.launch calibration:=/path/to/calibration.yaml
     The file is what `rosrun neurodyn calibrate _output:=...` writes (parent_frame, child_frame,
     translation [m], rotation_xyzw); default the package's config/calibration.yaml. The node is
     required: a missing or malformed file stops the launch with a message naming it.
     Included by launch/robot.launch (and so by sim.launch). The robot's URDF must be rooted at
     base_link, with no workspace link of its own, or base_link would have two parents. -->
<launch>
  <arg name="calibration" default="$(find neurodyn)/config/calibration.yaml" />
  <node pkg="neurodyn" type="publish_calibration.py" name="calibration_publisher" required="true"
        output="screen">
    <param name="file" value="$(arg calibration)" />
  </node>
</launch>
