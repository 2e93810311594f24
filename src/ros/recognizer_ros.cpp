#include "neurodyn/ros/recognizer_ros.h"
#include "neurodyn/ros/image_input.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include <opencv2/imgproc.hpp>
#include <image_geometry/pinhole_camera_model.h>
#include <ros/package.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <sensor_msgs/image_encodings.h>
#include <visualization_msgs/MarkerArray.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/visualize.h"
#include "neurodyn/ros/master_watch.h"
#include "neurodyn/ros/memory_folder.h"
#include "neurodyn/ros/table_geometry.h"

namespace neurodyn {

namespace {

namespace enc = sensor_msgs::image_encodings;
constexpr double kThrottle = 2.0;  // [s] between repeats of one error

Params readParams(const ros::NodeHandle& pnh) {
  std::string path;
  pnh.param<std::string>("config", path, ros::package::getPath("neurodyn") + "/config/recognizer.yaml");
  Params p = loadParams(path);
  validate(p);
  ROS_INFO("neurodyn recogniser: parameters from %s", path.c_str());
  return p;
}

std::string defaultMemoryDir() {
  const char* ros_home = std::getenv("ROS_HOME");
  if (ros_home && *ros_home) return std::string(ros_home) + "/neurodyn";
  const char* home = std::getenv("HOME");
  return std::string(home && *home ? home : "/tmp") + "/.ros/neurodyn";
}

cv::Mat toBgr(const cv::Mat& image) {
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

RecognizerRos::RecognizerRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh),
      pnh_(pnh),
      it_(nh),
      diagnostics_(nh, pnh, pnh.getNamespace()),
      params_(readParams(pnh)),
      memory_(params_),
      recognizer_(params_) {
  pnh_.param("iterations_per_frame", iterations_per_frame_, 3);
  if (iterations_per_frame_ < 1) {
    ROS_ERROR("neurodyn recogniser: iterations_per_frame must be at least 1, got %d; using 1",
              iterations_per_frame_);
    iterations_per_frame_ = 1;
  }
  pnh_.param("lost_after_frames", lost_after_frames_, 10);
  lost_after_frames_ = std::max(0, lost_after_frames_);
  tracker_.setLostAfterFrames(lost_after_frames_);
  pnh_.param("image_timeout", image_timeout_, 1.0);
  pnh_.param<std::string>("memory_dir", memory_dir_, "");
  if (memory_dir_.empty()) memory_dir_ = defaultMemoryDir();
  pnh_.param<std::string>("workspace_frame", workspace_frame_, "");
  pnh_.param("table_z", table_z_, 0.0);
  pnh_.param("scene", scene_enabled_, false);
  scene_ = std::make_unique<SceneTracker>(params_);
  std::error_code ec;
  std::filesystem::create_directories(memory_dir_, ec);
  if (ec) ROS_ERROR("neurodyn recogniser: cannot create memory_dir %s: %s", memory_dir_.c_str(), ec.message().c_str());
  loadMemoryAtStart();

  image_transport::ImageTransport pit(pnh_);
  recognition_pub_ = pnh_.advertise<Recognition>("recognition", 10);
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  objects_pub_ = pnh_.advertise<SceneObjects>("objects", 10);
  objects_markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("objects_markers", 1);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_, false);  // no thread of its own
  if (!workspace_frame_.empty()) {
    pose_pub_ = pnh_.advertise<geometry_msgs::PoseStamped>("object_pose", 10);  // the scene's too
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  }
  click_sub_ = nh_.subscribe("/clicked_point", 1, &RecognizerRos::clickedPointCallback, this);
  fields_pub_ = pit.advertise("debug/fields", 1);
  backprojection_pub_ = pit.advertise("debug/backprojection", 1);
  overlay_pub_ = pit.advertise("debug/overlay", 1);
  learn_srv_ = pnh_.advertiseService("learn", &RecognizerRos::learn, this);
  forget_srv_ = pnh_.advertiseService("forget", &RecognizerRos::forget, this);
  list_srv_ = pnh_.advertiseService("list", &RecognizerRos::list, this);
  save_srv_ = pnh_.advertiseService("save", &RecognizerRos::save, this);
  load_srv_ = pnh_.advertiseService("load", &RecognizerRos::load, this);
  reset_srv_ = pnh_.advertiseService("reset", &RecognizerRos::reset, this);
  find_srv_ = pnh_.advertiseService("find", &RecognizerRos::find, this);
  image_sub_ = it_.subscribe("image", 2, &RecognizerRos::imageCallback, this);
  info_sub_ = nh_.subscribe("camera_info", 1, &RecognizerRos::cameraInfoCallback, this);
  if (image_timeout_ > 0)
    timeout_timer_ = nh_.createWallTimer(ros::WallDuration(image_timeout_ / 4), &RecognizerRos::timeoutCallback, this);
  diagnostics_.setHardwareID("none");
  diagnostics_.add("recognizer", this, &RecognizerRos::diagnose);
  figures_.since = ros::WallTime::now();
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
    try {
      diagnostics_.update();
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: diagnostics: %s", e.what());
    }
  });
  // The server starts from the values loaded (the YAML file stays the one source), then listens.
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<RecognizerConfig>>(reconfigure_mutex_, pnh_);
  reconfigure_->updateConfig(currentConfig());
  reconfigure_->setCallback([this](RecognizerConfig& config, uint32_t level) { reconfigure(config, level); });
  watchMaster();
  ROS_INFO("neurodyn recogniser: %zu views of %zu objects, %d iterations per frame, memory in %s",
           memory_.size(), memory_.labels().size(), iterations_per_frame_, memory_dir_.c_str());
}

