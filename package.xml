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

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>nodelet</depend>
  <depend>image_transport</depend>
  <depend>cv_bridge</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>tf2_eigen</depend>
  <depend>image_geometry</depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>

  <!-- The simulation (OSMesa renderer, robot model, SyntheticCamera nodelet). -->
  <depend>libosmesa6-dev</depend>
  <depend>assimp</depend>
  <depend>urdf</depend>
  <depend>kdl_parser</depend>
  <depend>orocos_kdl</depend>
  <depend>pluginlib</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <!-- End of the simulation's dependencies. -->

  <!-- Servo (ViSP control laws), GazeController and GraspApproach nodelets. -->
  <depend>libvisp-dev</depend>
  <!-- End of the servo's dependencies. -->

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml" />
    <nodelet plugin="${prefix}/sim_nodelets.xml" />
    <nodelet plugin="${prefix}/servo_nodelets.xml" />
  </export>
</package>
