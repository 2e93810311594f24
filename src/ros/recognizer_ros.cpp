#include "neurodyn/ros/recognizer_ros.h"
#include "neurodyn/ros/image_input.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include <opencv2/core/utility.hpp>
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
#include "neurodyn/ros/markers.h"
#include "neurodyn/ros/master_watch.h"
#include "neurodyn/ros/memory_folder.h"
#include "neurodyn/ros/table_geometry.h"
#include "neurodyn/ros/table_input.h"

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
  // OpenCV's worker threads for the whole process (cv::setNumThreads): 1, the default, keeps the
  // recogniser on one core; 2 or more runs the feature maps' channels and the grid histograms' bins
  // in parallel; 0 leaves OpenCV's own choice (every core) in place.
  int threads = 1;
  pnh_.param("threads", threads, 1);
  if (threads < 0) {
    ROS_ERROR("neurodyn recogniser: threads must be 0 (OpenCV's default) or more, got %d; using 1", threads);
    threads = 1;
  }
  if (threads > 0) cv::setNumThreads(threads);
  ROS_INFO("neurodyn recogniser: %d OpenCV thread(s)", cv::getNumThreads());
  pnh_.param("lost_after_frames", lost_after_frames_, 10);
  lost_after_frames_ = std::max(0, lost_after_frames_);
  tracker_.setLostAfterFrames(lost_after_frames_);
  pnh_.param("image_timeout", image_timeout_, 1.0);
  pnh_.param<std::string>("memory_dir", memory_dir_, "");
  if (memory_dir_.empty()) memory_dir_ = defaultMemoryDir();
  pnh_.param<std::string>("workspace_frame", workspace_frame_, "");
  pnh_.param("table_z", table_z_, 0.0);
  std::error_code ec;
  std::filesystem::create_directories(memory_dir_, ec);
  if (ec) ROS_ERROR("neurodyn recogniser: cannot create memory_dir %s: %s", memory_dir_.c_str(), ec.message().c_str());
  loadMemoryAtStart();

  image_transport::ImageTransport pit(pnh_);
  recognition_pub_ = pnh_.advertise<Recognition>("recognition", 10);
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_, false);  // no thread of its own
  table_input_ = std::make_unique<ros_edge::TableInput>(nh_, pnh_, tf_buffer_, workspace_frame_, table_z_);
  if (!workspace_frame_.empty()) {
    pose_pub_ = pnh_.advertise<geometry_msgs::PoseStamped>("object_pose", 10);
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  }
  click_sub_ = nh_.subscribe("/clicked_point", 1, &RecognizerRos::clickedPointCallback, this);
  fields_pub_ = pit.advertise("debug/fields", 1);
  backprojection_pub_ = pit.advertise("debug/backprojection", 1);
  overlay_pub_ = pit.advertise("debug/overlay", 1);
  if (table_input_->tableView()) table_view_pub_ = pit.advertise("debug/table_view", 1);
  learn_srv_ = pnh_.advertiseService("learn", &RecognizerRos::learn, this);
  forget_srv_ = pnh_.advertiseService("forget", &RecognizerRos::forget, this);
  list_srv_ = pnh_.advertiseService("list", &RecognizerRos::list, this);
  save_srv_ = pnh_.advertiseService("save", &RecognizerRos::save, this);
  load_srv_ = pnh_.advertiseService("load", &RecognizerRos::load, this);
  reset_srv_ = pnh_.advertiseService("reset", &RecognizerRos::reset, this);
  find_srv_ = pnh_.advertiseService("find", &RecognizerRos::find, this);
  // A queue of one: a new image replaces the one waiting, so the next frame processed is the newest.
  image_sub_ = it_.subscribe("image", 1, &RecognizerRos::imageCallback, this);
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

// When the master restarts, the watch registers the whole process (topics, services, the private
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
  table_input_.reset();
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

void RecognizerRos::countReceived(std::uint32_t seq) {
  ++totals_.received;
  if (totals_.have_seq && seq > totals_.last_seq) totals_.skipped += seq - totals_.last_seq - 1;
  totals_.last_seq = seq;
  totals_.have_seq = seq > 0;  // 0: not numbered (a publisher in this process), or the first
}

