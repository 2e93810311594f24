// The nodelet neurodyn/GraspApproach: from the recognised object's pose on the table, a pre-grasp pose
// (servo/grasp_law.h: an offset above it along the table's normal, the gripper pointing down, its yaw
// along the object's), published as ~grasp_target for a real arm's motion stack; with ~drive_arm (the
// simulation) it also drives the arm there by position-based servoing (ViSP vpFeatureTranslation +
// vpFeatureThetaU, EYEINHAND_L_cVe_eJe, the arm's Jacobian from the URDF through KDL).
//
// In:  object_pose (geometry_msgs/PoseStamped, the recogniser's ~object_pose), recognition (when
//      ~require_recognition), joint_states, tf (workspace_frame vs the arm's base link).
// Out: ~grasp_target (geometry_msgs/PoseStamped in workspace_frame), arm/joint_velocity
//      (std_msgs/Float64MultiArray, the arm chain's joints, rad/s), ~state (std_msgs/String:
//      "idle: why", "approaching", "reached", "aborted: why").
// Every exit from approaching (reached, aborted, recognition lost, a stale pose, an exception) commands
// zero; in idle, reached and aborted every cycle commands zero too. A new target farther than
// 2 x the thresholds from the reached one starts a new approach. With ~latch_target the target is
// taken from the object pose when an approach starts and held, through aborts for lost recognition
// and once reached, until the object pose goes stale (no pose for max_age: the object is gone, and the
// next pose starts afresh): once the arm enters the camera's view it hides and drags the recogniser's
// estimate, which the arm would otherwise follow, and recognition flickers (each flicker would take a
// new, dragged target; test/ros/servo_grasp_recognized.test). The pose must still keep coming and
// recognition hold: a stale pose or LOST aborts as without it.
//
// Parameters (private): rate [Hz] (30), max_age [s] (1.0: the object pose's), workspace_frame
// (workspace), arm_base_link (base_link), gripper_link (gripper_frame), offset [m] (0.15),
// yaw_offset [rad] (0), symmetric_gripper (true), stop_translation [m] (0.002), stop_rotation_deg
// (0.5), timeout [s] (30: approaching longer aborts), max_velocity [rad/s] (URDF limits),
// gain_at_zero, gain_at_infinity, slope_at_zero (1.5, 0.6, 10), require_recognition (true),
// drive_arm (true), latch_target (false), robot_description.
#include <cmath>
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
#include <urdf/model.h>

#include "neurodyn/Recognition.h"
#include "neurodyn/core/error.h"
#include "neurodyn/servo/gating.h"
#include "neurodyn/servo/grasp_law.h"
#include "neurodyn/servo/kinematics.h"

namespace neurodyn {

class GraspApproach : public nodelet::Nodelet {
private:
  enum class Mode { Idle, Approaching, Reached, Aborted };
  void onInit() override;
  void onPose(const geometry_msgs::PoseStamped::ConstPtr& m);
  void onRecognition(const Recognition::ConstPtr& m);
  void onJoints(const sensor_msgs::JointState::ConstPtr& m);
  void tick(const ros::TimerEvent&);
  void stop(Mode mode, const std::string& why);  // zero command and a state; call with mutex_ held
  void sendZero();

