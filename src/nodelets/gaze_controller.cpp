// The nodelet neurodyn/GazeController: keeps the recognised object in the centre of the view by
// image-based visual servoing of the pan-tilt head (servo/gaze_law.h: ViSP vpServo, EYEINHAND_L_cVe_eJe,
// one vpFeaturePoint, vpAdaptiveGain). Wiring only; the decisions are servo/gating.h.
//
// In:  recognition (neurodyn/Recognition), camera_info, joint_states, tf (camera vs the head's end
//      link; the camera in the workspace for the table plane).
// Out: head/joint_velocity (std_msgs/Float64MultiArray, the head chain's joints in URDF order, rad/s),
//      ~state (std_msgs/String: "tracking" or why it holds still).
// Each RECOGNIZED message's pixel is normalised with camera_info (image_geometry, rectified) and its
// viewing ray, at the image's stamp, is cut with the table plane z = table_z of workspace_frame: that
// point is the object, measured at the image's stamp. A constant-velocity Kalman filter of these
// points (servo/target_filter.h) gives the object's position and velocity on the table. Every cycle
// (~rate) the filtered point, carried to now by its velocity, is brought into the camera frame at the
// head's present pose (tf), which gives the feature (x, y) and its depth Z: the head's motion since
// the image was taken and the object's own motion since then are both accounted for. A message of
// another state, an estimate older than ~max_age, or any missing input command zero at once.
//
// Parameters (private): rate [Hz] (30), max_age [s] (0.5), workspace_frame (workspace), table_z [m]
// (0), head_base_link (head_mount), head_end_link (head_tilt_link), max_velocity [rad/s] ([1.0, 1.0]),
// gain_at_zero, gain_at_infinity [1/s], slope_at_zero (4.0, 1.5, 30; config/servo.yaml sets 3.0 at
// zero, see the README), enabled (true), filter_position_noise [m], filter_acceleration_noise
// [m/s^2], filter_reset_distance [m] (servo/target_filter.h), filter (true; false: the last measured
// point as it is, not carried forward), feedforward (true: the filtered table
// velocity is fed forward as ViSP's moving-target term, once the object is within
// feedforward_max_error [px] of the centre), and robot_description (the URDF, for the head's Jacobian).
#include <algorithm>
#include <mutex>
#include <optional>

#include <geometry_msgs/PointStamped.h>
#include <image_geometry/pinhole_camera_model.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "neurodyn/Recognition.h"
#include "neurodyn/core/error.h"
#include "neurodyn/ros/servo_params.h"
#include "neurodyn/ros/table_geometry.h"
#include "neurodyn/servo/gating.h"
#include "neurodyn/servo/gaze_law.h"
#include "neurodyn/servo/kinematics.h"
#include "neurodyn/servo/target_filter.h"

namespace neurodyn {

class GazeController : public nodelet::Nodelet {
private:
  void onInit() override;
  void onRecognition(const Recognition::ConstPtr& m);
  void onJoints(const sensor_msgs::JointState::ConstPtr& m);
  void tick(const ros::TimerEvent&);
  void publish(const std::vector<double>& v, const std::string& state);

