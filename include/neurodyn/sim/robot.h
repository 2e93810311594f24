// neurodyn sim: the simulated robot's joints and kinematics, from its URDF (urdf/neurodyn_robot.urdf).
//
// ROS-free apart from parsing: urdf and kdl_parser read the file, KDL computes forward kinematics; no
// roscore is involved. Joints move at commanded velocities, each clamped to its velocity limit, and
// stop at their position limits. Time is passed in (dt), never read from a clock.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "neurodyn/sim/scene.h"

namespace neurodyn::sim {

struct JointInfo {
  std::string name;
  double lower = 0, upper = 0;  ///< [rad]
  double max_velocity = 0;      ///< [rad/s]
};

/// The joint groups that take velocity commands, in command order.
const std::vector<std::string>& headJoints();  ///< head_pan_joint, head_tilt_joint
const std::vector<std::string>& armJoints();   ///< arm_joint_1 .. arm_joint_7

class Robot {
public:
  /// Parses URDF text; throws neurodyn::Error when it does not parse or lacks a head or arm joint.
  static Robot fromUrdf(const std::string& urdf_xml, const std::string& origin = "URDF");
  static Robot fromFile(const std::string& path);
  Robot(Robot&&) noexcept;
  Robot& operator=(Robot&&) noexcept;
  ~Robot();

  /// Every movable joint, in URDF order (the order of joint_states).
  const std::vector<JointInfo>& joints() const { return joints_; }
  const std::vector<double>& positions() const { return q_; }
  double position(const std::string& joint) const;
  /// Sets a joint, clamped to its limits.
  void setPosition(const std::string& joint, double q);

  /// Velocity command for a group (headJoints() or armJoints() order). Throws neurodyn::Error for a
  /// vector of another length or a non-finite value. The command holds until replaced or stop().
  void command(const std::vector<std::string>& group, const std::vector<double>& velocity);
  void stop();
  /// Integrates the commands over dt [s]; returns the velocities actually applied (URDF order).
  std::vector<double> step(double dt);

  /// Where the URDF's root (base_link) stands in the workspace; identity until set. The simulation
  /// sets its ground truth here (Scenario::workspace_T_base), never the calibration's estimate.
  void setBasePose(const Eigen::Isometry3d& workspace_T_base) { workspace_T_base_ = workspace_T_base; }
  const Eigen::Isometry3d& basePose() const { return workspace_T_base_; }
  /// Pose of `frame` in the workspace (basePose() times the kinematics from the URDF's root) at the
  /// current joint positions.
  Eigen::Isometry3d pose(const std::string& frame) const;
  /// camera_optical_frame in workspace.
  Eigen::Isometry3d cameraPose() const { return pose("camera_optical_frame"); }

  /// Turns the head so that the camera's optical axis passes through `target` (workspace) as near
  /// as the joint limits allow; returns the remaining angle off the axis [rad].
  double lookAt(const Eigen::Vector3d& target);

  /// The URDF's root link (base_link).
  const std::string& rootFrame() const { return root_; }

  /// The URDF's box, cylinder and sphere visuals of the links whose names start with one of
  /// `prefixes`, placed at the current joint positions, for the renderer (named after their links).
  std::vector<Placement> visuals(const std::vector<std::string>& prefixes) const;

private:
  Robot();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  struct Visual {
    std::string link;
    Eigen::Isometry3d link_T_visual;  // to the model's base centre (models stand on z = 0)
    ObjectSpec spec;
  };
  std::vector<Visual> visuals_;
  std::vector<JointInfo> joints_;
  std::vector<double> q_, v_cmd_;
  std::string root_;
  Eigen::Isometry3d workspace_T_base_ = Eigen::Isometry3d::Identity();
  int index(const std::string& joint) const;
};

}  // namespace neurodyn::sim