// Issue 8: the master restarts. The watch registers the whole process (topics, services, the private
// parameters it copied) with a new master; this puts the nodelet's own values, the ones in use, back
// on the parameter server and on parameter_updates. The memory is untouched throughout.
void RecognizerRos::watchMaster() {
  double period = 1.0;
  pnh_.param("master_check_period", period, 1.0);
  if (period <= 0) return;
  ros_edge::MasterWatch::Options options;
  options.period = period;
  options.param_namespaces = {pnh_.getNamespace()};
  master_watch_ = std::make_unique<ros_edge::MasterWatch>(options, [this] {
    RecognizerConfig config;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      config = currentConfig();
      ROS_INFO("neurodyn recogniser: registered with a new master; %zu views of %zu objects kept",
               memory_.size(), memory_.labels().size());
    }
    reconfigure_->updateConfig(config);
  });
}

RecognizerRos::~RecognizerRos() {
  master_watch_.reset();  // first: its callback uses what follows
  image_sub_.shutdown();
  info_sub_.shutdown();
  click_sub_.shutdown();
  timeout_timer_.stop();
  diagnostics_timer_.stop();
  for (ros::ServiceServer* s : {&learn_srv_, &forget_srv_, &list_srv_, &save_srv_, &load_srv_, &reset_srv_})
    s->shutdown();
  reconfigure_.reset();
  std::lock_guard<std::mutex> lock(mutex_);  // a callback that was already running has finished
}

void RecognizerRos::loadMemoryAtStart() {
  const std::string path = memory_dir_ + "/" + kMemoryFile;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  try {
    memory_.load(path);
  } catch (const Error& e) {
    memory_.clear();
    try {
      const std::string aside = setAside(path);
      ROS_ERROR("neurodyn recogniser: %s; moved it aside to %s and started with an empty memory", e.what(),
                aside.c_str());
    } catch (const Error& e2) {
      ROS_ERROR("neurodyn recogniser: %s; %s; started with an empty memory", e.what(), e2.what());
    }
  }
}

std::string RecognizerRos::persist() {
  const std::string path = memory_dir_ + "/" + kMemoryFile;
  try {
    memory_.save(path);
    return "";
  } catch (const Error& e) {
    ROS_ERROR("neurodyn recogniser: saving the memory failed (kept in memory, previous file untouched): %s",
              e.what());
    return e.what();
  }
}

void RecognizerRos::cameraInfoCallback(const sensor_msgs::CameraInfoConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  camera_info_ = msg;
}

void RecognizerRos::imageCallback(const sensor_msgs::ImageConstPtr& msg) {
  try {
    processImage(msg);
  } catch (const Error& e) {
    countDropped();
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", e.what());
  } catch (const cv_bridge::Exception& e) {
    countDropped();
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped (cv_bridge): %s", e.what());
  } catch (const cv::Exception& e) {
    countDropped();
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped (OpenCV): %s", e.what());
  } catch (const std::exception& e) {
    countDropped();
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", e.what());
  }
}

void RecognizerRos::processImage(const sensor_msgs::ImageConstPtr& msg) {
  // The checks and the conversion are ros_edge::imageToMat's (ROS-free, fuzzed in test/fuzz/image).
  const ros_edge::ImageCheck fault =
      ros_edge::checkImage(msg->width, msg->height, msg->step, msg->encoding, msg->data.size());
  if (fault.kind != ros_edge::ImageFault::kNone) {
    countDropped();
    // One throttled log per kind of fault, so that a second kind is not hidden behind the first.
    const char* text = fault.text.c_str();
    switch (fault.kind) {
      case ros_edge::ImageFault::kEncoding: ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", text); break;
      case ros_edge::ImageFault::kSize: ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", text); break;
      case ros_edge::ImageFault::kStep: ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", text); break;
      default: ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", text); break;
    }
    return;
  }
  // rgb8 is converted, bgr8 and mono8 are shared with the message (no copy).
  const cv::Mat image = ros_edge::imageToMat(msg->width, msg->height, msg->step, msg->encoding,
                                             msg->data.data(), msg->data.size());

  std::lock_guard<std::mutex> lock(mutex_);
  last_msg_ = msg;  // keeps the message alive while last_image_ may point into it
  last_image_ = image;
  last_header_ = msg->header;
  last_image_time_ = ros::WallTime::now();

  Estimate estimate;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  if (!memory_.empty()) {
    const FeatureMaps maps = computeFeatures(last_image_, params_.features);
    const Clock::time_point t1 = Clock::now();
    if (scene_enabled_) estimate = stepScene(maps, msg->header.stamp);
    else
      for (int i = 0; i < iterations_per_frame_; ++i) estimate = recognizer_.step(maps, memory_, params_.dynamics.dt);
    figures_.iterations += iterations_per_frame_;
    figures_.iteration_ms += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
  }
  ++figures_.frames;
  figures_.frame_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  last_estimate_ = estimate;
  const RecognitionState state = tracker_.update(estimate);
  publish(msg->header, state, estimate);
  if (scene_enabled_) {
    if (memory_.empty()) scene_->reset();  // nothing learned: an empty scene
    publishScene(msg->header);
  }
  publishDebug(msg->header, last_image_, estimate);
}