void RecognizerRos::imageCallback(const sensor_msgs::ImageConstPtr& msg) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    countReceived(msg->header.seq);
  }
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
  last_input_ = cv::Mat();
  // This frame's camera model, pose over the table and depth; the recogniser's input from them.
  const std::string unusable = table_input_->prepare(msg->header, camera_info_, image.size());
  if (!unusable.empty()) {
    ++figures_.dropped;
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: image dropped: %s", unusable.c_str());
    return;
  }
  last_input_ = table_input_->input(image);

  Estimate estimate;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  if (!memory_.empty()) {
    const FeatureMaps maps = computeFeatures(last_input_, params_.features);
    const Clock::time_point t1 = Clock::now();
    for (int i = 0; i < iterations_per_frame_; ++i) estimate = recognizer_.step(maps, memory_, params_.dynamics.dt);
    figures_.iterations += iterations_per_frame_;
    figures_.iteration_ms += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
  }
  ++figures_.frames;
  figures_.frame_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  last_estimate_ = estimate;
  const RecognitionState state = tracker_.update(estimate);
  // The table view stays put on the table around the object being followed.
  const bool following = state == RecognitionState::kRecognized || state == RecognitionState::kDeciding;
  table_input_->follow(following ? std::optional<cv::Point2d>(estimate.position) : std::nullopt);
  publish(msg->header, state, estimate);
  ++totals_.answered;
  publishDebug(msg->header, last_image_, estimate);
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
}

}  // namespace

RecognizerConfig RecognizerRos::currentConfig() const {
  RecognizerConfig c = RecognizerConfig::__getDefault__();
  Params p = params_;
  mirror(p, c, true);
  c.iterations_per_frame = iterations_per_frame_;
  c.lost_after_frames = lost_after_frames_;
  return c;
}

