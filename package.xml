<?xml version="1.0"?>
<package format="2">
  <name>neurodyn</name>
  <version>0.1.0</version>
  <description>
    One-shot object learning, recognition, pose estimation and tracking for a service robot,
    after Faubel and Schoener's neuro-dynamic architecture of pattern superposition stabilised
    by dynamic neural fields. A ROS-free core library, nodelets as thin wiring, ViSP controllers.
  </description>
  <maintainer email="dev@neurodyn.org">neurodyn developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>zlib</depend>

  <test_depend>gtest</test_depend>

  <!-- Issue 5: the simulation (OSMesa renderer, robot model, SyntheticCamera nodelet). -->
  <depend>libosmesa6-dev</depend>
  <depend>assimp</depend>
  <depend>urdf</depend>
  <depend>kdl_parser</depend>
  <depend>orocos_kdl</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>image_transport</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>image_geometry</test_depend>
  <test_depend>rostest</test_depend>
  <!-- End of issue 5's dependencies. -->

  <export>
    <nodelet plugin="${prefix}/sim_nodelets.xml" />
  </export>
</package>
