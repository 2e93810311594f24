// RecognizerRos: publishing (recognition, ~object_pose and its tf, markers, the debug images).
#include "neurodyn/ros/recognizer_ros.h"

#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <image_geometry/pinhole_camera_model.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <sensor_msgs/image_encodings.h>
#include <visualization_msgs/MarkerArray.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/visualize.h"
#include "neurodyn/ros/markers.h"
#include "neurodyn/ros/table_geometry.h"
#include "neurodyn/ros/table_input.h"

#include "recognizer_ros_detail.h"

namespace neurodyn {

using recognizer_ros_detail::kThrottle;

namespace {

namespace enc = sensor_msgs::image_encodings;

cv::Mat toBgr(const cv::Mat& image) {
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

void RecognizerRos::publish(const std_msgs::Header& header, RecognitionState state, const Estimate& estimate) {
  // LOST reports the last decision; the other states what this frame read out. e_in is in the
  // recogniser's input (camera image or table view), e in camera pixels.
  const Estimate& e_in = state == RecognitionState::kLost ? tracker_.lastDecision() : estimate;
  const Estimate e = table_input_->toCamera(e_in);

  // The metric pose, once per frame, for ~object_pose and its tf frame (while recognised) and for the
  // markers (while recognised or deciding). Where depth found the named object beside the estimate
  // (the estimate on what it touches), the message's pixel is the object's: the gaze looks at what
  // the arm is sent to.
  const bool markers = markers_pub_.getNumSubscribers() > 0;
  const bool placed = state == RecognitionState::kRecognized || state == RecognitionState::kDeciding;
  geometry_msgs::PoseStamped pose;
  Eigen::Isometry3d w_M_c;
  std::string why = "no workspace_frame set";
  bool metric = false;
  moved_px_.reset();
  if (!workspace_frame_.empty() &&
      ((tf_broadcaster_ && state == RecognitionState::kRecognized && !scene_enabled_) || (markers && placed))) {
    const auto t0 = std::chrono::steady_clock::now();
    metric = objectPose(header, e_in, pose, why, &w_M_c, nullptr, &moved_px_);
    figures_.pose_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++figures_.poses;
  }

  auto msg = boost::make_shared<Recognition>();
  msg->header = header;
  msg->state = static_cast<std::uint8_t>(state);
  msg->label = e.label;
  msg->target = recognizer_.target();
  msg->confidence = state == RecognitionState::kLost ? 0.0 : e.confidence;
  msg->x = moved_px_ ? moved_px_->x : e.position.x;
  msg->y = moved_px_ ? moved_px_->y : e.position.y;
  msg->angle = e_in.angle_deg * M_PI / 180.0;
  msg->scale = e.scale;
  msg->iterations = estimate.iteration;
  msg->activations = estimate.activations;
  msg->labels.reserve(memory_.size());
  for (const View& v : memory_.views()) msg->labels.push_back(v.label);
  if (msg->activations.size() != msg->labels.size()) msg->activations.assign(msg->labels.size(), 0.0);
  recognition_pub_.publish(msg);

  if (tf_broadcaster_ && state == RecognitionState::kRecognized && !scene_enabled_) {  // the scene: publishScene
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
                               std::string& why, Eigen::Isometry3d* workspace_T_camera, std::string* source,
                               std::optional<cv::Point2d>* moved_px) {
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
  if (source) *source = on_table.source;
  if (moved_px) *moved_px = on_table.moved_camera_px;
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
  // The fields over the recogniser's own input; the rest on the camera image. With the scene on, its
  // tracker's recogniser is the one that runs.
  const Recognizer& in_use = scene_enabled_ ? scene_->recognizer() : recognizer_;
  if (fields && !memory_.empty())
    fields_pub_.publish(cv_bridge::CvImage(header, enc::BGR8,
                                           drawRecognizerState(toBgr(last_input_), in_use, estimate, memory_)).toImageMsg());
  if (table_view) {
    cv::Mat out = toBgr(last_input_).clone();
    if (!estimate.label.empty())
      drawEstimate(out, estimate, estimate.decided ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255));
    table_view_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
  if (backprojection) {
    // The input where the mask lets it through, a quarter of it elsewhere (all of it while undecided).
    cv::Mat out = bgr.clone();
    if (!in_use.mask().empty()) {
      const cv::Mat mask = table_input_->maskToCamera(in_use.mask());
      cv::Mat dim = bgr * 0.25;
      dim.copyTo(out, mask == 0);
    }
    backprojection_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
  if (overlay) {
    cv::Mat out = bgr.clone();
    if (!estimate.label.empty()) {
      Estimate shown = table_input_->toCamera(estimate);
      if (moved_px_) shown.position = *moved_px_;
      drawEstimate(out, shown, estimate.decided ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255));
    }
    overlay_pub_.publish(cv_bridge::CvImage(header, enc::BGR8, out).toImageMsg());
  }
}

}  // namespace neurodyn
