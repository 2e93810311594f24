// The nodelet neurodyn/GraspApproach: from the recognised object's pose on the table, the reachable
// grasp (servo/approach.h, servo/grasp_planner.h: among the object's equivalent grasps, the one KDL's
// joint-limited inverse kinematics reaches closest to the present joints, every link above the table),
// published as ~grasp_target for a real arm's motion stack; with ~drive_arm (the simulation) it also
// drives the arm there: to a look pose out of the camera's line of sight, a pause for the second look
// (a pose that moved beyond ~moved_tolerance since the first is refused), then the final descent, each
// leg ViSP position-based servoing with the joint-limit avoidance in the null space.
//
// In:  object_pose (geometry_msgs/PoseStamped, the recogniser's ~object_pose), recognition (when
//      ~require_recognition; its label picks ~symmetry_by_label), joint_states, tf (workspace_frame vs
//      the arm's base link and the camera frame).
// Out: ~grasp_target (geometry_msgs/PoseStamped in workspace_frame: the chosen pre-grasp),
//      arm/joint_velocity (std_msgs/Float64MultiArray, the arm chain's joints, rad/s), ~state
//      (std_msgs/String: "idle: why", "unreachable: why", "approaching", "approaching: second look",
//      "approaching: final descent", "reached", "aborted: why").
// Every exit from approaching commands zero, and so does every cycle in any other state. A target no
// equivalent grasp reaches is refused at its first cycle and the arm does not move. With ~latch_target
// the first look is held through aborts for lost recognition and stale poses and once reached, until
// no object pose has come for latch_release_after [s] (the object is gone; the next pose starts
// afresh); without it, a pose farther than the moved tolerance from the first look, once the approach
// has ended (reached, refused, aborted other than by timeout), plans anew. With ~drive_arm off every
// such pose plans anew (~grasp_target follows the object for the motion stack).
//
// Parameters (private), units in config/servo.yaml: rate, max_age, workspace_frame, arm_base_link,
// gripper_link, camera_frame, offset, yaw_offset, symmetric_gripper, symmetry, symmetry_by_label,
// max_tilt_deg, tilt_steps, table_z, table_margin, second_look, look_height, look_aside, look_settle,
// look_window, look_wait_max, moved_tolerance, moved_tolerance_deg, stop_translation,
// stop_rotation_deg, timeout, max_velocity, gain_at_zero, gain_at_infinity, slope_at_zero,
// joint_limit_rho, joint_limit_rho1, joint_limit_lambda, goal_gain, require_recognition, drive_arm,
// latch_target, latch_release_after, robot_description.
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>

#include <geometry_msgs/PoseStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "neurodyn/Recognition.h"
#include "neurodyn/core/error.h"
#include "neurodyn/ros/servo_params.h"
#include "neurodyn/servo/approach.h"
#include "neurodyn/servo/gating.h"
#include "neurodyn/servo/kinematics.h"

namespace neurodyn {

class GraspApproach : public nodelet::Nodelet {
private:
  void onInit() override;
  void onPose(const geometry_msgs::PoseStamped::ConstPtr& m);
  void onRecognition(const Recognition::ConstPtr& m);
  void onJoints(const sensor_msgs::JointState::ConstPtr& m);
  void tick(const ros::TimerEvent&);
  void publishState(const std::string& s);
  void sendZero();
  void command(const std::vector<double>& v);
  bool startApproach(const Eigen::Isometry3d& w_M_b);

