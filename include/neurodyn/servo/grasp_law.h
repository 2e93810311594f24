// neurodyn servo: the arm's approach to a pre-grasp pose (ROS-free).
//
// preGraspPose: an offset above the object along the table's normal (the workspace's z), the gripper's
// z axis pointing down onto the table and its x axis along the object's yaw.
// GraspLaw: position-based visual servoing with ViSP, vpFeatureTranslation(cdMc) and
// vpFeatureThetaU(cdRc) in EYEINHAND_L_cVe_eJe mode, the gripper frame as the controlled frame
// (cVe = identity) and the arm's Jacobian in the gripper frame (eJe) mapping to joint velocities.
// Given the joints and their limits, the law adds ViSP's joint-limit avoidance
// (vpServo::secondaryTaskJointLimitAvoidance) and, when a goal configuration is known (the inverse
// kinematics of the chosen grasp), a pull towards it (vpServo::secondaryTask), both in the null space
// of the pose task; the sum is then scaled as a whole so that no joint crosses its limit within the
// horizon (limitScale).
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

/// ViSP's joint-limit avoidance (Marey and Chaumette's): it acts once a joint is within rho of its
/// range from a limit, fully by rho * (1 + rho1) (vpServo::secondaryTaskJointLimitAvoidance).
struct JointLimitAvoidanceParams {
  bool enabled = true;
  double rho = 0.1;          ///< fraction of the range where the avoidance starts
  double rho1 = 0.3;         ///< fraction of rho over which it ramps up
  double lambda_tune = 0.7;  ///< its gain, relative to the primary task's velocity
  double goal_gain = 0.8;    ///< [1/s] pull towards the goal configuration, in the null space (0: off)
};

/// The largest s in [0, 1] such that q + s v horizon stays within [lower, upper] for every joint that
/// v moves towards a limit; a joint already beyond its limit may only move back (else s = 0).
double limitScale(const std::vector<double>& q, const std::vector<double>& v, const std::vector<double>& lower,
                  const std::vector<double>& upper, double horizon_s);

class GraspLaw {
public:
  explicit GraspLaw(const AdaptiveGainParams& gain = {1.5, 0.6, 10.0}, const JointLimitAvoidanceParams& jl = {});
  ~GraspLaw();
  void setGain(const AdaptiveGainParams& gain);
  void setJointLimitAvoidance(const JointLimitAvoidanceParams& jl) { jl_ = jl; }
  /// w_M_g: the gripper's pose, w_M_gd: the desired one (one common frame w); eJe: 6 x n, the arm's
  /// Jacobian in the gripper frame. Returns the n joint velocities [rad/s] of the pose task alone.
  std::vector<double> compute(const Eigen::Isometry3d& w_M_g, const Eigen::Isometry3d& w_M_gd,
                              const Eigen::MatrixXd& eJe);
  /// As above, with the joints q and their limits: the pose task plus the joint-limit avoidance and the
  /// pull towards `q_goal` (empty: none) in its null space, scaled so that no joint crosses its limit
  /// within `horizon_s`. Throws neurodyn::Error for vectors of the wrong length.
  std::vector<double> compute(const Eigen::Isometry3d& w_M_g, const Eigen::Isometry3d& w_M_gd,
                              const Eigen::MatrixXd& eJe, const std::vector<double>& q,
                              const std::vector<double>& lower, const std::vector<double>& upper,
                              const std::vector<double>& q_goal, double horizon_s);
  /// The scale limitScale() applied in the last compute() with limits (1: none needed).
  double lastLimitScale() const { return last_scale_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  JointLimitAvoidanceParams jl_;
  double last_scale_ = 1.0;
};

}  // namespace neurodyn::servo
