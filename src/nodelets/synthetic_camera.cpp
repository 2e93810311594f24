// Nodelet neurodyn/SyntheticCamera: the simulated robot's head camera on the OSMesa renderer.
//
// Wiring only: the scene (sim/scenario.h), the joints and their kinematics (sim/robot.h) and the
// renderer (sim/renderer.h) are the ROS-free library; this file reads parameters, steps them at a
// fixed rate and publishes. Simulation time advances by exactly 1 / rate per frame.
//
// Publishes (relative to the nodelet's namespace):
//   camera/image_raw (sensor_msgs/Image, bgr8), camera/camera_info  frame camera_optical_frame
//   camera/depth/image_raw, camera/depth/camera_info (registered to the colour image: the same
//                      camera and stamp; metres along the optical axis as 32FC1, or millimetres as
//                      16UC1 with ~depth_encoding; 0 where nothing was drawn; only when subscribed)
//   camera/object_ids (sensor_msgs/Image, mono16: 0 table, i + 1 object i of gt/poses, above that
//                      the arm's links; only when subscribed)
//   joint_states (sensor_msgs/JointState) for robot_state_publisher, same stamp as the image
//   gt/poses (geometry_msgs/PoseArray, frame workspace, in the order of the scenario's objects)
//   tf workspace -> gt/<name> for every object (its pose frame: on the table under it, z up), and
//   workspace -> gt/base_link: where the simulated robot truly stands (the scenario's `robot:`).
//   The camera renders from that pose and the joints, never from tf: tf's workspace -> base_link is
//   the calibration's estimate (launch/calibration.launch), which may be off.
// Subscribes:
//   head/joint_velocity (std_msgs/Float64MultiArray): [pan, tilt] rad/s
//   arm/joint_velocity  (std_msgs/Float64MultiArray): [arm_joint_1 .. arm_joint_7] rad/s
//   Each is clamped to the URDF's velocity limits; joints stop at their position limits; a command
//   older than ~command_timeout (s) counts as zero.
//   scenario/hold_at (std_msgs/Float64): the scenario's time stops at this value [s] (the scene holds
//   still while the robot goes on moving and frames go on coming) until a later value is sent; a
//   driver uses it to wait on the robot, not on the clock (the demo). NaN: never holds. The private
//   parameter ~hold_at [s] is its value at start (default: never holds).
// Also publishes scenario/time (std_msgs/Float64): the scenario's time [s] of each frame.
// Parameters (private): scenario (name in config/scenarios or a path), catalogue, rate [Hz],
//   width, height [px], fx, fy [px] (default 525 at 640 px wide, scaled), cx, cy [px], workspace_frame
//   (workspace),
//   command_timeout [s], depth_encoding (32FC1 or 16UC1), render_arm (true: the arm's URDF visuals are drawn), and the URDF from
//   ~robot_description, else robot_description in the nodelet's namespace.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <image_transport/image_transport.h>
#include <ros/package.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

#include "neurodyn/core/error.h"
#include "neurodyn/sim/renderer.h"
#include "neurodyn/sim/robot.h"
#include "neurodyn/sim/scenario.h"