  std::mutex mutex_;
  std::mutex publish_mutex_;  // orders the commands of tick() and onRecognition(); taken before mutex_
  std::unique_ptr<servo::ChainKinematics> head_;
  std::unique_ptr<servo::GazeLaw> law_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> listener_;
  image_geometry::PinholeCameraModel camera_;
  bool have_info_ = false;
  std::string camera_frame_, end_link_, workspace_frame_;
  double table_z_ = 0, max_age_ = 0.5;
  bool enabled_ = true;
  std::vector<double> limits_, q_;
  std::vector<bool> have_q_;
  Recognition::ConstPtr last_;
  std::optional<Eigen::Vector3d> target_w_;  // the last measured table point, workspace frame
  cv::Point2d m_px_;  // the last recognised pixel
  servo::TargetFilter filter_;  // of the table points: position and velocity on the table
  bool feedforward_ = true;
  bool filter_position_ = true;  // false: the last measured point, as it is
  double ff_max_error_ = 20.0;  // [px]
  std::string target_error_;
  ros::Publisher cmd_pub_, state_pub_;
  ros::Subscriber rec_sub_, info_sub_, joints_sub_;
  ros::Timer timer_;
};

void GazeController::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  try {
    head_ = std::make_unique<servo::ChainKinematics>(ros_edge::robotDescription(nh, pnh),
                                                     pnh.param<std::string>("head_base_link", "head_mount"),
                                                     end_link_ = pnh.param<std::string>("head_end_link", "head_tilt_link"));
  } catch (const std::exception& e) {
    NODELET_FATAL("GazeController: %s", e.what());
    return;
  }
  law_ = std::make_unique<servo::GazeLaw>(ros_edge::loadAdaptiveGain(pnh));
  max_age_ = pnh.param("max_age", 0.5);
  workspace_frame_ = pnh.param<std::string>("workspace_frame", "workspace");
  table_z_ = pnh.param("table_z", 0.0);
  enabled_ = pnh.param("enabled", true);
  feedforward_ = pnh.param("feedforward", true);
  filter_position_ = pnh.param("filter", true);
  try {
    filter_ = servo::TargetFilter(ros_edge::loadTargetFilter(pnh, max_age_));
  } catch (const std::exception& e) {
    NODELET_ERROR("GazeController: %s; using the filter's defaults", e.what());
  }
  ff_max_error_ = pnh.param("feedforward_max_error", ff_max_error_);
  limits_ = pnh.param("max_velocity", std::vector<double>(head_->joints().size(), 1.0));
  if (limits_.size() != head_->joints().size()) {
    NODELET_ERROR("GazeController: max_velocity needs %zu values; using 1.0 rad/s", head_->joints().size());
    limits_.assign(head_->joints().size(), 1.0);
  }
  q_.assign(head_->joints().size(), 0.0);
  have_q_.assign(head_->joints().size(), false);
  tf_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10));
  listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_, nh);
  cmd_pub_ = nh.advertise<std_msgs::Float64MultiArray>("head/joint_velocity", 10);
  state_pub_ = pnh.advertise<std_msgs::String>("state", 10, true);
  rec_sub_ = nh.subscribe("recognition", 10, &GazeController::onRecognition, this);
  info_sub_ = nh.subscribe<sensor_msgs::CameraInfo>("camera_info", 1, [this](const auto& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    camera_.fromCameraInfo(m);
    camera_frame_ = m->header.frame_id;
    have_info_ = true;
  });
  joints_sub_ = nh.subscribe("joint_states", 10, &GazeController::onJoints, this);
  const double rate = pnh.param("rate", 30.0);
  timer_ = nh.createTimer(ros::Duration(1.0 / std::max(rate, 1.0)), &GazeController::tick, this);
  NODELET_INFO("GazeController: head joints %s, %s at %.0f Hz", head_->joints().front().c_str(),
               head_->joints().back().c_str(), rate);
}

void GazeController::onJoints(const sensor_msgs::JointState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < m->name.size() && i < m->position.size(); ++i)
    for (std::size_t k = 0; k < head_->joints().size(); ++k)
      if (m->name[i] == head_->joints()[k]) q_[k] = m->position[i], have_q_[k] = true;
}

void GazeController::onRecognition(const Recognition::ConstPtr& m) {
  bool hold = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = m;
    target_w_.reset();
    if (m->state != Recognition::RECOGNIZED) {
      hold = true;
      filter_.reset();
    } else if (have_info_) {
      // The object's table point from the viewing ray at the image's stamp (latest tf if not yet there).
      try {
        const std::string frame = m->header.frame_id.empty() ? camera_frame_ : m->header.frame_id;
        ros::Time t = m->header.stamp;
        if (!tf_->canTransform(workspace_frame_, frame, t)) t = ros::Time(0);
        const Eigen::Isometry3d w_M_c = tf2::transformToEigen(tf_->lookupTransform(workspace_frame_, frame, t));
        const ros_edge::TablePose p =
            ros_edge::imageToTable(camera_, w_M_c, cv::Point2d(m->x, m->y), m->angle, table_z_);
        if (p.valid) {
          target_w_ = p.position;
          m_px_ = cv::Point2d(m->x, m->y);
          filter_.update(m->header.stamp.toSec(), p.position.head<2>());
        }
        else
          target_error_ = p.error;
      } catch (const std::exception& e) {
        target_error_ = e.what();
      }
    }
  }
  // Not RECOGNIZED: zero at once, not at the next tick.
  if (hold) {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    publish(std::vector<double>(head_->joints().size(), 0.0), servo::holdName(servo::Hold::NotRecognized));
  }
}

