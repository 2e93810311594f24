// The servo nodelets' parameter blocks, read once in onInit from the private node handle into the
// servo library's parameter structs (units as in config/servo.yaml; a parameter not set keeps the
// struct's default, or the default named here).
#pragma once
#include <string>

#include <ros/node_handle.h>

#include "neurodyn/servo/approach.h"
#include "neurodyn/servo/gaze_law.h"
#include "neurodyn/servo/grasp_law.h"
#include "neurodyn/servo/kinematics.h"
#include "neurodyn/servo/target_filter.h"

namespace neurodyn::ros_edge {

/// The URDF text: robot_description in the node's namespace, else in its private one. Throws
/// neurodyn::Error when neither holds it.
std::string robotDescription(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);

/// ~gain_at_zero, ~gain_at_infinity [1/s], ~slope_at_zero; unset ones keep `defaults`'.
servo::AdaptiveGainParams loadAdaptiveGain(const ros::NodeHandle& pnh, servo::AdaptiveGainParams defaults = {});

/// ~filter_position_noise [m], ~filter_acceleration_noise [m/s^2], ~filter_reset_distance [m]; the
/// filter forgets the target after max_gap_s without a measurement.
servo::TargetFilterParams loadTargetFilter(const ros::NodeHandle& pnh, double max_gap_s);

/// ~joint_limit_rho, ~joint_limit_rho1, ~joint_limit_lambda, ~goal_gain.
servo::JointLimitAvoidanceParams loadJointLimitAvoidance(const ros::NodeHandle& pnh);

/// The grasp approach's block: ~max_velocity (per joint [rad/s], default the URDF's limits; a value
/// not above 0 becomes 1), the grasp (~offset [m], ~yaw_offset [rad], ~symmetric_gripper,
/// ~max_tilt_deg, ~tilt_steps, ~table_z, ~table_margin [m]), the second look (~second_look,
/// ~look_height, ~look_aside [m], ~look_settle, ~look_window, ~look_wait_max [s]), the moved and stop
/// thresholds (~moved_tolerance [m], ~moved_tolerance_deg, ~stop_translation [m], ~stop_rotation_deg),
/// ~timeout [s] and the horizon of one tick of ~rate [Hz] (at least 1).
servo::ApproachParams loadApproach(const ros::NodeHandle& pnh, const servo::ChainKinematics& arm);

/// ~rate [Hz], at least 1 (the grasp approach's tick).
double loadRate(const ros::NodeHandle& pnh);

}  // namespace neurodyn::ros_edge