  std::mutex mutex_;
  std::unique_ptr<servo::ChainKinematics> arm_;
  std::unique_ptr<servo::GraspLaw> law_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> listener_;
  servo::PreGraspParams pre_;
  std::string workspace_frame_, base_link_;
  double max_age_ = 1.0, stop_t_ = 0.002, stop_r_ = 0.5 * M_PI / 180, timeout_ = 30;
  bool require_recognition_ = true, drive_arm_ = true, latch_ = false, latched_ = false;
  std::vector<double> limits_, q_;
  std::vector<bool> have_q_;
  std::optional<Eigen::Isometry3d> object_w_, target_w_, reached_target_;
  ros::Time pose_stamp_, approach_start_;
  bool recognized_ = false, have_recognition_ = false;
  Mode mode_ = Mode::Idle;
  std::string last_state_;
  ros::Publisher cmd_pub_, state_pub_, target_pub_;
  ros::Subscriber pose_sub_, rec_sub_, joints_sub_;
  ros::Timer timer_;
};

void GraspApproach::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  std::string urdf_xml;
  if (!nh.getParam("robot_description", urdf_xml) && !pnh.getParam("robot_description", urdf_xml)) {
    NODELET_FATAL("GraspApproach: no robot_description parameter (the URDF)");
    return;
  }
  workspace_frame_ = pnh.param<std::string>("workspace_frame", "workspace");
  base_link_ = pnh.param<std::string>("arm_base_link", "base_link");
  try {
    arm_ = std::make_unique<servo::ChainKinematics>(urdf_xml, base_link_,
                                                    pnh.param<std::string>("gripper_link", "gripper_frame"));
  } catch (const std::exception& e) {
    NODELET_FATAL("GraspApproach: %s", e.what());
    return;
  }
  // Default velocity limits: the URDF's.
  urdf::Model model;
  limits_.assign(arm_->joints().size(), 1.0);
  if (model.initString(urdf_xml))
    for (std::size_t i = 0; i < arm_->joints().size(); ++i) {
      auto j = model.getJoint(arm_->joints()[i]);
      if (j && j->limits && j->limits->velocity > 0) limits_[i] = j->limits->velocity;
    }
  limits_ = pnh.param("max_velocity", limits_);
  if (limits_.size() != arm_->joints().size()) {
    NODELET_ERROR("GraspApproach: max_velocity needs %zu values; using 0.5 rad/s", arm_->joints().size());
    limits_.assign(arm_->joints().size(), 0.5);
  }
  servo::AdaptiveGainParams g{1.5, 0.6, 10.0};
  g.gain_at_zero = pnh.param("gain_at_zero", g.gain_at_zero);
  g.gain_at_infinity = pnh.param("gain_at_infinity", g.gain_at_infinity);
  g.slope_at_zero = pnh.param("slope_at_zero", g.slope_at_zero);
  law_ = std::make_unique<servo::GraspLaw>(g);
  pre_.offset_m = pnh.param("offset", pre_.offset_m);
  pre_.yaw_offset_rad = pnh.param("yaw_offset", pre_.yaw_offset_rad);
  pre_.symmetric_gripper = pnh.param("symmetric_gripper", pre_.symmetric_gripper);
  max_age_ = pnh.param("max_age", max_age_);
  stop_t_ = pnh.param("stop_translation", stop_t_);
  stop_r_ = pnh.param("stop_rotation_deg", 0.5) * M_PI / 180;
  timeout_ = pnh.param("timeout", timeout_);
  require_recognition_ = pnh.param("require_recognition", true);
  drive_arm_ = pnh.param("drive_arm", true);
  latch_ = pnh.param("latch_target", false);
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
  timer_ = nh.createTimer(ros::Duration(1.0 / std::max(pnh.param("rate", 30.0), 1.0)), &GraspApproach::tick, this);
}

void GraspApproach::onJoints(const sensor_msgs::JointState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < m->name.size() && i < m->position.size(); ++i)
    for (std::size_t k = 0; k < arm_->joints().size(); ++k)
      if (m->name[i] == arm_->joints()[k]) q_[k] = m->position[i], have_q_[k] = true;
}

void GraspApproach::onRecognition(const Recognition::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  have_recognition_ = true;
  recognized_ = m->state == Recognition::RECOGNIZED;
  if (!recognized_ && mode_ == Mode::Approaching) stop(Mode::Aborted, "recognition lost");  // at once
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
    object_w_ = w_M_f * f_M_o;
    pose_stamp_ = m->header.stamp;
  } catch (const std::exception& e) {
    NODELET_ERROR_THROTTLE(1.0, "GraspApproach: object pose: %s", e.what());
  }
}

void GraspApproach::sendZero() {
  std_msgs::Float64MultiArray cmd;
  cmd.data.assign(arm_->joints().size(), 0.0);
  if (drive_arm_) cmd_pub_.publish(cmd);
}