void GazeController::publish(const std::vector<double>& v, const std::string& state) {
  std_msgs::Float64MultiArray cmd;
  cmd.data = v;
  cmd_pub_.publish(cmd);
  std_msgs::String s;
  s.data = state;
  state_pub_.publish(s);
}

void GazeController::tick(const ros::TimerEvent&) {
  std::vector<double> v(head_->joints().size(), 0.0);
  std::string state;
  // Held until the command is published: a tick computed on a RECOGNIZED estimate must not publish
  // after onRecognition() has published the zero of a newer, other state.
  std::lock_guard<std::mutex> lock(publish_mutex_);
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    servo::GateInput in;
    in.enabled = enabled_;
    in.have_estimate = bool(last_);
    in.recognized = last_ && last_->state == Recognition::RECOGNIZED;
    in.stale = last_ && servo::isStale(ros::Time::now().toSec(), last_->header.stamp.toSec(), max_age_);
    in.have_camera_info = have_info_;
    in.have_joint_states = std::all_of(have_q_.begin(), have_q_.end(), [](bool b) { return b; });
    in.have_transform = bool(target_w_);
    const servo::Hold hold = servo::gate(in);
    if (hold != servo::Hold::None) {
      state = servo::holdName(hold);
      if (hold == servo::Hold::NoTransform && !target_error_.empty()) state += ": " + target_error_;
    } else {
      // The table point in the camera at the head's present pose: feature x, y and depth Z.
      const Eigen::Isometry3d c_M_w =
          tf2::transformToEigen(tf_->lookupTransform(camera_frame_, workspace_frame_, ros::Time(0)));
      const Eigen::Isometry3d c_M_e =
          tf2::transformToEigen(tf_->lookupTransform(camera_frame_, end_link_, ros::Time(0)));
      // The filtered table point carried to now by the filtered velocity, which is also fed forward
      // through the task's Jacobian (ViSP's moving-target term), once the object is near the centre.
      const double now = std::min(ros::Time::now().toSec(), filter_.stamp() + max_age_);
      const Eigen::Vector2d xy = filter_position_ ? filter_.position(now) : Eigen::Vector2d(target_w_->head<2>());
      const bool ff = feedforward_ && std::hypot(m_px_.x - camera_.fullResolution().width / 2.0,
                                                 m_px_.y - camera_.fullResolution().height / 2.0) < ff_max_error_;
      const Eigen::Vector3d v_w = ff ? Eigen::Vector3d(filter_.velocity().x(), filter_.velocity().y(), 0.0)
                                     : Eigen::Vector3d::Zero();
      const Eigen::Vector3d p = c_M_w * Eigen::Vector3d(xy.x(), xy.y(), target_w_->z());
      if (p.z() <= 0) throw Error("the object is behind the camera");
      const Eigen::Vector2d sdot = servo::GazeLaw::pointMotion(p, c_M_w.linear() * v_w);
      // desired: the image centre, normalised (rectified image: its principal point is P's)
      const double xd = ((camera_.fullResolution().width - 1) / 2.0 - camera_.cx()) / camera_.fx();
      const double yd = ((camera_.fullResolution().height - 1) / 2.0 - camera_.cy()) / camera_.fy();
      v = servo::limitVelocity(
          law_->compute(p.x() / p.z(), p.y() / p.z(), p.z(), xd, yd, c_M_e, head_->jacobianInTip(q_), sdot),
          limits_);
      state = "tracking";
    }
  } catch (const std::exception& e) {
    v.assign(head_->joints().size(), 0.0);
    state = std::string("error: ") + e.what();
    NODELET_ERROR_THROTTLE(1.0, "GazeController: %s", e.what());
  }
  publish(v, state);
}

}  // namespace neurodyn

PLUGINLIB_EXPORT_CLASS(neurodyn::GazeController, nodelet::Nodelet)
