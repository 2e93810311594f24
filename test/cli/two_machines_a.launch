<!-- The robot's computer of test/cli/test_two_machines.sh (its own network namespace, ROS_IP its
     address there, the master on it): the robot's tf (robot_description, robot_state_publisher, the
     calibration) and the two controllers, as launch/robot.launch and launch/servo.launch give them.
     The grasp approach publishes ~grasp_target for a motion stack, as on a real robot (drive_arm
     false): the simulated arm, once over the object, would drag the recogniser's estimate with it. -->
<launch>
  <include file="$(find neurodyn)/launch/robot.launch" />
  <include file="$(find neurodyn)/launch/servo.launch">
    <arg name="drive_arm" value="false" />
  </include>
</launch>