void GraspApproach::stop(Mode mode, const std::string& why) {
  sendZero();
  mode_ = mode;
  const char* names[] = {"idle", "approaching", "reached", "aborted"};
  std::string s = names[int(mode)];
  if (!why.empty()) s += ": " + why;
  if (s != last_state_) {
    std_msgs::String msg;
    msg.data = last_state_ = s;
    state_pub_.publish(msg);
    NODELET_INFO("GraspApproach: %s", s.c_str());
  }
}

void GraspApproach::tick(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    if (!object_w_) return stop(Mode::Idle, "no object pose yet");
    if (require_recognition_ && !(have_recognition_ && recognized_))
      return stop(mode_ == Mode::Approaching || mode_ == Mode::Aborted ? Mode::Aborted : Mode::Idle,
                  "recognition is not RECOGNIZED");
    if (!std::all_of(have_q_.begin(), have_q_.end(), [](bool b) { return b; }))
      return stop(Mode::Idle, "no joint_states yet");
    const Eigen::Isometry3d w_M_b =
        tf2::transformToEigen(tf_->lookupTransform(workspace_frame_, base_link_, ros::Time(0)));
    const Eigen::Isometry3d w_M_g = w_M_b * arm_->pose(q_);
    const bool stale = servo::isStale(ros::Time::now().toSec(), pose_stamp_.toSec(), max_age_);
    if (stale) latched_ = false;
    const bool held = latch_ && latched_ && target_w_;
    if (!stale) {
      if (!held) target_w_ = servo::preGraspPose(*object_w_, pre_, servo::yawOf(w_M_g.linear()));
      geometry_msgs::PoseStamped t;
      t.header.stamp = pose_stamp_;
      t.header.frame_id = workspace_frame_;
      t.pose = tf2::toMsg(*target_w_);
      target_pub_.publish(t);
    }
    if (!drive_arm_) return stop(Mode::Idle, "published ~grasp_target; drive_arm is off");
    if (stale) return stop(mode_ == Mode::Reached ? Mode::Reached : Mode::Aborted, "object pose is stale");
    const servo::PoseError e = servo::poseError(w_M_g, *target_w_);
    if (mode_ == Mode::Reached && reached_target_) {
      const servo::PoseError moved = servo::poseError(*reached_target_, *target_w_);
      if (moved.translation_m < 2 * stop_t_ && moved.rotation_rad < 2 * stop_r_) return stop(Mode::Reached, "");
    }
    if (mode_ == Mode::Aborted && last_state_.find("timeout") != std::string::npos)
      return stop(Mode::Aborted, "timeout");  // stays aborted until a restart
    if (e.translation_m < stop_t_ && e.rotation_rad < stop_r_) {
      reached_target_ = target_w_;
      return stop(Mode::Reached, "");
    }
    if (mode_ != Mode::Approaching) approach_start_ = ros::Time::now();
    if ((ros::Time::now() - approach_start_).toSec() > timeout_) return stop(Mode::Aborted, "timeout");
    const std::vector<double> v = servo::limitVelocity(
        law_->compute(w_M_b.inverse() * w_M_g, w_M_b.inverse() * *target_w_, arm_->jacobianInTip(q_)), limits_);
    std_msgs::Float64MultiArray cmd;
    cmd.data = v;
    cmd_pub_.publish(cmd);
    mode_ = Mode::Approaching;
    latched_ = latch_;
    if (last_state_ != "approaching") {
      std_msgs::String msg;
      msg.data = last_state_ = "approaching";
      state_pub_.publish(msg);
    }
  } catch (const std::exception& e) {
    NODELET_ERROR_THROTTLE(1.0, "GraspApproach: %s", e.what());
    stop(Mode::Aborted, std::string("error: ") + e.what());
  }
}

}  // namespace neurodyn

PLUGINLIB_EXPORT_CLASS(neurodyn::GraspApproach, nodelet::Nodelet)
