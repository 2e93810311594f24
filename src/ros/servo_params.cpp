#include "neurodyn/ros/servo_params.h"

#include <algorithm>
#include <cmath>

#include "neurodyn/core/error.h"

namespace neurodyn::ros_edge {

std::string robotDescription(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) {
  std::string urdf;
  if (!nh.getParam("robot_description", urdf) && !pnh.getParam("robot_description", urdf))
    throw Error("no robot_description parameter (the URDF)");
  return urdf;
}

servo::AdaptiveGainParams loadAdaptiveGain(const ros::NodeHandle& pnh, servo::AdaptiveGainParams g) {
  g.gain_at_zero = pnh.param("gain_at_zero", g.gain_at_zero);
  g.gain_at_infinity = pnh.param("gain_at_infinity", g.gain_at_infinity);
  g.slope_at_zero = pnh.param("slope_at_zero", g.slope_at_zero);
  return g;
}

servo::TargetFilterParams loadTargetFilter(const ros::NodeHandle& pnh, double max_gap_s) {
  servo::TargetFilterParams fp;
  fp.position_noise = pnh.param("filter_position_noise", fp.position_noise);
  fp.acceleration_noise = pnh.param("filter_acceleration_noise", fp.acceleration_noise);
  fp.reset_distance = pnh.param("filter_reset_distance", fp.reset_distance);
  fp.max_gap = max_gap_s;
  return fp;
}

servo::JointLimitAvoidanceParams loadJointLimitAvoidance(const ros::NodeHandle& pnh) {
  servo::JointLimitAvoidanceParams jl;
  jl.rho = pnh.param("joint_limit_rho", jl.rho);
  jl.rho1 = pnh.param("joint_limit_rho1", jl.rho1);
  jl.lambda_tune = pnh.param("joint_limit_lambda", jl.lambda_tune);
  jl.goal_gain = pnh.param("goal_gain", jl.goal_gain);
  return jl;
}

double loadRate(const ros::NodeHandle& pnh) { return std::max(pnh.param("rate", 30.0), 1.0); }

servo::ApproachParams loadApproach(const ros::NodeHandle& pnh, const servo::ChainKinematics& arm) {
  servo::ApproachParams p;
  const double deg = M_PI / 180;
  p.max_velocity = pnh.param("max_velocity", arm.maxVelocity());
  for (double& v : p.max_velocity)
    if (!(v > 0)) v = 1.0;
  p.grasp.offset_m = pnh.param("offset", p.grasp.offset_m);
  p.grasp.yaw_offset_rad = pnh.param("yaw_offset", p.grasp.yaw_offset_rad);
  p.grasp.two_finger = pnh.param("symmetric_gripper", p.grasp.two_finger);
  p.grasp.max_tilt_rad = pnh.param("max_tilt_deg", 30.0) * deg;
  p.grasp.tilt_steps = pnh.param("tilt_steps", p.grasp.tilt_steps);
  p.grasp.table_z_m = pnh.param("table_z", p.grasp.table_z_m);
  p.grasp.table_margin_m = pnh.param("table_margin", p.grasp.table_margin_m);
  p.second_look = pnh.param("second_look", p.second_look);
  p.look.height_m = pnh.param("look_height", p.look.height_m);
  p.look.aside_m = pnh.param("look_aside", p.look.aside_m);
  p.look_settle_s = pnh.param("look_settle", p.look_settle_s);
  p.look_window_s = pnh.param("look_window", p.look_window_s);
  p.look_wait_max_s = pnh.param("look_wait_max", p.look_wait_max_s);
  p.moved_tolerance_m = pnh.param("moved_tolerance", p.moved_tolerance_m);
  p.moved_tolerance_rad = pnh.param("moved_tolerance_deg", 15.0) * deg;
  p.stop_translation_m = pnh.param("stop_translation", p.stop_translation_m);
  p.stop_rotation_rad = pnh.param("stop_rotation_deg", 0.5) * deg;
  p.timeout_s = pnh.param("timeout", p.timeout_s);
  p.horizon_s = 1.0 / loadRate(pnh);
  return p;
}

}  // namespace neurodyn::ros_edge