namespace neurodyn {

class SyntheticCamera : public nodelet::Nodelet {
  void onInit() override;
  void setUp();
  void tick(const ros::TimerEvent&);
  void onCommand(const std_msgs::Float64MultiArray::ConstPtr& msg, bool head);

  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::Robot> robot_;
  sim::Scenario scenario_;
  sim::CameraIntrinsics k_;
  double rate_ = 30, time_scale_ = 1, timeout_ = 0.5, sim_time_ = 0;
  double scenario_time_ = 0, hold_at_ = std::numeric_limits<double>::infinity();  // [s]
  bool render_arm_ = true;
  std::string frame_id_ = "camera_optical_frame", workspace_frame_ = "workspace";
  std::mutex mutex_;  // the command callbacks and the timer
  std::vector<double> head_cmd_, arm_cmd_;
  ros::Time head_stamp_, arm_stamp_;
  image_transport::CameraPublisher camera_pub_, depth_pub_;
  std::string depth_encoding_ = "32FC1";
  image_transport::Publisher ids_pub_;
  ros::Publisher joints_pub_, gt_pub_;
  ros::Subscriber head_sub_, arm_sub_, hold_sub_;
  ros::Publisher scenario_time_pub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  ros::Timer timer_;
};

void SyntheticCamera::onInit() {
  try {
    setUp();
  } catch (const std::exception& e) {
    NODELET_FATAL("SyntheticCamera: %s", e.what());  // nodelet would drop the message
    throw;
  }
}

void SyntheticCamera::setUp() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  const std::string share = ros::package::getPath("neurodyn");
  std::string scenario = pnh.param<std::string>("scenario", "default");
  if (scenario.find('/') == std::string::npos) scenario = share + "/config/scenarios/" + scenario + ".yaml";
  const std::string catalogue = pnh.param<std::string>("catalogue", share + "/config/objects.yaml");
  rate_ = pnh.param("rate", 30.0);
  time_scale_ = pnh.param("time_scale", 1.0);
  timeout_ = pnh.param("command_timeout", 0.5);
  render_arm_ = pnh.param("render_arm", true);
  hold_at_ = pnh.param("hold_at", hold_at_);
  workspace_frame_ = pnh.param<std::string>("workspace_frame", workspace_frame_);
  k_.width = pnh.param("width", 640);
  k_.height = pnh.param("height", 480);
  k_.fx = pnh.param("fx", 525.0 * k_.width / 640.0);
  k_.fy = pnh.param("fy", k_.fx);
  k_.cx = pnh.param("cx", (k_.width - 1) / 2.0);
  k_.cy = pnh.param("cy", (k_.height - 1) / 2.0);
  // The URDF: ~robot_description, else robot_description in the namespace (as robot_state_publisher).
  std::string urdf_key = pnh.resolveName("robot_description"), urdf;
  if (!pnh.getParam("robot_description", urdf)) {
    urdf_key = nh.resolveName("robot_description");
    if (!nh.getParam("robot_description", urdf))
      throw Error("SyntheticCamera: no robot_description parameter (the URDF)");
  }
  if (!(rate_ > 0)) throw Error("SyntheticCamera: ~rate must be positive");
  if (!(time_scale_ > 0) || !std::isfinite(time_scale_))
    throw Error("SyntheticCamera: ~time_scale must be a positive number (simulated seconds per second)");
  // Errors here are fatal for the nodelet: a camera without a scene or robot cannot run.
  const sim::Catalogue cat = sim::loadCatalogue(catalogue);
  scenario_ = sim::loadScenario(scenario, cat);
  robot_ = std::make_unique<sim::Robot>(sim::Robot::fromUrdf(urdf, urdf_key));
  robot_->setBasePose(scenario_.workspace_T_base);  // the ground truth, before lookAt
  if (scenario_.head_look_at) {
    robot_->lookAt(scenario_.look_at);
  } else {
    robot_->setPosition("head_pan_joint", scenario_.head_pan);
    robot_->setPosition("head_tilt_joint", scenario_.head_tilt);
  }
  renderer_ = std::make_unique<sim::Renderer>(k_);
  NODELET_INFO("SyntheticCamera: scenario %s, %zu objects, %dx%d at %.1f Hz, %.2f simulated seconds per second",
               scenario.c_str(), scenario_.objects.size(), k_.width, k_.height, rate_, time_scale_);

