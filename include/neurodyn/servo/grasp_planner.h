// neurodyn servo: which grasp of an object the arm can reach, before it moves (ROS-free).
//
// The equivalent grasps of an object on the table: its turn-symmetric yaws (symmetry order n: alike
// modulo 360/n degrees; 0: any angle, sampled), the gripper turned half a circle (a two-finger
// gripper), and the approach tilted from vertical up to max_tilt, its approach direction leaning away
// from the arm's shoulder (or 45 degrees to either side of that, or towards it). Each grasp's pre-grasp pose lies `offset`
// back from the object's table point along its approach axis (the gripper's z), so a vertical grasp is
// preGraspPose(). The plan checks each with KDL's joint-limited inverse kinematics
// (ChainKinematics::inverse), seeded from the present joints, and with the table: every link point
// at the solution must stay `table_margin` above the table plane. Of the reachable grasps of the least
// tilted tier that has one, it takes the one closest to the present joints.
//
// The look pose (lookPose): where the arm pauses for the second look before its final descent, the
// pre-grasp raised by look_height and moved aside so that no link stands between the camera and the
// object: of its candidates (raised only, then 1 and 2 times aside to either side), the first whose
// links keep min_clearance from the camera's line of sight to the object, else the clearest.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "neurodyn/servo/kinematics.h"

namespace neurodyn::servo {

struct GraspParams {
  double offset_m = 0.15;            ///< pre-grasp back from the object's table point, along the approach [m]
  double yaw_offset_rad = 0.0;       ///< added to the object's yaw
  bool two_finger = true;            ///< the gripper turned by half a circle grasps alike
  int symmetry = 1;                  ///< the object's turn symmetry order (1: none, 0: any angle)
  double any_angle_step_rad = M_PI / 6;  ///< yaw sampling for symmetry 0
  double max_tilt_rad = M_PI / 6;    ///< approach tilted from vertical up to this [rad] ...
  int tilt_steps = 3;                ///< ... in this many steps (0: vertical only)
  double table_margin_m = 0.02;      ///< every link point this far above the table [m]
  double table_z_m = 0.0;            ///< the table plane z = table_z in the workspace [m]
};

struct Grasp {
  Eigen::Isometry3d pre_grasp = Eigen::Isometry3d::Identity();  ///< workspace frame
  double yaw_rad = 0;      ///< the gripper's x on the table
  double tilt_rad = 0;     ///< the approach from vertical
  double azimuth_rad = 0;  ///< the direction the approach leans to, on the table
};

/// The equivalent grasps of the object at w_M_o, by tilt tier (tier 0: vertical). `away`: the table
/// direction the tilted approaches lean to (from the shoulder to the object); its sides at +-45 degrees
/// and its opposite (towards the shoulder, for an object close to it) are tried too.
std::vector<std::vector<Grasp>> equivalentGrasps(const Eigen::Isometry3d& w_M_o, const GraspParams& p,
                                                 const Eigen::Vector2d& away);

struct GraspPlan {
  bool reachable = false;
  std::string why;              ///< when not reachable: the reason of the grasp that came closest
  Grasp grasp;                  ///< the chosen one
  std::vector<double> q;        ///< its joint values (inverse kinematics)
  int candidates = 0, solved = 0;  ///< grasps tried, and of them reachable
  double joint_distance = 0;    ///< from the present joints [rad]
  double clearance_m = 0;       ///< its lowest link point above the table [m]
};

/// The reachable grasp closest to the present joints q (see above). w_M_b: the chain's base in the
/// workspace.
GraspPlan planGrasp(const ChainKinematics& arm, const Eigen::Isometry3d& w_M_b, const Eigen::Isometry3d& w_M_o,
                    const std::vector<double>& q, const GraspParams& p);

struct LookParams {
  double height_m = 0.10;  ///< above the pre-grasp [m]
  double aside_m = 0.15;   ///< candidates 1 and 2 times this far to either side of the line of sight [m]
  double min_clearance_rad = 10 * M_PI / 180;  ///< the nearest candidate this clear is taken
};

struct LookPlan {
  bool reachable = false;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< workspace frame
  std::vector<double> q;
  double clearance_rad = 0;  ///< the smallest angle at the camera between the object and a link point
};

/// The look pose for `grasp` (solved at q_grasp), the camera at w_p_camera; see above.
LookPlan lookPose(const ChainKinematics& arm, const Eigen::Isometry3d& w_M_b, const Grasp& grasp,
                  const std::vector<double>& q_grasp, const Eigen::Vector3d& w_p_object,
                  const Eigen::Vector3d& w_p_camera, const LookParams& lp, const GraspParams& p);

/// The smallest angle [rad] at the camera between the direction to the object and the direction to a
/// link point nearer the camera than the object (points behind it hide nothing).
double sightClearance(const std::vector<Eigen::Vector3d>& link_points, const Eigen::Vector3d& w_p_object,
                      const Eigen::Vector3d& w_p_camera);

/// The difference of two yaws [rad] modulo the grasp's symmetry (the object's order n, and half a turn
/// for a two-finger gripper), in [0, pi].
double yawDifference(double a, double b, int symmetry, bool two_finger);

}  // namespace neurodyn::servo