  std::mutex mutex_;
  std::unique_ptr<servo::ChainKinematics> arm_;
  std::unique_ptr<servo::Approach> approach_;
  servo::ApproachParams params_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> listener_;
  std::string workspace_frame_, base_link_, camera_frame_;
  double max_age_ = 1.0, latch_release_after_ = 5.0;
  bool require_recognition_ = true, drive_arm_ = true, latch_ = false;
  int default_symmetry_ = 1;
  std::map<std::string, int> symmetry_by_label_;
  std::string label_;
  std::vector<double> q_;
  std::vector<bool> have_q_;
  std::optional<Eigen::Isometry3d> object_w_;
  ros::Time pose_stamp_;
  bool recognized_ = false, have_recognition_ = false, held_ = false;
  std::string last_state_;
  ros::Publisher cmd_pub_, state_pub_, target_pub_;
  ros::Subscriber pose_sub_, rec_sub_, joints_sub_;
  ros::Timer timer_;
};

void GraspApproach::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  workspace_frame_ = pnh.param<std::string>("workspace_frame", "workspace");
  base_link_ = pnh.param<std::string>("arm_base_link", "base_link");
  camera_frame_ = pnh.param<std::string>("camera_frame", "camera_optical_frame");
  double rate = 0;
  try {
    arm_ = std::make_unique<servo::ChainKinematics>(ros_edge::robotDescription(nh, pnh), base_link_,
                                                    pnh.param<std::string>("gripper_link", "gripper_frame"));
    params_ = ros_edge::loadApproach(pnh, *arm_);
    default_symmetry_ = pnh.param("symmetry", 1);
    pnh.getParam("symmetry_by_label", symmetry_by_label_);
    approach_ = std::make_unique<servo::Approach>(*arm_, params_, ros_edge::loadAdaptiveGain(pnh, {3.0, 1.0, 20.0}),
                                                  ros_edge::loadJointLimitAvoidance(pnh));
    rate = ros_edge::loadRate(pnh);
  } catch (const std::exception& e) {
    NODELET_FATAL("GraspApproach: %s", e.what());
    return;
  }
  max_age_ = pnh.param("max_age", max_age_);
  require_recognition_ = pnh.param("require_recognition", true);
  drive_arm_ = pnh.param("drive_arm", true);
  latch_ = pnh.param("latch_target", false);
  latch_release_after_ = pnh.param("latch_release_after", latch_release_after_);
  q_.assign(arm_->joints().size(), 0.0);
  have_q_.assign(arm_->joints().size(), false);
  tf_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10));
  listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_, nh);
  cmd_pub_ = nh.advertise<std_msgs::Float64MultiArray>("arm/joint_velocity", 10);
  state_pub_ = pnh.advertise<std_msgs::String>("state", 10, true);
  target_pub_ = pnh.advertise<geometry_msgs::PoseStamped>("grasp_target", 10, true);
  pose_sub_ = nh.subscribe("object_pose", 10, &GraspApproach::onPose, this);
  if (require_recognition_) rec_sub_ = nh.subscribe("recognition", 10, &GraspApproach::onRecognition, this);
  joints_sub_ = nh.subscribe("joint_states", 10, &GraspApproach::onJoints, this);
  // Last: the control cycle runs on the manager's worker threads at once, and its first state must
  // find the publishers there (a state published on none is lost, and the same state is not sent again).
  timer_ = nh.createTimer(ros::Duration(1.0 / rate), &GraspApproach::tick, this);
}

void GraspApproach::onJoints(const sensor_msgs::JointState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < m->name.size() && i < m->position.size(); ++i)
    for (std::size_t k = 0; k < arm_->joints().size(); ++k)
      if (m->name[i] == arm_->joints()[k] && std::isfinite(m->position[i])) q_[k] = m->position[i], have_q_[k] = true;
}

void GraspApproach::onRecognition(const Recognition::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  have_recognition_ = true;
  recognized_ = m->state == Recognition::RECOGNIZED;
  if (recognized_) label_ = m->label;
  if (!recognized_ && approach_ && approach_->approaching() && !held_) {  // at once, not at the next cycle
    approach_->pause();
    held_ = true;
    sendZero();
    publishState("aborted: recognition lost");
  }
}

void GraspApproach::onPose(const geometry_msgs::PoseStamped::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    ros::Time t = m->header.stamp;
    if (!tf_->canTransform(workspace_frame_, m->header.frame_id, t)) t = ros::Time(0);
    const Eigen::Isometry3d w_M_f =
        tf2::transformToEigen(tf_->lookupTransform(workspace_frame_, m->header.frame_id, t));
    Eigen::Isometry3d f_M_o;
    tf2::fromMsg(m->pose, f_M_o);
    const Eigen::Isometry3d w_M_o = w_M_f * f_M_o;
    if (!w_M_o.matrix().allFinite()) throw Error("the pose is not finite");
    object_w_ = w_M_o;
    pose_stamp_ = m->header.stamp;
    if (approach_) approach_->observe(pose_stamp_.toSec(), w_M_o);
  } catch (const std::exception& e) {
    NODELET_ERROR_THROTTLE(1.0, "GraspApproach: object pose: %s", e.what());
  }
}

void GraspApproach::sendZero() {
  if (drive_arm_) command(std::vector<double>(arm_->joints().size(), 0.0));
}

void GraspApproach::command(const std::vector<double>& v) {
  std_msgs::Float64MultiArray cmd;
  cmd.data = v;
  if (drive_arm_) cmd_pub_.publish(cmd);
}

void GraspApproach::publishState(const std::string& s) {
  if (s == last_state_) return;
  std_msgs::String msg;
  msg.data = last_state_ = s;
  state_pub_.publish(msg);
  NODELET_INFO("GraspApproach: %s", s.c_str());
}

