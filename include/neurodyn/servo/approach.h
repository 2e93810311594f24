// neurodyn servo: the grasp approach's phases, ROS-free (the GraspApproach nodelet only wires it).
//
// start(): the first look. The object's pose is planned for (grasp_planner.h: the reachable equivalent
// grasp closest to the present joints, and its look pose); none reaches: `unreachable: <why>` and the
// arm never moves. Else the arm goes
//   1. to the look pose ("approaching"): the pre-grasp raised and moved out of the camera's line of
//      sight to the object (without the second look, straight to 3.);
//   2. holds still there ("approaching: second look"): after look_settle it gathers the object's poses
//      for look_window and compares their median with the first look; one that moved farther than
//      moved_tolerance (position on the table, or yaw modulo the grasp's symmetry) is refused,
//      `aborted: target moved ...`, and no pose at all within look_wait_max is `aborted: no second look`;
//   3. the final descent to the pre-grasp pose ("approaching: final descent"), then `reached`.
// The transfer to the look pose moves along the straight line in joint space to its inverse-kinematics
// solution (inside the joints' limits from end to end, and free to change the arm's configuration,
// which no Cartesian law can: the reachable grasp nearest the present joints may lie on another
// elbow or wrist branch). The final descent is GraspLaw's position-based servoing with ViSP's
// joint-limit avoidance and a pull towards the pre-grasp's solution in the null space, scaled so
// that no joint crosses its limit. Both are then limited to the joints' velocities, then scaled so that no link point comes nearer the table than
// its margin within table_horizon; a command that cannot keep that (the arm already at the margin and
// the law going down) is refused: `aborted: ... below the table`. Time is passed in (seconds, one clock).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "neurodyn/servo/grasp_law.h"
#include "neurodyn/servo/grasp_planner.h"
#include "neurodyn/servo/kinematics.h"

namespace neurodyn::servo {

struct ApproachParams {
  GraspParams grasp;
  LookParams look;
  bool second_look = true;                ///< false: straight to the pre-grasp, no pause
  double look_settle_s = 0.5;             ///< [s] still at the look pose before poses count
  double look_window_s = 1.0;             ///< [s] poses gathered for the second look
  double look_wait_max_s = 4.0;           ///< [s] no pose by then: aborted
  double moved_tolerance_m = 0.03;        ///< [m] the second look this far from the first: refused
  double moved_tolerance_rad = 15 * M_PI / 180;  ///< [rad] likewise its yaw (modulo symmetry)
  double stop_translation_m = 0.002;      ///< [m] reached below this ...
  double stop_rotation_rad = 0.5 * M_PI / 180;   ///< ... and this [rad]
  double waypoint_translation_m = 0.01;   ///< [m] at the look pose below this ...
  double waypoint_rotation_rad = 2 * M_PI / 180;  ///< ... and this [rad]
  double transfer_gain = 2.0;             ///< [1/s] the transfer to the look pose, in joint space
  double timeout_s = 30.0;                ///< [s] from start (or resume) to reached
  double horizon_s = 1.0 / 30;            ///< [s] the joint limits' look-ahead (one control cycle)
  double table_horizon_s = 0.1;           ///< [s] the table's look-ahead
  std::vector<double> max_velocity;       ///< [rad/s] per joint (empty: the URDF's)
};

/// The largest s in [0, 1] such that the joints moved by s v horizon keep every moving link point
/// `margin` above the table plane z = table_z (workspace; the chain's base at w_M_b), or at least no
/// lower than now; 0 when no s > 0 does (the command must be refused). `ahead`: the lowest point
/// after the full command.
double tableScale(const ChainKinematics& arm, const std::vector<double>& q, const std::vector<double>& v,
                  const Eigen::Isometry3d& w_M_b, double table_z, double margin, double horizon_s,
                  Clearance* ahead = nullptr);

class Approach {
public:
  enum class Phase { Idle, Unreachable, ToLook, Looking, Descending, Reached, Aborted };

  Approach(const ChainKinematics& arm, const ApproachParams& p, const AdaptiveGainParams& gain = {3.0, 1.0, 20.0},
           const JointLimitAvoidanceParams& jl = {});

  /// The first look: the object at w_M_o (workspace), the arm at q, its base at w_M_b, the camera at
  /// w_p_camera (none: the look pose is only raised). Plans and starts; false when unreachable.
  bool start(double t, const Eigen::Isometry3d& w_M_o, const std::vector<double>& q, const Eigen::Isometry3d& w_M_b,
             const std::optional<Eigen::Vector3d>& w_p_camera);
  /// An object pose seen at t (the second look uses those after the arm stopped).
  void observe(double t, const Eigen::Isometry3d& w_M_o);
  /// One control cycle at t: the joint velocities to command [rad/s] (zeros unless approaching).
  std::vector<double> step(double t, const std::vector<double>& q, const Eigen::Isometry3d& w_M_b);
  /// Holds still without forgetting the plan (recognition lost, a stale pose); the next step resumes,
  /// its timeout counted afresh (a second look restarts).
  void pause();
  void abort(const std::string& why);
  void reset();
  /// The object's turn symmetry order for the next start() (GraspParams::symmetry).
  void setSymmetry(int n) { p_.grasp.symmetry = n; }

  Phase phase() const { return phase_; }
  bool approaching() const { return phase_ == Phase::ToLook || phase_ == Phase::Looking || phase_ == Phase::Descending; }
  /// "idle", "unreachable: why", "approaching", "approaching: second look", "approaching: final
  /// descent", "reached", "aborted: why".
  std::string state() const;
  const GraspPlan& plan() const { return plan_; }
  const LookPlan& look() const { return look_; }
  const Eigen::Isometry3d& firstLook() const { return first_look_; }
  /// The second look's median pose and how far it was from the first (after Looking).
  std::optional<Eigen::Isometry3d> secondLook() const { return second_look_; }
  double planSeconds() const { return plan_s_; }  ///< wall time the last start() took [s] (set by the caller)
  void setPlanSeconds(double s) { plan_s_ = s; }

private:
  std::vector<double> drive(const std::vector<double>& q, const Eigen::Isometry3d& w_M_b,
                            const Eigen::Isometry3d& w_M_target, const std::vector<double>& q_goal, bool cartesian);

  const ChainKinematics& arm_;
  ApproachParams p_;
  GraspLaw law_;
  Phase phase_ = Phase::Idle;
  std::string why_;
  GraspPlan plan_;
  LookPlan look_;
  Eigen::Isometry3d first_look_ = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> second_look_;
  std::vector<std::pair<double, Eigen::Isometry3d>> looks_;
  double t_start_ = 0, t_look_ = 0, plan_s_ = 0;
  bool resume_ = false;
};

}  // namespace neurodyn::servo