  ros::NodeHandle cam_nh(nh, "camera");
  image_transport::ImageTransport it(cam_nh);
  camera_pub_ = it.advertiseCamera("image_raw", 1);
  ids_pub_ = it.advertise("object_ids", 1);
  depth_encoding_ = pnh.param<std::string>("depth_encoding", depth_encoding_);
  if (depth_encoding_ != "32FC1" && depth_encoding_ != "16UC1")
    throw Error("SyntheticCamera: ~depth_encoding must be 32FC1 or 16UC1, got '" + depth_encoding_ + "'");
  depth_pub_ = it.advertiseCamera("depth/image_raw", 1);
  joints_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  gt_pub_ = nh.advertise<geometry_msgs::PoseArray>("gt/poses", 10);
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  head_sub_ = nh.subscribe<std_msgs::Float64MultiArray>(
      "head/joint_velocity", 10, [this](const auto& m) { onCommand(m, true); });
  arm_sub_ = nh.subscribe<std_msgs::Float64MultiArray>(
      "arm/joint_velocity", 10, [this](const auto& m) { onCommand(m, false); });
  scenario_time_pub_ = nh.advertise<std_msgs::Float64>("scenario/time", 10);
  hold_sub_ = nh.subscribe<std_msgs::Float64>("scenario/hold_at", 10, [this](const auto& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    hold_at_ = std::isnan(m->data) ? std::numeric_limits<double>::infinity() : m->data;
  });
  // Each frame advances the simulation by 1 / rate; frames come every 1 / (rate x time_scale) s, so
  // that below 1 the world moves in slow motion (an instrumented build sees as many frames per
  // simulated second as an optimised one does at 1).
  timer_ = nh.createTimer(ros::Duration(1.0 / (rate_ * time_scale_)), &SyntheticCamera::tick, this);
}

