// RecognizerRos: the scene inventory (~scene): the tracker stepped per frame, ~objects, its markers, a
// tf frame per object, ~find's choice among the objects, and the scene's dynamic_reconfigure group.
// The core's SceneTracker (neurodyn/core/scene.h) keeps the entries in the recogniser's input pixels
// (the camera image or its table view); they are carried to camera pixels and onto the table here.
#include "neurodyn/ros/recognizer_ros.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <image_geometry/pinhole_camera_model.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <visualization_msgs/MarkerArray.h>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/markers.h"
#include "neurodyn/ros/table_input.h"

#include "recognizer_ros_detail.h"

namespace neurodyn {

namespace {

constexpr const char* kSceneMarkerNamespace = "neurodyn_scene";

Estimate asEstimate(const SceneEntry& e) {
  Estimate est;
  est.label = e.label;
  est.view = e.view;
  est.position = e.position;
  est.angle_deg = e.angle_deg;
  est.scale = e.scale;
  est.confidence = e.confidence;
  est.decided = true;
  return est;
}

}  // namespace

Estimate RecognizerRos::stepScene(const FeatureMaps& maps, const ros::Time& stamp) {
  // The scene clock follows the image stamps: the frame interval, shared among its iterations (the
  // fields step by the core's dt, as without the scene). A first frame, a stamp that goes back or a
  // gap over a second counts as a frame at the core's rate.
  double interval = 0;
  if (!scene_last_stamp_.isZero() && stamp > scene_last_stamp_) interval = (stamp - scene_last_stamp_).toSec();
  scene_last_stamp_ = stamp;
  const int iterations = frameIterations();
  if (!(interval > 0) || interval > 1.0) interval = params_.dynamics.dt * iterations;
  const double clock_dt = interval / iterations;
  Estimate e;
  for (int i = 0; i < iterations; ++i) e = scene_->step(maps, memory_, params_.dynamics.dt, clock_dt).estimate;
  figures_.iterations += iterations;
  return e;
}

const SceneEntry* RecognizerRos::followedEntry() const {
  const cv::Point2d centre(last_input_.empty() ? 0.0 : (last_input_.cols - 1) / 2.0,
                           last_input_.empty() ? 0.0 : (last_input_.rows - 1) / 2.0);
  return scene_->pick(scene_follow_, centre);
}

void RecognizerRos::publishScene(const std_msgs::Header& header) {
  auto msg = boost::make_shared<SceneObjects>();
  msg->header = header;
  const bool markers_wanted = objects_markers_pub_.getNumSubscribers() > 0;
  visualization_msgs::MarkerArray markers;
  if (markers_wanted) {
    visualization_msgs::Marker clear;
    clear.header = header;
    clear.ns = kSceneMarkerNamespace;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
  }
  // Scene clock [s] to the image stamps: the last frame's stamp is the clock's now.
  auto stampOf = [&](double t) {
    const double back = std::max(0.0, scene_->clock() - t);
    return header.stamp.toSec() > back ? header.stamp - ros::Duration(back) : ros::Time(0);
  };
  image_geometry::PinholeCameraModel camera;
  const bool have_camera = camera_info_ && camera.fromCameraInfo(camera_info_) && camera.fx() > 0;
  const SceneEntry* followed = followedEntry();
  int marker_base = 0;
  std::map<int, ScenePose> depth_poses;
  for (const SceneEntry& e : scene_->entries()) {
    const Estimate e_in = asEstimate(e);
    const Estimate e_cam = table_input_->toCamera(e_in);
    SceneObject o;
    o.label = e.label;
    o.instance = e.instance;
    o.id = e.id;
    o.state = e.state == EntryState::kTracked ? SceneObject::TRACKED : SceneObject::LOST;
    o.confidence = e.confidence;
    o.x = e_cam.position.x;
    o.y = e_cam.position.y;
    o.angle = e.angle_deg * M_PI / 180.0;
    o.scale = e.scale;
    o.first_seen = stampOf(e.first_seen);
    o.last_confirmed = stampOf(e.last_confirmed);
    Eigen::Isometry3d w_M_c;
    std::string why = "no workspace_frame set";
    if (!workspace_frame_.empty()) {
      std_msgs::Header when = header;
      when.stamp = o.last_confirmed;
      // A still entry (its place and turn as when its pose came from depth) keeps that pose: the
      // object has not moved in the input, and the depth fit costs milliseconds an entry; so do the
      // frames whose depth image has not come (the foot would fall back on the learned height, a
      // centimetre or so off, and the frame jitter).
      const auto kept = scene_depth_poses_.find(e.id);
      const bool still = kept != scene_depth_poses_.end() && kept->second.position == e.position &&
                         kept->second.angle_deg == e.angle_deg;
      std::string source;
      o.pose_valid = !still && objectPose(when, e_in, o.pose, why, &w_M_c, &source);
      if (!still && !o.pose_valid)
        ROS_WARN_THROTTLE(10.0, "neurodyn recogniser: no pose for the scene's objects: %s", why.c_str());
      if (o.pose_valid && source == "depth") {
        depth_poses[e.id] = {e.position, e.angle_deg, o.pose, w_M_c};
      } else if (still) {
        o.pose = kept->second.pose;
        o.pose.header.stamp = when.stamp;
        w_M_c = kept->second.workspace_T_camera;
        o.pose_valid = true;
        depth_poses[e.id] = kept->second;
      }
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
      // The single object's markers (markers.h: arrow, label, outline), one set per entry in a
      // namespace of their own; green while tracked, red when LOST.
      const View* view = e.view >= 0 && e.view < static_cast<int>(memory_.size()) ? &memory_.views()[e.view] : nullptr;
      ros_edge::PlacementInput in;
      in.image_header = header;
      in.view = view;
      in.cell_px = params_.histograms.grid_step * params_.features.downsample;
      in.camera = have_camera ? &camera : nullptr;
      Eigen::Isometry3d w_M_o;
      if (o.pose_valid) {
        tf2::fromMsg(o.pose.pose, w_M_o);
        in.workspace_T_object = &w_M_o;
        in.workspace_T_camera = &w_M_c;
      }
      in.workspace_frame = workspace_frame_;
      in.table_z = table_z_;
      ros_edge::ObjectPlacement where = ros_edge::placeObject(e_cam, in);
      where.header.stamp = ros::Time(0);  // the latest transform: the marker stays while the object does
      const RecognitionState state = tracked ? RecognitionState::kRecognized : RecognitionState::kLost;
      visualization_msgs::MarkerArray one = ros_edge::objectMarkers(
          state, e.label + " #" + std::to_string(e.instance), e.confidence, where, ros_edge::labelHeight(view));
      for (visualization_msgs::Marker& m : one.markers) {
        if (m.action != visualization_msgs::Marker::ADD) continue;
        m.ns = kSceneMarkerNamespace;
        m.id += marker_base;
        markers.markers.push_back(m);
      }
      marker_base += 3;
    }
    msg->objects.push_back(std::move(o));
  }
  scene_depth_poses_ = std::move(depth_poses);  // the entries of this frame only
  objects_pub_.publish(msg);
  if (markers_wanted) objects_markers_pub_.publish(markers);
}

void RecognizerRos::reconfigureScene(const RecognizerConfig& config, Params& p) {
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
  if (toYaml(only_scene) == toYaml(params_)) return;
  try {
    scene_->setParams(p.scene);
    params_.scene = p.scene;
  } catch (const std::exception& e) {
    ROS_ERROR("neurodyn recogniser: scene reconfiguration refused, the previous values stay: %s", e.what());
    p.scene = params_.scene;
  }
}

std::string RecognizerRos::findInScene(const std::string& label) {
  // The scene keeps every object; find picks which one object_pose follows.
  const auto labels = memory_.labels();
  if (!label.empty() && std::find(labels.begin(), labels.end(), label) == labels.end())
    throw Error("no object '" + label + "' in the memory (" + std::to_string(memory_.size()) + " views)");
  scene_follow_ = label;
  const SceneEntry* e = followedEntry();
  return (label.empty() ? std::string("following the most confident object of the scene")
                        : "following '" + label + "' in the scene") +
         (e ? "; now " + e->label + " #" + std::to_string(e->instance) : "; not in the scene yet");
}

}  // namespace neurodyn