bool GraspApproach::startApproach(const Eigen::Isometry3d& w_M_b) {
  std::optional<Eigen::Vector3d> cam;
  try {
    cam = tf2::transformToEigen(tf_->lookupTransform(workspace_frame_, camera_frame_, ros::Time(0))).translation();
  } catch (const std::exception&) {
    // no camera in tf: the look pose is only raised above the pre-grasp
  }
  auto it = symmetry_by_label_.find(label_);
  params_.grasp.symmetry = it != symmetry_by_label_.end() ? it->second : default_symmetry_;
  approach_->setSymmetry(params_.grasp.symmetry);
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = approach_->start(ros::Time::now().toSec(), *object_w_, q_, w_M_b, cam);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const servo::GraspPlan& plan = approach_->plan();
  if (ok)
    NODELET_INFO("GraspApproach: grasp planned in %.0f ms: %d of %d equivalent grasps reachable; yaw %.1f deg, tilt "
                 "%.0f deg, %.2f rad from the present joints, lowest link %.0f mm above the table; look pose %.0f mm "
                 "above it, %.1f deg clear of the line of sight", ms, plan.solved, plan.candidates,
                 plan.grasp.yaw_rad * 180 / M_PI, plan.grasp.tilt_rad * 180 / M_PI, plan.joint_distance,
                 plan.clearance_m * 1000,
                 (approach_->look().pose.translation() - plan.grasp.pre_grasp.translation()).norm() * 1000,
                 approach_->look().clearance_rad * 180 / M_PI);
  else
    NODELET_WARN("GraspApproach: planned in %.0f ms: %s", ms, plan.why.c_str());
  return ok;
}

void GraspApproach::tick(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  using Phase = servo::Approach::Phase;
  try {
    const double now = ros::Time::now().toSec();
    if (!object_w_) {
      sendZero();
      return publishState("idle: no object pose yet");
    }
    auto hold = [&](const std::string& why) {
      sendZero();
      if (approach_->approaching()) {
        approach_->pause();
        held_ = true;
        return publishState("aborted: " + why);
      }
      if (approach_->phase() == Phase::Idle) return publishState("idle: " + why);
      return publishState(approach_->state() + " (" + why + ")");
    };
    if (require_recognition_ && !(have_recognition_ && recognized_)) return hold("recognition is not RECOGNIZED");
    if (!std::all_of(have_q_.begin(), have_q_.end(), [](bool b) { return b; }))
      return hold("no joint_states yet");
    // Where the robot stands comes from tf (the calibration's static transform): until it is there,
    // the approach waits; a lookup that fails is no reason to give the target up.
    Eigen::Isometry3d w_M_b;
    try {
      w_M_b = tf2::transformToEigen(tf_->lookupTransform(workspace_frame_, base_link_, ros::Time(0)));
    } catch (const tf2::TransformException& e) {
      return hold("no transform " + workspace_frame_ + " -> " + base_link_ + " yet (" + e.what() + ")");
    }
    const bool stale = servo::isStale(now, pose_stamp_.toSec(), max_age_);
    // The latch outlives short gaps in the poses (the arm hides the object, a loaded recogniser
    // flickers): only an object gone for latch_release_after starts afresh.
    if (servo::isStale(now, pose_stamp_.toSec(), latch_release_after_) && !approach_->approaching()) {
      approach_->reset();
    }
    if (stale) {
      if (approach_->phase() == Phase::Reached) {
        sendZero();
        return publishState("reached: object pose is stale");
      }
      return hold("object pose is stale");
    }
    held_ = false;
    // A new plan: nothing planned yet, or (without the latch) the object moved beyond the tolerance
    // from the first look once the approach has ended.
    const Phase ph = approach_->phase();
    const Eigen::Isometry3d& first = approach_->firstLook();
    const bool moved =
        (object_w_->translation() - first.translation()).head<2>().norm() > params_.moved_tolerance_m ||
        servo::yawDifference(servo::yawOf(object_w_->linear()), servo::yawOf(first.linear()), params_.grasp.symmetry,
                             params_.grasp.two_finger) > params_.moved_tolerance_rad;
    bool plan_anew = ph == Phase::Idle;
    if (!latch_ && moved &&
        (ph == Phase::Reached || ph == Phase::Unreachable ||
         (ph == Phase::Aborted && approach_->state() != "aborted: timeout")))
      plan_anew = true;
    if (!drive_arm_ && moved) plan_anew = true;  // a motion stack's target follows the object
    if (plan_anew) startApproach(w_M_b);
    if (approach_->phase() != Phase::Unreachable && approach_->plan().reachable) {
      geometry_msgs::PoseStamped t;
      t.header.stamp = pose_stamp_;
      t.header.frame_id = workspace_frame_;
      t.pose = tf2::toMsg(approach_->plan().grasp.pre_grasp);
      target_pub_.publish(t);
    }
    if (!drive_arm_) {
      if (approach_->phase() == Phase::Unreachable) return publishState(approach_->state());
      return publishState("idle: published ~grasp_target; drive_arm is off");
    }
    const std::vector<double> v = approach_->step(now, q_, w_M_b);
    command(v);
    publishState(approach_->state());
  } catch (const std::exception& e) {
    NODELET_ERROR_THROTTLE(1.0, "GraspApproach: %s", e.what());
    sendZero();
    approach_->abort(std::string("error: ") + e.what());
    publishState(approach_->state());
  }
}

}  // namespace neurodyn

PLUGINLIB_EXPORT_CLASS(neurodyn::GraspApproach, nodelet::Nodelet)