Estimate RecognizerRos::stepScene(const FeatureMaps& maps, const ros::Time& stamp) {
  // The scene clock follows the image stamps: the frame interval, shared among its iterations (the
  // fields step by the core's dt, as without the scene). A first frame, a stamp that goes back or a
  // gap over a second counts as a frame at the core's rate.
  double interval = 0;
  if (!scene_last_stamp_.isZero() && stamp > scene_last_stamp_) interval = (stamp - scene_last_stamp_).toSec();
  scene_last_stamp_ = stamp;
  if (!(interval > 0) || interval > 1.0) interval = params_.dynamics.dt * iterations_per_frame_;
  const double clock_dt = interval / iterations_per_frame_;
  Estimate e;
  for (int i = 0; i < iterations_per_frame_; ++i) e = scene_->step(maps, memory_, params_.dynamics.dt, clock_dt).estimate;
  return e;
}

void RecognizerRos::publishScene(const std_msgs::Header& header) {
  auto msg = boost::make_shared<SceneObjects>();
  msg->header = header;
  const bool markers_wanted = objects_markers_pub_.getNumSubscribers() > 0;
  visualization_msgs::MarkerArray markers;
  if (markers_wanted) {
    visualization_msgs::Marker clear;
    clear.header = header;
    clear.ns = "neurodyn_scene";
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
  }
  // Scene clock [s] to the image stamps: the last frame's stamp is the clock's now.
  auto stampOf = [&](double t) {
    const double back = std::max(0.0, scene_->clock() - t);
    return header.stamp.toSec() > back ? header.stamp - ros::Duration(back) : ros::Time(0);
  };
  const cv::Point2d centre(last_image_.empty() ? 0.0 : (last_image_.cols - 1) / 2.0,
                           last_image_.empty() ? 0.0 : (last_image_.rows - 1) / 2.0);
  const SceneEntry* followed = scene_->pick(scene_follow_, centre);
  int id = 0;
  for (const SceneEntry& e : scene_->entries()) {
    SceneObject o;
    o.label = e.label;
    o.instance = e.instance;
    o.id = e.id;
    o.state = e.state == EntryState::kTracked ? SceneObject::TRACKED : SceneObject::LOST;
    o.confidence = e.confidence;
    o.x = e.position.x;
    o.y = e.position.y;
    o.angle = e.angle_deg * M_PI / 180.0;
    o.scale = e.scale;
    o.first_seen = stampOf(e.first_seen);
    o.last_confirmed = stampOf(e.last_confirmed);
    if (!workspace_frame_.empty()) {
      Estimate at;
      at.position = e.position;
      at.angle_deg = e.angle_deg;
      std_msgs::Header when = header;
      when.stamp = o.last_confirmed;
      std::string why;
      o.pose_valid = objectPose(when, at, o.pose, why);
      if (!o.pose_valid) ROS_WARN_THROTTLE(10.0, "neurodyn recogniser: no pose for the scene's objects: %s", why.c_str());
    }
    const bool tracked = e.state == EntryState::kTracked;
    if (tf_broadcaster_ && tracked && o.pose_valid) {
      geometry_msgs::TransformStamped t;
      t.header = o.pose.header;
      t.header.stamp = header.stamp;  // still there now
      t.child_frame_id = "neurodyn_" + e.label + "_" + std::to_string(e.instance);
      t.transform.translation.x = o.pose.pose.position.x;
      t.transform.translation.y = o.pose.pose.position.y;
      t.transform.translation.z = o.pose.pose.position.z;
      t.transform.rotation = o.pose.pose.orientation;
      tf_broadcaster_->sendTransform(t);
      if (&e == followed) {
        // ~find's object drives object_pose and neurodyn_<label>, as the single-object loop does.
        geometry_msgs::PoseStamped pose = o.pose;
        pose.header.stamp = header.stamp;
        pose_pub_.publish(pose);
        t.child_frame_id = "neurodyn_" + e.label;
        tf_broadcaster_->sendTransform(t);
      }
    }
    if (markers_wanted) {
      // On the table where the pose is known; else in the image's frame, 1 px = 1 mm.
      visualization_msgs::Marker m;
      m.ns = "neurodyn_scene";
      m.action = visualization_msgs::Marker::ADD;
      if (o.pose_valid) {
        m.header = o.pose.header;
        m.header.stamp = ros::Time(0);  // the latest: the marker stays while the object does
        m.pose = o.pose.pose;
      } else {
        m.header = header;
        m.pose.position.x = e.position.x * 1e-3;
        m.pose.position.y = e.position.y * 1e-3;
        m.pose.orientation.z = std::sin(-o.angle / 2);
        m.pose.orientation.w = std::cos(-o.angle / 2);
      }
      const double metric = o.pose_valid ? 1.0 : 0.5;
      m.id = id++;
      m.type = visualization_msgs::Marker::ARROW;
      m.scale.x = 0.08 * metric;
      m.scale.y = m.scale.z = 0.01 * metric;
      m.color.r = tracked ? 0.1 : 0.6;
      m.color.g = tracked ? 0.9 : 0.6;
      m.color.b = tracked ? 0.2 : 0.6;
      m.color.a = 1.0;
      markers.markers.push_back(m);
      visualization_msgs::Marker text = m;
      text.id = id++;
      text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
      char caption[160];
      std::snprintf(caption, sizeof caption, "%s #%d %.2f%s", e.label.c_str(), e.instance, e.confidence,
                    tracked ? "" : " LOST");
      text.text = caption;
      text.pose.orientation = geometry_msgs::Quaternion();
      text.pose.orientation.w = 1.0;
      if (o.pose_valid) text.pose.position.z += 0.15;
      else text.pose.position.y -= 0.04;
      text.scale.x = text.scale.y = 0;
      text.scale.z = 0.04 * metric;
      text.color.r = text.color.g = text.color.b = 1.0;
      markers.markers.push_back(text);
    }
    msg->objects.push_back(std::move(o));
  }
  objects_pub_.publish(msg);
  if (markers_wanted) objects_markers_pub_.publish(markers);
}

