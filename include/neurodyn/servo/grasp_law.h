// neurodyn servo: the arm's approach to a pre-grasp pose (ROS-free).
//
// preGraspPose: an offset above the object along the table's normal (the workspace's z), the gripper's
// z axis pointing down onto the table and its x axis along the object's yaw.
// GraspLaw: position-based visual servoing with ViSP, vpFeatureTranslation(cdMc) and
// vpFeatureThetaU(cdRc) in EYEINHAND_L_cVe_eJe mode, the gripper frame as the controlled frame
// (cVe = identity) and the arm's Jacobian in the gripper frame (eJe) mapping to joint velocities.
#pragma once
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "neurodyn/servo/gaze_law.h"

namespace neurodyn::servo {

struct PreGraspParams {
  double offset_m = 0.15;       ///< above the object's table point, along the table normal [m]
  double yaw_offset_rad = 0.0;  ///< added to the object's yaw
  bool symmetric_gripper = true;  ///< yaw and yaw + pi grasp alike: take the one nearer the gripper's
};

/// Yaw [rad] of a rotation about the table normal (the angle of its x axis projected on the table).
double yawOf(const Eigen::Matrix3d& R);
/// The pre-grasp pose in the workspace frame. `workspace_T_object`: the object on the table (its yaw
/// about z); `gripper_yaw`: the gripper's present yaw, used when the gripper is symmetric.
Eigen::Isometry3d preGraspPose(const Eigen::Isometry3d& workspace_T_object, const PreGraspParams& p,
                               double gripper_yaw = 0.0);

/// Translation [m] and rotation [rad] between two poses.
struct PoseError {
  double translation_m = 0;
  double rotation_rad = 0;
};
PoseError poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

class GraspLaw {
public:
  explicit GraspLaw(const AdaptiveGainParams& gain = {1.5, 0.6, 10.0});
  ~GraspLaw();
  void setGain(const AdaptiveGainParams& gain);
  /// w_M_g: the gripper's pose, w_M_gd: the desired one (one common frame w); eJe: 6 x n, the arm's
  /// Jacobian in the gripper frame. Returns the n joint velocities [rad/s].
  std::vector<double> compute(const Eigen::Isometry3d& w_M_g, const Eigen::Isometry3d& w_M_gd,
                              const Eigen::MatrixXd& eJe);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace neurodyn::servo
