// RecognizerRos: set-up, the memory file, the master watch, dynamic_reconfigure and diagnostics.
// The image input and stepping, the services and the publishing are in recognizer_ros_*.cpp.
#include "neurodyn/ros/recognizer_ros.h"

#include <cstdlib>
#include <filesystem>

#include <opencv2/core/utility.hpp>
#include <ros/package.h>
#include <visualization_msgs/MarkerArray.h>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/master_watch.h"
#include "neurodyn/ros/memory_folder.h"
#include "neurodyn/ros/table_input.h"

#include "recognizer_ros_detail.h"

namespace neurodyn {

using recognizer_ros_detail::kThrottle;

namespace {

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
  pnh_.param("scene_iterations_per_frame", scene_iterations_per_frame_, 6);
  if (scene_iterations_per_frame_ < 0) {
    ROS_ERROR("neurodyn recogniser: scene_iterations_per_frame must be 0 (as iterations_per_frame) or more, "
              "got %d; using 0", scene_iterations_per_frame_);
    scene_iterations_per_frame_ = 0;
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
  // A thread of its own: a frame waits (tf_wait) for the camera's pose at its stamp, which the
  // nodelet's single-threaded queue would only deliver after that frame.
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_, true);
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
  c.scene_iterations_per_frame = scene_iterations_per_frame_;
  c.lost_after_frames = lost_after_frames_;
  c.scene = scene_enabled_;
  return c;
}

void RecognizerRos::reconfigure(RecognizerConfig& config, uint32_t level) {
  std::lock_guard<std::mutex> lock(mutex_);
  iterations_per_frame_ = std::max(1, config.iterations_per_frame);
  scene_iterations_per_frame_ = std::max(0, config.scene_iterations_per_frame);
  lost_after_frames_ = std::max(0, config.lost_after_frames);
  tracker_.setLostAfterFrames(lost_after_frames_);
  Params p = params_;
  mirror(p, config, false);
  reconfigureScene(config, p);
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
  status.add("time per metric pose [ms]", f.poses ? f.pose_ms / f.poses : 0.0);
  status.add("iterations per frame", frameIterations());
  status.add("scene objects", scene_enabled_ ? std::to_string(scene_->entries().size()) : std::string("off"));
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

}  // namespace neurodyn