void RecognizerRos::timeoutCallback(const ros::WallTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (last_image_time_.isZero() || (ros::WallTime::now() - last_image_time_).toSec() < image_timeout_) return;
  if (tracker_.state() == RecognitionState::kLost || !tracker_.everRecognized()) return;
  ROS_WARN("neurodyn recogniser: no image for %.1f s: the object is LOST", image_timeout_);
  std_msgs::Header header = last_header_;
  header.stamp = ros::Time::now();
  publish(header, tracker_.timeout(), last_estimate_);
}

namespace {

// The channel weights of the configuration, in the core's channel order (hue, y, cr, cb, shape).
template <class Config> std::array<double*, kChannels> weights(Config& c, const std::string& estimate) {
  if (estimate == "shift")
    return {&c.gamma_shift_hue, &c.gamma_shift_y, &c.gamma_shift_cr, &c.gamma_shift_cb, &c.gamma_shift_shape};
  if (estimate == "rotation")
    return {&c.gamma_rotation_hue, &c.gamma_rotation_y, &c.gamma_rotation_cr, &c.gamma_rotation_cb,
            &c.gamma_rotation_shape};
  return {&c.gamma_pattern_hue, &c.gamma_pattern_y, &c.gamma_pattern_cr, &c.gamma_pattern_cb,
          &c.gamma_pattern_shape};
}

// The one mapping between the configuration and the parameters, both ways.
template <class P, class C> void mirror(P& p, C& c, bool to_config) {
  auto link = [to_config](auto& param, auto& field) {
    if (to_config) field = param;
    else param = field;
  };
  link(p.features.hue_min_saturation, c.hue_min_saturation);
  link(p.features.hue_min_value, c.hue_min_value);
  link(p.features.edge_threshold_y, c.edge_threshold_y);
  link(p.features.edge_threshold_c, c.edge_threshold_c);
  const auto shift = weights(c, "shift"), rotation = weights(c, "rotation"), pattern = weights(c, "pattern");
  for (int k = 0; k < kChannels; ++k) {
    link(p.dynamics.gamma_shift[k], *shift[k]);
    link(p.dynamics.gamma_rotation[k], *rotation[k]);
    link(p.match.gamma_pattern[k], *pattern[k]);
  }
  auto& d = p.dynamics;
  link(d.backprojection_threshold, c.backprojection_threshold);
  link(d.shift.layer1.h, c.shift_h1);
  link(d.shift.layer2.h, c.shift_h2);
  link(d.rotation.layer1.h, c.rotation_h1);
  link(d.rotation.layer2.h, c.rotation_h2);
  link(d.pattern.h, c.neuron_h);
  link(d.shift.layer1.tau, c.shift_tau1);
  link(d.shift.layer2.tau, c.shift_tau2);
  link(d.rotation.layer1.tau, c.rotation_tau1);
  link(d.rotation.layer2.tau, c.rotation_tau2);
  link(d.pattern.tau1, c.neuron_tau1);
  link(d.pattern.tau2, c.neuron_tau2);
  auto& s = p.scene;
  link(s.max_entries, c.scene_max_entries);
  link(s.inhibition_strength, c.scene_inhibition_strength);
  link(s.inhibition.tau, c.scene_inhibition_tau);
  link(s.revisit_period, c.scene_revisit_period);
  link(s.lost_after, c.scene_lost_after);
  link(s.drop_after, c.scene_drop_after);
}

}  // namespace

