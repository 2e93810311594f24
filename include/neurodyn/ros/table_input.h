// neurodyn ROS edge: the recogniser's input path and the object's place on the table. Wires tf2,
// camera_info and an optional registered depth image into the ROS-free geometry of
// neurodyn/core/table_view.h:
// - view "camera": the recogniser sees the camera image as it comes;
// - view "table": it sees the table-rectified view (a top-down picture of the table at a fixed metric
//   scale around the table point on the optical axis, recomputed every frame from tf as the head
//   moves); learning and recognising both happen there, positions are mapped back to camera pixels
//   for the recognition message, the overlay and the gaze.
// The object's pose on the table: its foot from the depth of its region (the object pixels around
// the recognised centre) where depth comes; else the point seen at the height its view was learned at, dropped to the table; else
// (height unknown) where the viewing ray meets the table.
//
// Parameters (private): view (camera|table, default camera), table_view/metres_per_pixel (0.002 m),
//   table_view/width (0.96 m), table_view/height (0.72 m), table_view/recentre (0.5: the view stays
//   put on the table while the gaze point is within this share of its half-size of the view's centre,
//   and is centred on it again when it goes farther; 0: centred every frame; while an object is
//   followed (follow()) the view stays put as long as that object lies well inside it, so that the
//   head turning towards it does not make it jump in the view), table_view/up_frame (base_link: the frame
//   whose x axis points up in the view; "" for the camera's heading at each frame), depth (false: set
//   it to subscribe depth/image_raw, 32FC1 in m or 16UC1 in mm, registered to the colour image),
//   depth_for_pose (true; false uses depth only to learn heights), depth_max_offset (0.05 s between the
//   colour image's stamp and the depth image's), depth_wait (0.1 s: how long a colour frame waits for
//   the depth image of its own stamp when that has not come yet; then the nearest within the offset),
//   tf_wait (0.05 s: how long a frame waits for the camera's pose at its own stamp; then the latest).
// Subscribes (public, when depth): depth/image_raw, on a callback queue and thread of its own, so that
// it comes while a colour frame waits for it.
#pragma once
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <image_geometry/pinhole_camera_model.h>
#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>

#include "neurodyn/core/recognizer.h"
#include "neurodyn/core/table_view.h"

namespace neurodyn {
namespace ros_edge {

class TableInput {
public:
  /// Reads the parameters and subscribes to depth when asked. Throws neurodyn::Error for a view
  /// other than camera or table, bad table_view parameters, or the table view without workspace_frame.
  TableInput(ros::NodeHandle nh, ros::NodeHandle pnh, tf2_ros::Buffer& tf, const std::string& workspace_frame,
             double table_z);
  ~TableInput();

  bool tableView() const { return table_view_; }
  bool depthSubscribed() const { return static_cast<bool>(depth_sub_); }

  /// The geometry of one colour frame: the camera model, the camera's pose over the table (from tf at
  /// the stamp, else the latest), the view (table view: always; camera view: for the geometry only),
  /// the depth image nearest the stamp. Returns "" when the recogniser can work on it, else why not
  /// (table view without camera_info or tf). The camera view works without any of it.
  std::string prepare(const std_msgs::Header& header, const sensor_msgs::CameraInfoConstPtr& info,
                      cv::Size image_size);
  /// The recogniser's input from the camera image: the image itself, or its table view.
  cv::Mat input(const cv::Mat& camera_image);
  /// The feature maps of the last input(): in the table view without features beyond the camera's
  /// picture and along its border (seenMapMask; the mask made again only when the view moves).
  FeatureMaps features(const cv::Mat& input, const FeatureParams& params);

  /// Between the recogniser's input pixels and camera pixels (identity in the camera view).
  cv::Point2d toCamera(cv::Point2d input_px) const;
  std::optional<cv::Point2d> toInput(cv::Point2d camera_px) const;
  /// The estimate as drawn on the camera image: position in camera pixels, the angle that of its
  /// direction there.
  Estimate toCamera(const Estimate& e) const;
  /// A mask of the input (any size: scaled to the input's) in camera pixels.
  cv::Mat1b maskToCamera(const cv::Mat1b& input_mask) const;

  /// The height [m] above the table of the learned centre (input pixels) from depth; NaN without.
  /// Also keeps the object's footprint radius from depth for `label` (see pose()).
  /// Its foot is taken along the principal axis of its points on the table (a disc's for `symmetry` 0),
  /// and that axis's turn from the learned view's yaw is kept for `label` too.
  double learnedHeight(cv::Point2d input_px, const std::string& label, std::string* how = nullptr, int symmetry = 1);

