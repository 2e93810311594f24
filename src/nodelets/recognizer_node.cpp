// recognizer_node: the nodelet neurodyn/Recognizer in a process of its own (one code path).
//   rosrun neurodyn recognizer_node image:=/camera/image_raw _memory_dir:=/some/folder
#include <nodelet/loader.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "recognizer");
  nodelet::Loader loader(false);  // no manager services: this process runs one nodelet
  nodelet::M_string remappings(ros::names::getRemappings());
  nodelet::V_string my_argv(argv + 1, argv + argc);
  if (!loader.load(ros::this_node::getName(), "neurodyn/Recognizer", remappings, my_argv)) {
    ROS_FATAL("recognizer_node: could not load the nodelet neurodyn/Recognizer");
    return 1;
  }
  ros::spin();
  return 0;
}