RecognizerConfig RecognizerRos::currentConfig() const {
  RecognizerConfig c = RecognizerConfig::__getDefault__();
  Params p = params_;
  mirror(p, c, true);
  c.iterations_per_frame = iterations_per_frame_;
  c.lost_after_frames = lost_after_frames_;
  c.scene = scene_enabled_;
  return c;
}

void RecognizerRos::reconfigure(RecognizerConfig& config, uint32_t level) {
  std::lock_guard<std::mutex> lock(mutex_);
  iterations_per_frame_ = std::max(1, config.iterations_per_frame);
  lost_after_frames_ = std::max(0, config.lost_after_frames);
  tracker_.setLostAfterFrames(lost_after_frames_);
  Params p = params_;
  mirror(p, config, false);
  if (config.scene != scene_enabled_) {
    // The loop changes hands: the scene's tracker or the single-object recogniser, each from rest.
    scene_enabled_ = config.scene;
    scene_->reset();
    recognizer_.reset();
    tracker_.reset();
    last_estimate_ = Estimate();
    ROS_INFO("neurodyn recogniser: the scene inventory is %s", scene_enabled_ ? "on" : "off");
  }
  // The scene's own parameters go to its tracker at once; its entries stay.
  Params only_scene = params_;
  only_scene.scene = p.scene;
  if (toYaml(only_scene) != toYaml(params_)) {
    try {
      scene_->setParams(p.scene);
      params_.scene = p.scene;
    } catch (const std::exception& e) {
      ROS_ERROR("neurodyn recogniser: scene reconfiguration refused, the previous values stay: %s", e.what());
      p.scene = params_.scene;
    }
  }
  if (toYaml(p) == toYaml(params_)) return;
  try {
    validate(p);
    Recognizer fresh(p);
    Memory memory(p);  // the same views; learning from now on with the new feature thresholds
    for (const View& v : memory_.views()) memory.add(v);
    fresh.setTarget(recognizer_.target(), memory);  // still looking for the same object
    params_ = p;
    recognizer_ = std::move(fresh);
    scene_ = std::make_unique<SceneTracker>(p);  // a fresh inventory with the new core
    memory_ = std::move(memory);
    tracker_.reset();
    last_estimate_ = Estimate();
    ROS_INFO("neurodyn recogniser: reconfigured; the fields are at rest");
  } catch (const std::exception& e) {
    ROS_ERROR("neurodyn recogniser: reconfiguration refused, the previous parameters stay: %s", e.what());
  }
}

void RecognizerRos::countDropped() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++figures_.dropped;
}

void RecognizerRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double seconds = std::max(1e-9, (ros::WallTime::now() - figures_.since).toSec());
  const Figures& f = figures_;
  if (f.frames == 0) status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no images");
  else if (f.dropped > 0) status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "images dropped");
  else if (memory_.empty()) status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "nothing learned yet");
  else status.summary(diagnostic_msgs::DiagnosticStatus::OK, stateName(tracker_.state()));
  status.add("input rate [Hz]", f.frames / seconds);
  status.add("frames dropped", f.dropped);
  status.add("looking for", recognizer_.target().empty() ? std::string("any object") : recognizer_.target());
  status.add("time per frame [ms]", f.frames ? f.frame_ms / f.frames : 0.0);
  status.add("time per iteration [ms]", f.iterations ? f.iteration_ms / f.iterations : 0.0);
  status.add("iterations per frame", iterations_per_frame_);
  status.add("scene objects", scene_enabled_ ? std::to_string(scene_->entries().size()) : std::string("off"));
  status.add("views", memory_.size());
  status.add("objects", memory_.labels().size());
  status.add("state", stateName(tracker_.state()));
  status.add("label", tracker_.state() == RecognitionState::kLost ? tracker_.lastDecision().label
                                                                 : last_estimate_.label);
  figures_ = Figures();
  figures_.since = ros::WallTime::now();
}