void RecognizerRos::reconfigure(RecognizerConfig& config, uint32_t level) {
  std::lock_guard<std::mutex> lock(mutex_);
  iterations_per_frame_ = std::max(1, config.iterations_per_frame);
  lost_after_frames_ = std::max(0, config.lost_after_frames);
  tracker_.setLostAfterFrames(lost_after_frames_);
  Params p = params_;
  mirror(p, config, false);
  if (toYaml(p) == toYaml(params_)) return;
  try {
    validate(p);
    Recognizer fresh(p);
    Memory memory(p);  // the same views; learning from now on with the new feature thresholds
    for (const View& v : memory_.views()) memory.add(v);
    fresh.setTarget(recognizer_.target(), memory);  // still looking for the same object
    params_ = p;
    recognizer_ = std::move(fresh);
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
  else if (!workspace_frame_.empty() && !markers_where_.empty() && markers_where_.rfind("on the table", 0) != 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "markers in the image's frame: no metric pose");
  else status.summary(diagnostic_msgs::DiagnosticStatus::OK, stateName(tracker_.state()));
  status.add("input rate [Hz]", f.frames / seconds);
  status.add("frames dropped", f.dropped);
  status.add("looking for", recognizer_.target().empty() ? std::string("any object") : recognizer_.target());
  status.add("time per frame [ms]", f.frames ? f.frame_ms / f.frames : 0.0);
  status.add("time per iteration [ms]", f.iterations ? f.iteration_ms / f.iterations : 0.0);
  status.add("iterations per frame", iterations_per_frame_);
  status.add("views", memory_.size());
  status.add("objects", memory_.labels().size());
  status.add("state", stateName(tracker_.state()));
  status.add("markers", markers_where_.empty() ? std::string("none sent (no subscriber or nothing seen)") : markers_where_);
  status.add("label", tracker_.state() == RecognitionState::kLost ? tracker_.lastDecision().label
                                                                 : last_estimate_.label);
  status.add("images received since start", totals_.received);
  status.add("images skipped since start", totals_.skipped);
  status.add("images answered since start", totals_.answered);
  status.add("last image seq", totals_.last_seq);
  figures_ = Figures();
  figures_.since = ros::WallTime::now();
}

void RecognizerRos::publish(const std_msgs::Header& header, RecognitionState state, const Estimate& estimate) {
  // LOST reports the last decision; the other states what this frame read out. e_in is in the
  // recogniser's input (camera image or table view), e in camera pixels.
  const Estimate& e_in = state == RecognitionState::kLost ? tracker_.lastDecision() : estimate;
  const Estimate e = table_input_->toCamera(e_in);
  auto msg = boost::make_shared<Recognition>();
  msg->header = header;
  msg->state = static_cast<std::uint8_t>(state);
  msg->label = e.label;
  msg->target = recognizer_.target();
  msg->confidence = state == RecognitionState::kLost ? 0.0 : e.confidence;
  msg->x = e.position.x;
  msg->y = e.position.y;
  msg->angle = e_in.angle_deg * M_PI / 180.0;
  msg->scale = e.scale;
  msg->iterations = estimate.iteration;
  msg->activations = estimate.activations;
  msg->labels.reserve(memory_.size());
  for (const View& v : memory_.views()) msg->labels.push_back(v.label);
  if (msg->activations.size() != msg->labels.size()) msg->activations.assign(msg->labels.size(), 0.0);
  recognition_pub_.publish(msg);

  // The metric pose, once per frame, for ~object_pose and its tf frame (while recognised) and for the
  // markers (while recognised or deciding).
  const bool markers = markers_pub_.getNumSubscribers() > 0;
  const bool placed = state == RecognitionState::kRecognized || state == RecognitionState::kDeciding;
  geometry_msgs::PoseStamped pose;
  Eigen::Isometry3d w_M_c;
  std::string why = "no workspace_frame set";
  bool metric = false;
  if (!workspace_frame_.empty() && ((tf_broadcaster_ && state == RecognitionState::kRecognized) || (markers && placed)))
    metric = objectPose(header, e_in, pose, why, &w_M_c);
  if (tf_broadcaster_ && state == RecognitionState::kRecognized) {
    if (metric) {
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
  if (markers) publishMarkers(header, state, e, metric ? &pose : nullptr, metric ? &w_M_c : nullptr, why);
}

void RecognizerRos::publishMarkers(const std_msgs::Header& header, RecognitionState state, const Estimate& e,
                                   const geometry_msgs::PoseStamped* pose, const Eigen::Isometry3d* w_M_c,
                                   const std::string& why) {
  const View* view = e.view >= 0 && e.view < static_cast<int>(memory_.size()) ? &memory_.views()[e.view] : nullptr;
  if (state == RecognitionState::kSearching || e.label.empty()) {
    last_placement_.reset();
    markers_pub_.publish(ros_edge::deleteMarkers(header));
    return;
  }
  if (state == RecognitionState::kLost && last_placement_) {  // where it was last recognised
    ros_edge::ObjectPlacement where = *last_placement_;
    where.header.stamp = header.stamp;
    markers_pub_.publish(ros_edge::objectMarkers(state, e.label, 0.0, where, ros_edge::labelHeight(view)));
    return;
  }
  image_geometry::PinholeCameraModel camera;
  const bool have_camera = camera_info_ && camera.fromCameraInfo(camera_info_) && camera.fx() > 0;
  ros_edge::PlacementInput in;
  in.image_header = header;
  in.view = view;
  in.cell_px = params_.histograms.grid_step * params_.features.downsample;
  if (state == RecognitionState::kRecognized && !recognizer_.mask().empty() && !last_image_.empty()) {
    in.mask = recognizer_.mask();
    in.mask_scale_x = last_image_.cols / static_cast<double>(in.mask.cols);
    in.mask_scale_y = last_image_.rows / static_cast<double>(in.mask.rows);
  }
  in.camera = have_camera ? &camera : nullptr;
  Eigen::Isometry3d w_M_o;
  if (pose) {
    tf2::fromMsg(pose->pose, w_M_o);
    in.workspace_T_object = &w_M_o;
    in.workspace_T_camera = w_M_c;
  }
  in.workspace_frame = workspace_frame_;
  in.table_z = table_z_;
  const ros_edge::ObjectPlacement where = ros_edge::placeObject(e, in);
  markers_where_ = where.metric ? "on the table in " + workspace_frame_
                                : "the image's frame " + where.header.frame_id + " (" +
                                      (have_camera ? "1 m along the viewing ray" : "1 px = 1 mm") + "): " + why;
  if (state == RecognitionState::kRecognized) last_placement_ = where;
  markers_pub_.publish(ros_edge::objectMarkers(state, e.label, e.confidence, where, ros_edge::labelHeight(view)));
}

bool RecognizerRos::objectPose(const std_msgs::Header& header, const Estimate& e, geometry_msgs::PoseStamped& pose,
                               std::string& why, Eigen::Isometry3d* workspace_T_camera) {
  const double height =
      e.view >= 0 && e.view < int(memory_.size()) ? memory_.views()[e.view].height_m : std::nan("");
  const HistogramParams& hp = params_.histograms;
  const double template_px = double(hp.shape_cells) * hp.grid_step * params_.features.downsample;
  const int symmetry = e.view >= 0 && e.view < int(memory_.size()) ? memory_.views()[e.view].symmetry : 1;
  const ros_edge::TableInput::Pose on_table = table_input_->pose(e, height, template_px, symmetry);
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
  if (workspace_T_camera) {
    if (!table_input_->workspaceTCamera()) {
      why = "no camera pose over the table yet";
      return false;
    }
    *workspace_T_camera = *table_input_->workspaceTCamera();
  }
  return true;
}

void RecognizerRos::publishDebug(const std_msgs::Header& header, const cv::Mat& image, const Estimate& estimate) {
  const bool fields = fields_pub_.getNumSubscribers() > 0;
  const bool backprojection = backprojection_pub_.getNumSubscribers() > 0;
  const bool overlay = overlay_pub_.getNumSubscribers() > 0;
  const bool table_view = table_view_pub_ && table_view_pub_.getNumSubscribers() > 0;
  if (!fields && !backprojection && !overlay && !table_view) return;
  const cv::Mat bgr = toBgr(image);
  // The fields over the recogniser's own input; the rest on the camera image.
  if (fields && !memory_.empty())
    fields_pub_.publish(cv_bridge::CvImage(header, enc::BGR8,
                                           drawRecognizerState(toBgr(last_input_), recognizer_, estimate, memory_)).toImageMsg());
  if (table_view) {
    cv::Mat out = toBgr(last_input_).clone();
    if (!estimate.label.empty())
      drawEstimate(out, estimate, estimate.decided ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255));
    table_view_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
  if (backprojection) {
    // The input where the mask lets it through, a quarter of it elsewhere (all of it while undecided).
    cv::Mat out = bgr.clone();
    if (!recognizer_.mask().empty()) {
      const cv::Mat mask = table_input_->maskToCamera(recognizer_.mask());
      cv::Mat dim = bgr * 0.25;
      dim.copyTo(out, mask == 0);
    }
    backprojection_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
  if (overlay) {
    cv::Mat out = bgr.clone();
    if (!estimate.label.empty())
      drawEstimate(out, table_input_->toCamera(estimate), estimate.decided ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255));
    overlay_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
}

// --- Services --------------------------------------------------------------------------------------

std::string RecognizerRos::learnAt(const std::string& label, cv::Point2d centre) {
  if (last_input_.empty()) throw Error("no usable image yet (the table view needs camera_info and tf)");
  const std::optional<cv::Point2d> at = table_input_->toInput(centre);
  if (!at) throw Error("the point does not lie on the table inside the table view");
  memory_.learn(last_input_, label, *at);
  std::string how;
  const double height = table_input_->learnedHeight(*at, label, &how);
  if (std::isfinite(height)) memory_.setHeight(memory_.size() - 1, height);
  const std::string fault = persist();
  char where[96];
  if (table_input_->tableView())
    std::snprintf(where, sizeof where, "(%.1f, %.1f) px, (%.1f, %.1f) in the table view", centre.x, centre.y, at->x, at->y);
  else
    std::snprintf(where, sizeof where, "(%.1f, %.1f)", centre.x, centre.y);
  return "learned '" + label + "' at " + where + (how.empty() ? "" : "; " + how) + "; " +
         std::to_string(memory_.size()) + " views" + (fault.empty() ? "" : "; NOT saved: " + fault);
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
        centre = table_input_->toCamera(last_estimate_.position);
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
  tracker_.reset();
  last_estimate_ = Estimate();
  res.success = true;
  res.message = "fields at rest";
  return true;
}

std::string RecognizerRos::dropVanishedTarget() {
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