void SyntheticCamera::onCommand(const std_msgs::Float64MultiArray::ConstPtr& msg, bool head) {
  const auto& group = head ? sim::headJoints() : sim::armJoints();
  if (msg->data.size() != group.size()) {
    NODELET_ERROR_THROTTLE(1.0, "SyntheticCamera: %s/joint_velocity needs %zu values, got %zu",
                           head ? "head" : "arm", group.size(), msg->data.size());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  (head ? head_cmd_ : arm_cmd_) = msg->data;
  (head ? head_stamp_ : arm_stamp_) = ros::Time::now();
}

void SyntheticCamera::tick(const ros::TimerEvent&) {
  try {
    const ros::Time now = ros::Time::now();
    const double dt = 1.0 / rate_;
    double hold_at = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      hold_at = hold_at_;
      auto live = [&](const std::vector<double>& cmd, const ros::Time& stamp, std::size_t n) {
        return !cmd.empty() && (now - stamp).toSec() <= timeout_ ? cmd : std::vector<double>(n, 0.0);
      };
      robot_->command(sim::headJoints(), live(head_cmd_, head_stamp_, 2));
      robot_->command(sim::armJoints(), live(arm_cmd_, arm_stamp_, 7));
    }
    const std::vector<double> velocity = robot_->step(dt);
    sim_time_ += dt;
    // The scenario's clock follows the robot's, except that it stops at hold_at (to the frame).
    if (scenario_time_ + dt <= hold_at + 1e-9) scenario_time_ += dt;
    sim::Scene scene = scenario_.sceneAt(scenario_time_);
    std_msgs::Float64 st;
    st.data = scenario_time_;
    scenario_time_pub_.publish(st);
    const std::size_t n_objects = scene.objects.size();
    if (render_arm_)  // after the objects: their ids stay 1..n; the arm's are above
      for (auto& v : robot_->visuals({"arm_", "gripper"})) scene.objects.push_back(std::move(v));
    const bool want_ids = ids_pub_.getNumSubscribers() > 0;
    const bool want_depth = depth_pub_.getNumSubscribers() > 0;
    const sim::Frame f = renderer_->render(scene, robot_->cameraPose(),
                                           sim::kColour | (want_ids ? sim::kIds : 0) | (want_depth ? sim::kDepth : 0));

    sensor_msgs::JointState js;
    js.header.stamp = now;
    for (std::size_t i = 0; i < robot_->joints().size(); ++i) {
      js.name.push_back(robot_->joints()[i].name);
      js.position.push_back(robot_->positions()[i]);
      js.velocity.push_back(velocity[i]);
    }
    joints_pub_.publish(js);

    geometry_msgs::PoseArray poses;
    poses.header.stamp = now;
    poses.header.frame_id = workspace_frame_;
    std::vector<geometry_msgs::TransformStamped> tfs;
    {
      const Eigen::Isometry3d& b = robot_->basePose();
      const Eigen::Quaterniond q(b.linear());
      geometry_msgs::TransformStamped t;
      t.header = poses.header;
      t.child_frame_id = "gt/" + robot_->rootFrame();
      t.transform.translation.x = b.translation().x(), t.transform.translation.y = b.translation().y();
      t.transform.translation.z = b.translation().z();
      t.transform.rotation.x = q.x(), t.transform.rotation.y = q.y(), t.transform.rotation.z = q.z();
      t.transform.rotation.w = q.w();
      tfs.push_back(t);
    }
    for (std::size_t i = 0; i < n_objects; ++i) {
      const sim::Placement& o = scene.objects[i];
      const Eigen::Vector3d p = o.workspace_T_object.translation();
      const Eigen::Quaterniond q(o.workspace_T_object.linear());
      geometry_msgs::Pose pose;
      pose.position.x = p.x(), pose.position.y = p.y(), pose.position.z = p.z();
      pose.orientation.x = q.x(), pose.orientation.y = q.y(), pose.orientation.z = q.z(), pose.orientation.w = q.w();
      poses.poses.push_back(pose);
      geometry_msgs::TransformStamped t;
      t.header = poses.header;
      t.child_frame_id = "gt/" + o.name;
      t.transform.translation.x = p.x(), t.transform.translation.y = p.y(), t.transform.translation.z = p.z();
      t.transform.rotation = pose.orientation;
      tfs.push_back(t);
    }
    gt_pub_.publish(poses);
    tf_->sendTransform(tfs);

    auto img = boost::make_shared<sensor_msgs::Image>();
    img->header.stamp = now;
    img->header.frame_id = frame_id_;
    img->height = f.bgr.rows;
    img->width = f.bgr.cols;
    img->encoding = "bgr8";
    img->step = f.bgr.cols * 3;
    img->data.assign(f.bgr.data, f.bgr.data + f.bgr.total() * 3);
    auto info = boost::make_shared<sensor_msgs::CameraInfo>();
    info->header = img->header;
    info->width = k_.width;
    info->height = k_.height;
    info->distortion_model = "plumb_bob";
    info->D.assign(5, 0.0);
    info->K = {k_.fx, 0, k_.cx, 0, k_.fy, k_.cy, 0, 0, 1};
    info->R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info->P = {k_.fx, 0, k_.cx, 0, 0, k_.fy, k_.cy, 0, 0, 0, 1, 0};
    camera_pub_.publish(img, info);
    if (want_depth) {
      auto depth = boost::make_shared<sensor_msgs::Image>();
      depth->header = img->header;
      depth->height = f.depth.rows;
      depth->width = f.depth.cols;
      depth->is_bigendian = false;
      depth->encoding = depth_encoding_;
      if (depth_encoding_ == "16UC1") {
        cv::Mat mm;
        f.depth.convertTo(mm, CV_16U, 1000.0);  // [mm], rounded; 0 stays 0
        depth->step = mm.cols * 2;
        const auto* b = reinterpret_cast<const std::uint8_t*>(mm.data);
        depth->data.assign(b, b + mm.total() * 2);
      } else {
        depth->step = f.depth.cols * 4;
        const auto* b = reinterpret_cast<const std::uint8_t*>(f.depth.data);
        depth->data.assign(b, b + f.depth.total() * 4);
      }
      depth_pub_.publish(depth, boost::make_shared<sensor_msgs::CameraInfo>(*info));
    }
    if (want_ids) {
      auto ids = boost::make_shared<sensor_msgs::Image>();
      ids->header = img->header;
      ids->height = f.ids.rows;
      ids->width = f.ids.cols;
      ids->encoding = "mono16";
      ids->is_bigendian = false;
      ids->step = f.ids.cols * 2;
      const auto* b = reinterpret_cast<const std::uint8_t*>(f.ids.data);
      ids->data.assign(b, b + f.ids.total() * 2);
      ids_pub_.publish(ids);
    }
  } catch (const std::exception& e) {
    NODELET_ERROR_THROTTLE(1.0, "SyntheticCamera: %s", e.what());
  }
}

}  // namespace neurodyn

PLUGINLIB_EXPORT_CLASS(neurodyn::SyntheticCamera, nodelet::Nodelet)