void RecognizerRos::publish(const std_msgs::Header& header, RecognitionState state, const Estimate& estimate) {
  // LOST reports the last decision; the other states what this frame read out.
  const Estimate& e = state == RecognitionState::kLost ? tracker_.lastDecision() : estimate;
  auto msg = boost::make_shared<Recognition>();
  msg->header = header;
  msg->state = static_cast<std::uint8_t>(state);
  msg->label = e.label;
  msg->target = recognizer_.target();
  msg->confidence = state == RecognitionState::kLost ? 0.0 : e.confidence;
  msg->x = e.position.x;
  msg->y = e.position.y;
  msg->angle = e.angle_deg * M_PI / 180.0;
  msg->scale = e.scale;
  msg->iterations = estimate.iteration;
  msg->activations = estimate.activations;
  msg->labels.reserve(memory_.size());
  for (const View& v : memory_.views()) msg->labels.push_back(v.label);
  if (msg->activations.size() != msg->labels.size()) msg->activations.assign(msg->labels.size(), 0.0);
  recognition_pub_.publish(msg);

  if (tf_broadcaster_ && state == RecognitionState::kRecognized && !scene_enabled_) {  // the scene: publishScene
    geometry_msgs::PoseStamped pose;
    std::string why;
    if (objectPose(header, e, pose, why)) {
      pose_pub_.publish(pose);
      geometry_msgs::TransformStamped t;
      t.header = pose.header;
      t.child_frame_id = "neurodyn_" + e.label;
      t.transform.translation.x = pose.pose.position.x;
      t.transform.translation.y = pose.pose.position.y;
      t.transform.translation.z = pose.pose.position.z;
      t.transform.rotation = pose.pose.orientation;
      tf_broadcaster_->sendTransform(t);
    } else {
      ROS_WARN_THROTTLE(10.0, "neurodyn recogniser: no object_pose: %s", why.c_str());
    }
  }

  if (markers_pub_.getNumSubscribers() == 0) return;
  // Markers in the image's frame, 1 px = 1 mm, z = 0 (a picture of the estimate until the camera
  // model and the table plane give a metric pose).
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker arrow;
  arrow.header = header;
  arrow.ns = "neurodyn";
  arrow.id = 0;
  arrow.type = visualization_msgs::Marker::ARROW;
  arrow.action = (state == RecognitionState::kRecognized) ? visualization_msgs::Marker::ADD
                                                           : visualization_msgs::Marker::DELETE;
  arrow.pose.position.x = e.position.x * 1e-3;
  arrow.pose.position.y = e.position.y * 1e-3;
  // Counter-clockwise as displayed is clockwise about the optical axis in image coordinates (y down).
  arrow.pose.orientation.z = std::sin(-msg->angle / 2);
  arrow.pose.orientation.w = std::cos(-msg->angle / 2);
  arrow.scale.x = 0.05;
  arrow.scale.y = arrow.scale.z = 0.005;
  arrow.color.g = 1.0;
  arrow.color.a = 1.0;
  visualization_msgs::Marker text = arrow;
  text.id = 1;
  text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  text.text = e.label;
  text.pose.orientation = geometry_msgs::Quaternion();
  text.pose.orientation.w = 1.0;
  text.scale.z = 0.02;
  text.color.r = text.color.b = 1.0;
  markers.markers = {arrow, text};
  markers_pub_.publish(markers);
}

bool RecognizerRos::objectPose(const std_msgs::Header& header, const Estimate& e, geometry_msgs::PoseStamped& pose,
                               std::string& why) {
  if (!camera_info_) {
    why = "no camera_info yet";
    return false;
  }
  const std::string camera_frame = header.frame_id.empty() ? camera_info_->header.frame_id : header.frame_id;
  geometry_msgs::TransformStamped w_T_c;
  try {
    w_T_c = tf_buffer_.lookupTransform(workspace_frame_, camera_frame, header.stamp);
  } catch (const tf2::TransformException&) {
    try {
      w_T_c = tf_buffer_.lookupTransform(workspace_frame_, camera_frame, ros::Time(0));  // the latest
    } catch (const tf2::TransformException& ex) {
      why = ex.what();
      return false;
    }
  }
  image_geometry::PinholeCameraModel camera;
  if (!camera.fromCameraInfo(camera_info_) || camera.fx() <= 0) {
    why = "camera_info has no usable projection";
    return false;
  }
  const Eigen::Isometry3d w_M_c = tf2::transformToEigen(w_T_c);
  const ros_edge::TablePose on_table =
      ros_edge::imageToTable(camera, w_M_c, e.position, e.angle_deg * M_PI / 180.0, table_z_);
  if (!on_table.valid) {
    why = on_table.error;
    return false;
  }
  const Eigen::Vector3d& p = on_table.position;
  tf2::Quaternion yaw;
  yaw.setRPY(0, 0, on_table.yaw);
  pose.header.stamp = header.stamp;
  pose.header.frame_id = workspace_frame_;
  pose.pose.position.x = p.x();
  pose.pose.position.y = p.y();
  pose.pose.position.z = p.z();
  pose.pose.orientation = tf2::toMsg(yaw);
  return true;
}

