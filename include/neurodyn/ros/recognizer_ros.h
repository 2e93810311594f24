// neurodyn ROS edge: the recogniser on a ROS image stream. Wiring only: images in, the core's
// Recognizer stepped on them, its estimate out as messages; services that teach and manage the memory.
// Every callback catches what the core (neurodyn::Error) and OpenCV throw, logs it throttled and goes
// on. The nodelet (src/nodelets/recognizer_nodelet.cpp) only constructs this class.
//
// Topics (relative to the private node handle unless said otherwise):
//   in   image (public; image_transport), camera_info (public; optional), /clicked_point
//        (geometry_msgs/PointStamped, rviz's Publish Point: projected into the image through tf2 and
//        camera_info, then learned as ~teach_label if that parameter is set, else by the next learn
//        call that gives neither region nor point)
//   out  recognition (neurodyn/Recognition), markers (visualization_msgs/MarkerArray for rviz, while
//        subscribed: an arrow at the object's pose along its yaw, its label, its outline, coloured by
//        state; at ~object_pose's pose when there is one, else in the image's frame: markers.h),
//        object_pose (geometry_msgs/PoseStamped in workspace_frame, and a tf frame
//        "neurodyn_<label>", while recognised, when workspace_frame is set, camera_info has come and tf2
//        knows the camera in the workspace: the viewing ray of (x, y) on the plane z = table_z),
//        debug/fields, debug/backprojection, debug/overlay (sensor_msgs/Image, drawn only when subscribed)
// Services: learn, forget, list, save, load, reset, find (neurodyn/Find: look for one named object,
// top-down; "" for any; forgetting or loading a memory without it goes back to any). Diagnostics (/diagnostics, once a second): input
// rate, time per frame and per iteration, views and objects learned, state, frames dropped, and
// counters since the start: images received, images skipped (gaps in the publisher's header.seq:
// pushed out of the input queue of one by a newer image, or lost on the way), images answered.
// The input queue holds one image: a recogniser slower than its camera answers the newest image and
// drops the older ones, so its latency stays within about two of its own frame times.
// dynamic_reconfigure (cfg/Recognizer.cfg): iterations per frame, feature thresholds, channel weights,
// resting levels and time constants; it starts from the values loaded, and a change of a core
// parameter rebuilds the core's recogniser (fields to rest, learned views kept).
// Parameters: config (path of the core's parameter file, default the package's config/recognizer.yaml),
//   iterations_per_frame (3), memory_dir ($ROS_HOME/neurodyn), lost_after_frames (10),
//   image_timeout (1.0 s; 0 turns the check off), workspace_frame ("": no pose), table_z (0 m),
//   master_check_period (1.0 s between polls of the master, 0 turns it off: see master_watch.h; after
//   the master restarts, the topics, services and private parameters are registered with the new one).
// The input path and the pose on the table (ros/table_input.h): view (camera|table: the recogniser
//   works on the camera image or on the table-rectified view; recognition x, y stay camera pixels,
//   its angle is the input's), table_view/*, depth, depth_for_pose; out debug/table_view (the view
//   with the recognition drawn on it, table view only). A view learned with depth (or in the
//   table view's geometry) keeps its height above the table, which puts object_pose at its foot.
// The scene inventory (~scene true, default false; dynamic_reconfigure too; core: scene.h): the loop
//   attends to one learned object after another (inhibition of return) and keeps a list of them all.
//   out  objects (neurodyn/SceneObjects, every frame), objects_markers (visualization_msgs/MarkerArray:
//        a labelled marker per object, in workspace_frame where the pose is known, else in the image's
//        frame at 1 px = 1 mm), a tf frame "neurodyn_<label>_<instance>" per tracked object with a pose.
//   recognition is the object attended in this frame; find picks the object of that label ("" any) that
//   is most confident (ties: nearest the image centre) and drives object_pose and "neurodyn_<label>"
//   with it. The scene's parameters are config's scene section; the scene clock follows the image
//   stamps (the frame interval shared among the frame's iterations). scene_iterations_per_frame (6;
//   0: iterations_per_frame): the scene's search goes through every object in turn, about 20
//   iterations each, so it takes more iterations of a frame than tracking one object does (each
//   further iteration on one frame costs a small part of the frame's features and grid).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <cv_bridge/cv_bridge.h>
#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "neurodyn/Find.h"
#include "neurodyn/Forget.h"
#include "neurodyn/Learn.h"
#include "neurodyn/List.h"
#include "neurodyn/Recognition.h"
#include "neurodyn/RecognizerConfig.h"
#include "neurodyn/SaveLoad.h"
#include "neurodyn/SceneObjects.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/recognizer.h"
#include "neurodyn/core/scene.h"
#include "neurodyn/ros/markers.h"
#include "neurodyn/ros/recognition_state.h"