  struct Pose {
    bool valid = false;
    std::string error;
    Eigen::Vector3d position;  ///< the object's foot on the table, workspace frame [m]
    double yaw = 0;            ///< about the table's normal [rad]
    std::string source;        ///< "depth", "height" (learned), or "table" (the viewing ray on the table)
    bool turn_from_depth = false;  ///< the yaw is the footprint's (depth), not the recognised turn
    /// Where depth found the object beside the estimate (DepthPose::moved_far): its middle in camera
    /// pixels (the estimate's pixel lies on what the object touches).
    std::optional<cv::Point2d> moved_camera_px;
  };
  /// The object of estimate `e` (input pixels) on the table: from depth, among the object pixels
  /// connected to its centre whose table points lie within 1.5 times its footprint radius learned
  /// with depth (+1 cm; while this node runs: the radius is not in the memory file) of the estimate
  /// without depth, else within half the template's side (`template_px` input pixels); else at
  /// `height_m` (its view's, NaN unknown) dropped to the table; else where its ray meets the table.
  /// The depth foot is the middle of the object's extent along and across its own recognised axis,
  /// or for `symmetry` 0 (any turn alike: a disc on the table) its near edge plus half its width.
  /// With depth, the yaw is the turn at which the object's footprint seen from above fits the one
  /// learned (neurodyn::chooseTurn) where that fits clearly better than the recognised turn. Where
  /// the learned heights fit nothing near the estimate but fit beside it, the object is there
  /// (Pose::moved_camera_px).
  Pose pose(const Estimate& e, double height_m, double template_px, int symmetry = 1);

  /// The object the recogniser follows, at input pixel `input_px` of this frame (nullopt: none): the
  /// table view stays put on the table while it lies inside the view's middle (three quarters of
  /// each side), whatever the gaze does. A view centred again would move the object in it by as much
  /// as the head turned, and the recogniser's fields would still hold it where it was.
  void follow(const std::optional<cv::Point2d>& input_px);

  const std::optional<TableView>& view() const { return view_; }
  /// The camera's pose in the workspace frame at the last frame (from tf), once known.
  const std::optional<Eigen::Isometry3d>& workspaceTCamera() const { return workspace_T_camera_; }
  bool haveDepth() const { return !depth_.empty(); }

private:
  void depthCallback(const sensor_msgs::ImageConstPtr& msg);
  /// depth_ from the queue: the image of this frame's stamp (waiting up to wait_s for it), else the
  /// nearest within depth_max_offset.
  void findDepth(double wait_s);

  tf2_ros::Buffer& tf_;
  std::string workspace_frame_, up_frame_;
  double table_z_ = 0;
  bool table_view_ = false, depth_for_pose_ = true;
  double depth_max_offset_ = 0.05;
  DepthPoseOptions depth_pose_;  // the learned heights' fit: depth_pose/other_turns, coarse_keep, far_reach, far_cost
  TableViewParams params_;
  ros::CallbackQueue depth_queue_;  // the depth subscription's, served by depth_spinner_
  std::unique_ptr<ros::AsyncSpinner> depth_spinner_;
  image_transport::Subscriber depth_sub_;
  double tf_wait_ = 0.05;
  std::mutex depth_mutex_;
  std::condition_variable depth_cv_;
  double depth_wait_ = 0.1;
  std::deque<sensor_msgs::ImageConstPtr> depth_msgs_;
  bool warned_distortion_ = false;

  // This frame's geometry.
  image_geometry::PinholeCameraModel camera_;
  bool have_camera_ = false;
  cv::Size image_size_;
  cv::Matx33d K_;
  std::optional<Eigen::Isometry3d> workspace_T_camera_;
  std::optional<TableView> view_;
  TableWarper warper_;  // the camera image into the view, its maps kept while the head is still
  cv::Mat1b seen_maps_;       // seenMapMask of the warper's footprint ...
  long seen_maps_made_ = -1;  // ... for this count of its maps
  double recentre_ = 0.5;
  std::optional<Eigen::Vector2d> centre_;  // the view's centre on the table while it stays put
  std::optional<Eigen::Vector2d> followed_;  // the recognised object's table point (view's plane) [m]
  cv::Mat1f depth_;                       // this frame's depth [m]; may share depth_msg_'s buffer
  sensor_msgs::ImageConstPtr depth_msg_;  // keeps that buffer alive while the depth thread drops it from the queue
  ros::Time stamp_;
  // What the views learned with depth know of their objects on the table, by label: reach, long
  // axis, footprint and heights from above (depthPose).
  std::map<std::string, LearnedFootprint> learned_;
  std::map<std::string, Eigen::Vector2d> silhouette_feet_;  // the last foot without depth per label [m]
  cv::Mat view_image_;
};

}  // namespace ros_edge
}  // namespace neurodyn