void RecognizerRos::publishDebug(const std_msgs::Header& header, const cv::Mat& image, const Estimate& estimate) {
  const bool fields = fields_pub_.getNumSubscribers() > 0;
  const bool backprojection = backprojection_pub_.getNumSubscribers() > 0;
  const bool overlay = overlay_pub_.getNumSubscribers() > 0;
  if (!fields && !backprojection && !overlay) return;
  const cv::Mat bgr = toBgr(image);
  if (fields && !memory_.empty())
    fields_pub_.publish(cv_bridge::CvImage(header, enc::BGR8,
                                           drawRecognizerState(bgr, scene_enabled_ ? scene_->recognizer() : recognizer_,
                                                               estimate, memory_)).toImageMsg());
  if (backprojection) {
    // The input where the mask lets it through, a quarter of it elsewhere (all of it while undecided).
    cv::Mat out = bgr.clone();
    const Recognizer& in_use = scene_enabled_ ? scene_->recognizer() : recognizer_;
    if (!in_use.mask().empty()) {
      cv::Mat mask;
      cv::resize(in_use.mask(), mask, bgr.size(), 0, 0, cv::INTER_NEAREST);
      cv::Mat dim = bgr * 0.25;
      dim.copyTo(out, mask == 0);
    }
    backprojection_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
  if (overlay) {
    cv::Mat out = bgr.clone();
    if (!estimate.label.empty())
      drawEstimate(out, estimate, estimate.decided ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255));
    overlay_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
}

// --- Services --------------------------------------------------------------------------------------

std::string RecognizerRos::learnAt(const std::string& label, cv::Point2d centre) {
  memory_.learn(last_image_, label, centre);
  const std::string fault = persist();
  char where[64];
  std::snprintf(where, sizeof where, "(%.1f, %.1f)", centre.x, centre.y);
  return "learned '" + label + "' at " + where + "; " + std::to_string(memory_.size()) + " views" +
         (fault.empty() ? "" : "; NOT saved: " + fault);
}

void RecognizerRos::clickedPointCallback(const geometry_msgs::PointStampedConstPtr& msg) {
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!camera_info_ || last_image_.empty()) {
      ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: clicked point ignored: no camera_info or image yet");
      return;
    }
    const std::string camera_frame = last_header_.frame_id.empty() ? camera_info_->header.frame_id : last_header_.frame_id;
    geometry_msgs::TransformStamped c_T_w;
    try {
      c_T_w = tf_buffer_.lookupTransform(camera_frame, msg->header.frame_id, msg->header.stamp);
    } catch (const tf2::TransformException&) {
      c_T_w = tf_buffer_.lookupTransform(camera_frame, msg->header.frame_id, ros::Time(0));  // the latest
    }
    geometry_msgs::Point p;
    tf2::doTransform(msg->point, p, c_T_w);
    image_geometry::PinholeCameraModel camera;
    camera.fromCameraInfo(camera_info_);
    const auto seen = ros_edge::cameraPointToImage(camera, Eigen::Vector3d(p.x, p.y, p.z));
    if (!seen || seen->x > last_image_.cols - 1 || seen->y > last_image_.rows - 1) {
      ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: clicked point (%.3f, %.3f, %.3f) in the camera frame is "
                         "not in the image", p.x, p.y, p.z);
      return;
    }
    const cv::Point2d px = *seen;
    std::string label;
    pnh_.getParam("teach_label", label);
    if (label.empty()) {
      pending_click_ = px;
      ROS_INFO("neurodyn recogniser: clicked point at (%.1f, %.1f) px; the next learn without a region or point "
               "learns there", px.x, px.y);
      return;
    }
    ROS_INFO("neurodyn recogniser: %s", learnAt(label, px).c_str());
  } catch (const tf2::TransformException& e) {
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: clicked point ignored: %s", e.what());
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: clicked point ignored: %s", e.what());
  }
}

bool RecognizerRos::learn(Learn::Request& req, Learn::Response& res) {
  res.success = false;
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    if (req.label.empty()) {
      res.message = "learn: the label is empty";
    } else if (last_image_.empty()) {
      res.message = "learn: no image received yet";
    } else {
      const cv::Size size = last_image_.size();
      cv::Point2d centre;
      if (req.roi.width > 0 && req.roi.height > 0) {
        const auto& r = req.roi;
        if (static_cast<long>(r.x_offset) + r.width > size.width ||
            static_cast<long>(r.y_offset) + r.height > size.height) {
          res.message = "learn: region " + std::to_string(r.width) + "x" + std::to_string(r.height) + "+" +
                        std::to_string(r.x_offset) + "+" + std::to_string(r.y_offset) + " leaves the " +
                        std::to_string(size.width) + "x" + std::to_string(size.height) + " image";
        }
        centre = {r.x_offset + (r.width - 1) / 2.0, r.y_offset + (r.height - 1) / 2.0};
      } else if (req.use_point) {
        if (!(req.point.x >= 0 && req.point.y >= 0 && req.point.x <= size.width - 1 &&
              req.point.y <= size.height - 1))
          res.message = "learn: point (" + std::to_string(req.point.x) + ", " + std::to_string(req.point.y) +
                        ") is outside the " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                        " image";
        centre = {req.point.x, req.point.y};
      } else if (pending_click_) {
        centre = *pending_click_;
        pending_click_.reset();
      } else if (last_estimate_.shift_peak) {
        centre = last_estimate_.position;
      } else {
        centre = {(size.width - 1) / 2.0, (size.height - 1) / 2.0};
      }
      if (res.message.empty()) {
        res.message = learnAt(req.label, centre);
        res.success = true;
      }
    }
  } catch (const Error& e) {
    res.message = std::string("learn: ") + e.what();
  } catch (const cv::Exception& e) {
    res.message = std::string("learn (OpenCV): ") + e.what();
  } catch (const std::exception& e) {
    res.message = std::string("learn: ") + e.what();
  }
  if (!res.success) ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: %s", res.message.c_str());
  else ROS_INFO("neurodyn recogniser: %s", res.message.c_str());
  return true;
}