namespace neurodyn {

namespace ros_edge {
class MasterWatch;
class TableInput;
}

class RecognizerRos {
public:
  /// Reads the parameters, loads the memory, advertises and subscribes. Throws neurodyn::Error for a
  /// parameter file that cannot be read (the nodelet cannot work without one).
  RecognizerRos(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// Stops every callback first, so that none can run while the state below is destroyed.
  ~RecognizerRos();

  static constexpr const char* kMemoryFile = "memory.ndm";

private:
  void imageCallback(const sensor_msgs::ImageConstPtr& msg);
  void processImage(const sensor_msgs::ImageConstPtr& msg);
  void clickedPointCallback(const geometry_msgs::PointStampedConstPtr& msg);
  /// Learns a view on the last image, centred at a camera pixel (mutex_ held); the message for the caller.
  std::string learnAt(const std::string& label, cv::Point2d centre);
  void cameraInfoCallback(const sensor_msgs::CameraInfoConstPtr& msg);
  void timeoutCallback(const ros::WallTimerEvent& event);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  void countDropped();
  RecognizerConfig currentConfig() const;
  void reconfigure(RecognizerConfig& config, uint32_t level);

  bool learn(Learn::Request& req, Learn::Response& res);
  bool forget(Forget::Request& req, Forget::Response& res);
  bool list(List::Request& req, List::Response& res);
  bool save(SaveLoad::Request& req, SaveLoad::Response& res);
  bool load(SaveLoad::Request& req, SaveLoad::Response& res);
  bool reset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool find(Find::Request& req, Find::Response& res);
  /// After the memory changed: a target with no views left is dropped (the search is for any object
  /// again); returns what was done, "" when nothing. Under mutex_.
  std::string dropVanishedTarget();

  void loadMemoryAtStart();
  void watchMaster();
  /// Saves the memory to memory_dir/memory.ndm; "" on success, else what went wrong (logged).
  std::string persist();
  void publish(const std_msgs::Header& header, RecognitionState state, const Estimate& estimate);
  /// The recognised object on the table plane; false (and why) when it cannot be had.
  /// `source` (when given): where the foot came from ("depth", "height" or "table", TableInput::Pose);
  /// `moved_px` (when given): the object's camera pixel where depth found it beside the estimate.
  bool objectPose(const std_msgs::Header& header, const Estimate& estimate, geometry_msgs::PoseStamped& pose,
                  std::string& why, Eigen::Isometry3d* workspace_T_camera = nullptr, std::string* source = nullptr,
                  std::optional<cv::Point2d>* moved_px = nullptr);
  /// ~markers for this frame (src/ros/markers.cpp): at `pose` when given, else in the image's frame
  /// (`why` says why, in the diagnostics).
  void publishMarkers(const std_msgs::Header& header, RecognitionState state, const Estimate& estimate,
                      const geometry_msgs::PoseStamped* pose, const Eigen::Isometry3d* workspace_T_camera,
                      const std::string& why);
  void publishDebug(const std_msgs::Header& header, const cv::Mat& image, const Estimate& estimate);
  /// The scene inventory: ~objects, its markers, a tf frame per object, and object_pose for the one
  /// followed (~find). Under mutex_.
  void publishScene(const std_msgs::Header& header);
  /// Iterations of the scene on this frame; the attended object's estimate. Under mutex_.
  Estimate stepScene(const FeatureMaps& maps, const ros::Time& stamp);
  /// The scene's entry ~find follows now (most confident of scene_follow_, ties nearest the input's
  /// centre), or nullptr. Under mutex_.
  const SceneEntry* followedEntry() const;
  /// dynamic_reconfigure's scene group: on/off (the loop changes hands, both from rest) and the scene's
  /// own parameters (handed to the tracker, its entries kept); p.scene ends as what is in use.
  void reconfigureScene(const RecognizerConfig& config, Params& p);
  /// ~find with the scene on: which entry object_pose follows; the answer's message.
  std::string findInScene(const std::string& label);

  ros::NodeHandle nh_, pnh_;
  image_transport::ImageTransport it_;
  image_transport::Subscriber image_sub_;
  ros::Subscriber info_sub_, click_sub_;
  ros::Publisher recognition_pub_, markers_pub_, pose_pub_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  image_transport::Publisher fields_pub_, backprojection_pub_, overlay_pub_, table_view_pub_;
  ros::ServiceServer learn_srv_, forget_srv_, list_srv_, save_srv_, load_srv_, reset_srv_, find_srv_;
  ros::WallTimer timeout_timer_, diagnostics_timer_;
  diagnostic_updater::Updater diagnostics_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<RecognizerConfig>> reconfigure_;
  std::unique_ptr<ros_edge::MasterWatch> master_watch_;
  std::unique_ptr<ros_edge::TableInput> table_input_;  // under mutex_ like what follows

  // Everything below is guarded by mutex_ (a multi-threaded nodelet manager may run the image and
  // service callbacks at once).
  std::mutex mutex_;
  Params params_;
  Memory memory_;
  Recognizer recognizer_;
  StateTracker tracker_;
  int iterations_per_frame_ = 3;
  int scene_iterations_per_frame_ = 6;  // with the scene on (0: iterations_per_frame_)
  /// The loop iterations a frame gets now (the scene's count while the scene is on).
  int frameIterations() const {
    return scene_enabled_ && scene_iterations_per_frame_ > 0 ? scene_iterations_per_frame_ : iterations_per_frame_;
  }
  int lost_after_frames_ = 10;
  double image_timeout_ = 1.0;
  std::string workspace_frame_;
  double table_z_ = 0;
  std::string memory_dir_;
  sensor_msgs::ImageConstPtr last_msg_;
  cv::Mat last_image_;              // 8-bit BGR or mono, as the core takes it; its data may be last_msg_'s
  cv::Mat last_input_;              // what the recogniser saw: last_image_ or its table view
  std_msgs::Header last_header_;
  ros::WallTime last_image_time_;
  Estimate last_estimate_;
  // This frame's recognised object where depth found it beside the estimate, camera pixels: the
  // recognition message and the overlay show it there (publish, publishDebug).
  std::optional<cv::Point2d> moved_px_;
  std::optional<cv::Point2d> pending_click_;  // a clicked point waiting for the next learn call [px]
  // The scene inventory (~scene; recognizer_ros_scene.cpp): the tracker, when the last frame came,
  // what ~find follows.
  bool scene_enabled_ = false;
  std::unique_ptr<SceneTracker> scene_;
  ros::Publisher objects_pub_, objects_markers_pub_;
  ros::Time scene_last_stamp_;
  std::string scene_follow_;        // the label ~find asked for ("" any)
  // Each entry's last pose from depth, and where it stood then: a frame whose depth has not come
  // does not replace it while the entry stays put (publishScene).
  struct ScenePose {
    cv::Point2d position;
    double angle_deg = 0;
    geometry_msgs::PoseStamped pose;
    Eigen::Isometry3d workspace_T_camera = Eigen::Isometry3d::Identity();
  };
  std::map<int, ScenePose> scene_depth_poses_;
  sensor_msgs::CameraInfoConstPtr camera_info_;
  std::optional<ros_edge::ObjectPlacement> last_placement_;  // the markers' last RECOGNIZED place (for LOST)
  std::string markers_where_;  // the frame the last markers went out in, and why (diagnostics)
  // Figures since the last diagnostics report.
  struct Figures {
    int frames = 0, dropped = 0, iterations = 0, poses = 0;
    double frame_ms = 0, iteration_ms = 0, pose_ms = 0;  // summed
    ros::WallTime since;
  } figures_;
  // Counters since the start (diagnostics), for a watcher that must tell a stalled input from a
  // stalled recogniser. header.seq is numbered by roscpp per publication (not within one process).
  struct Totals {
    std::uint64_t received = 0, skipped = 0, answered = 0;
    std::uint32_t last_seq = 0;
    bool have_seq = false;
  } totals_;
  void countReceived(std::uint32_t seq);  // call with mutex_ held
};

}  // namespace neurodyn