bool RecognizerRos::forget(Forget::Request& req, Forget::Response& res) {
  res.success = false;
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t n = memory_.forget(req.label);
    if (n == 0) {
      res.message = "forget: no object '" + req.label + "' in the memory";
    } else {
      const std::string fault = persist();
      const std::string dropped = dropVanishedTarget();
      res.success = true;
      res.message = "forgot " + std::to_string(n) + " views of '" + req.label + "'" +
                    (fault.empty() ? "" : "; NOT saved: " + fault) + (dropped.empty() ? "" : "; " + dropped);
    }
  } catch (const std::exception& e) {
    res.message = std::string("forget: ") + e.what();
  }
  if (!res.success) ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: %s", res.message.c_str());
  else ROS_INFO("neurodyn recogniser: %s", res.message.c_str());
  return true;
}

bool RecognizerRos::list(List::Request&, List::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, int> counts;
  for (const View& v : memory_.views()) ++counts[v.label];
  for (const auto& [label, n] : counts) {
    res.labels.push_back(label);
    res.views.push_back(n);
  }
  res.total_views = static_cast<int>(memory_.size());
  return true;
}

bool RecognizerRos::save(SaveLoad::Request& req, SaveLoad::Response& res) {
  res.success = false;
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string path = resolveInFolder(memory_dir_, req.name);
    memory_.save(path);
    res.success = true;
    res.message = "saved " + std::to_string(memory_.size()) + " views to " + path;
  } catch (const std::exception& e) {
    res.message = std::string("save: ") + e.what();
  }
  if (!res.success) ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: %s", res.message.c_str());
  else ROS_INFO("neurodyn recogniser: %s", res.message.c_str());
  return true;
}

bool RecognizerRos::load(SaveLoad::Request& req, SaveLoad::Response& res) {
  res.success = false;
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string path = resolveInFolder(memory_dir_, req.name);
    memory_.load(path);  // keeps the content when it throws
    const std::string dropped = dropVanishedTarget();
    recognizer_.reset();
    tracker_.reset();
    last_estimate_ = Estimate();
    // memory.ndm mirrors what is in use, so that a restart comes back with it.
    const std::string fault = persist();
    res.success = true;
    res.message = "loaded " + std::to_string(memory_.size()) + " views from " + path +
                  (fault.empty() ? "" : "; NOT saved as " + std::string(kMemoryFile) + ": " + fault) +
                  (dropped.empty() ? "" : "; " + dropped);
  } catch (const std::exception& e) {
    res.message = std::string("load: ") + e.what();
  }
  if (!res.success) ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: %s", res.message.c_str());
  else ROS_INFO("neurodyn recogniser: %s", res.message.c_str());
  return true;
}

bool RecognizerRos::reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  recognizer_.reset();
  scene_->reset();
  tracker_.reset();
  last_estimate_ = Estimate();
  res.success = true;
  res.message = scene_enabled_ ? "fields at rest, the scene empty" : "fields at rest";
  return true;
}

std::string RecognizerRos::dropVanishedTarget() {
  if (!scene_follow_.empty()) {
    bool known = false;
    for (const View& v : memory_.views()) known |= v.label == scene_follow_;
    if (!known) scene_follow_.clear();
  }
  const std::string target = recognizer_.target();
  if (target.empty()) return "";
  for (const View& v : memory_.views())
    if (v.label == target) return "";
  recognizer_.setTarget("", memory_);
  tracker_.reset();
  last_estimate_ = Estimate();
  return "no view of '" + target + "' is left: looking for any object again";
}

bool RecognizerRos::find(Find::Request& req, Find::Response& res) {
  res.success = false;
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!req.label.empty() && memory_.empty()) {
      res.message = "find: the memory is empty; learn '" + req.label + "' first";
    } else if (scene_enabled_) {
      // The scene keeps every object; find picks which one object_pose follows.
      const auto labels = memory_.labels();
      if (!req.label.empty() && std::find(labels.begin(), labels.end(), req.label) == labels.end()) {
        res.message = "find: no object '" + req.label + "' in the memory (" + std::to_string(memory_.size()) + " views)";
      } else {
        scene_follow_ = req.label;
        res.success = true;
        const cv::Point2d centre(last_image_.empty() ? 0.0 : (last_image_.cols - 1) / 2.0,
                                 last_image_.empty() ? 0.0 : (last_image_.rows - 1) / 2.0);
        const SceneEntry* e = scene_->pick(req.label, centre);
        res.message = (req.label.empty() ? std::string("following the most confident object of the scene")
                                         : "following '" + req.label + "' in the scene") +
                      (e ? "; now " + e->label + " #" + std::to_string(e->instance) : "; not in the scene yet");
      }
    } else {
      recognizer_.setTarget(req.label, memory_);  // throws for an unknown label, changing nothing
      tracker_.reset();
      last_estimate_ = Estimate();
      res.success = true;
      res.message = req.label.empty() ? "looking for any learned object" : "looking for '" + req.label + "'";
    }
  } catch (const Error& e) {
    res.message = std::string("find: ") + e.what();
  } catch (const std::exception& e) {
    res.message = std::string("find: ") + e.what();
  }
  if (!res.success) ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: %s", res.message.c_str());
  else ROS_INFO("neurodyn recogniser: %s", res.message.c_str());
  return true;
}

}  // namespace neurodyn
