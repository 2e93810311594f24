#include "neurodyn/ros/table_input.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>
#include <tf2_eigen/tf2_eigen.h>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/table_geometry.h"

namespace neurodyn {
namespace ros_edge {

namespace {
constexpr double kThrottle = 2.0;     // [s] between repeats of one message
constexpr std::size_t kDepthQueue = 10;
}  // namespace

TableInput::TableInput(ros::NodeHandle nh, ros::NodeHandle pnh, tf2_ros::Buffer& tf,
                       const std::string& workspace_frame, double table_z)
    : tf_(tf), workspace_frame_(workspace_frame), table_z_(table_z) {
  const std::string view = pnh.param<std::string>("view", "camera");
  if (view != "camera" && view != "table")
    throw Error("view must be camera or table, got '" + view + "'");
  table_view_ = view == "table";
  params_.metres_per_pixel = pnh.param("table_view/metres_per_pixel", params_.metres_per_pixel);
  params_.width_m = pnh.param("table_view/width", params_.width_m);
  params_.height_m = pnh.param("table_view/height", params_.height_m);
  up_frame_ = pnh.param<std::string>("table_view/up_frame", "base_link");
  recentre_ = std::max(0.0, pnh.param("table_view/recentre", recentre_));
  validate(params_);
  if (table_view_ && workspace_frame_.empty())
    throw Error("view table needs workspace_frame (the frame of the table plane)");
  depth_for_pose_ = pnh.param("depth_for_pose", true);
  depth_max_offset_ = pnh.param("depth_max_offset", depth_max_offset_);
  FootprintPlaceParams& fit = depth_pose_.footprint;
  fit.other_turns_deg = pnh.param("depth_pose/other_turns", fit.other_turns_deg);
  fit.coarse_keep = pnh.param("depth_pose/coarse_keep", fit.coarse_keep);
  fit.far_reach_m = pnh.param("depth_pose/far_reach", fit.far_reach_m);
  fit.far_cost = pnh.param("depth_pose/far_cost", fit.far_cost);
  validate(fit);
  depth_wait_ = std::max(0.0, pnh.param("depth_wait", depth_wait_));
  tf_wait_ = std::max(0.0, pnh.param("tf_wait", tf_wait_));
  if (pnh.param("depth", false)) {
    // Its own queue and thread: the colour frame's callback waits for the depth of its stamp, which
    // the nodelet's single-threaded queue would only deliver after that callback.
    ros::NodeHandle dnh(nh);
    dnh.setCallbackQueue(&depth_queue_);
    image_transport::ImageTransport it(dnh);
    depth_sub_ = it.subscribe("depth/image_raw", 2, &TableInput::depthCallback, this);
    depth_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &depth_queue_);
    depth_spinner_->start();
  }
  if (table_view_)
    ROS_INFO("neurodyn recogniser: table view, %.1f mm a pixel, %.2f x %.2f m (%d x %d px), up along %s",
             1e3 * params_.metres_per_pixel, params_.width_m, params_.height_m,
             int(std::lround(params_.width_m / params_.metres_per_pixel)),
             int(std::lround(params_.height_m / params_.metres_per_pixel)),
             up_frame_.empty() ? "the camera's heading" : (up_frame_ + "'s x axis").c_str());
}

TableInput::~TableInput() {
  depth_sub_.shutdown();
  if (depth_spinner_) depth_spinner_->stop();
}

void TableInput::depthCallback(const sensor_msgs::ImageConstPtr& msg) {
  namespace enc = sensor_msgs::image_encodings;
  if (msg->encoding != enc::TYPE_32FC1 && msg->encoding != enc::TYPE_16UC1 && msg->encoding != enc::MONO16) {
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: depth image dropped: encoding %s (32FC1 in m or 16UC1 in mm)",
                       msg->encoding.c_str());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(depth_mutex_);
    depth_msgs_.push_back(msg);
    while (depth_msgs_.size() > kDepthQueue) depth_msgs_.pop_front();
  }
  depth_cv_.notify_all();
}

std::string TableInput::prepare(const std_msgs::Header& header, const sensor_msgs::CameraInfoConstPtr& info,
                                cv::Size image_size) {
  view_.reset();
  workspace_T_camera_.reset();
  depth_.release();
  depth_msg_.reset();
  have_camera_ = false;
  image_size_ = image_size;
  std::string why;
  if (!info) {
    why = "no camera_info yet";
  } else if ((camera_.fromCameraInfo(info), !camera_.initialized()) || !(camera_.fx() > 0)) {  // true: changed
    why = "camera_info has no usable projection";
  } else {
    have_camera_ = true;
    const auto& P = info->P;
    K_ = P[0] > 0 ? cv::Matx33d(P[0], P[1], P[2], P[4], P[5], P[6], P[8], P[9], P[10])
                  : cv::Matx33d(info->K[0], info->K[1], info->K[2], info->K[3], info->K[4], info->K[5], info->K[6],
                                info->K[7], info->K[8]);
    bool distorted = false;
    for (double d : info->D) distorted = distorted || d != 0.0;
    if (table_view_ && distorted && !warned_distortion_) {
      warned_distortion_ = true;
      ROS_WARN("neurodyn recogniser: the table view takes the image as undistorted (camera_info's P); feed it "
               "the rectified image (image_rect_color) of a camera with distortion");
    }
    if (int(info->width) != image_size.width || int(info->height) != image_size.height)
      why = "camera_info is " + std::to_string(info->width) + " x " + std::to_string(info->height) +
            ", the image " + std::to_string(image_size.width) + " x " + std::to_string(image_size.height);
  }
  if (why.empty() && !workspace_frame_.empty()) {
    const std::string camera_frame = header.frame_id.empty() ? info->header.frame_id : header.frame_id;
    try {
      geometry_msgs::TransformStamped t;
      try {
        // The camera's pose at the frame's own stamp: while the head turns, the latest pose is another
        // frame's, and the object's place would move with the head.
        t = tf_.lookupTransform(workspace_frame_, camera_frame, header.stamp, ros::Duration(tf_wait_));
      } catch (const tf2::TransformException& e) {
        ROS_WARN_THROTTLE(10.0, "neurodyn recogniser: no camera pose at the image's stamp within %.3f s (%s); "
                                "taking the latest", tf_wait_, e.what());
        t = tf_.lookupTransform(workspace_frame_, camera_frame, ros::Time(0));  // the latest
      }
      workspace_T_camera_ = tf2::transformToEigen(t);
      const Eigen::Isometry3d table_T_camera = Eigen::Translation3d(0, 0, -table_z_) * *workspace_T_camera_;
      // The camera's heading: its optical axis and its picture's up on the table (the second for a
      // camera looking straight down).
      Eigen::Vector2d up = table_T_camera.linear().col(2).head<2>() - table_T_camera.linear().col(1).head<2>();
      if (!up_frame_.empty()) {
        try {
          const Eigen::Isometry3d w_T_up = tf2::transformToEigen(tf_.lookupTransform(workspace_frame_, up_frame_, ros::Time(0)));
          up = w_T_up.linear().col(0).head<2>();
        } catch (const tf2::TransformException& e) {
          ROS_WARN_THROTTLE(10.0, "neurodyn recogniser: table view: no %s (%s); up is the camera's heading",
                            up_frame_.c_str(), e.what());
        }
      }
      if (!table_view_ && !(table_T_camera.linear()(2, 2) < -1e-6))
        // The camera view needs the geometry only: any centre does when the optical axis misses the table.
        view_ = TableView::make(K_, table_T_camera, up, params_, table_T_camera.translation().head<2>());
      else
        view_ = TableView::make(K_, table_T_camera, up, params_);
      // While the head turns a little the view stays put on the table, so that the object stays put
      // in it; it is centred again on the gaze point when that has gone far from its centre.
      const double reach = recentre_ * 0.5 * std::min(params_.width_m, params_.height_m);
      bool keep = table_view_ && centre_ && (view_->gaze() - *centre_).norm() <= reach;
      if (table_view_ && centre_ && !keep && followed_) {
        // The followed object keeps the view where it is while it lies in the view's middle.
        const TableView kept = TableView::make(K_, table_T_camera, up, params_, *centre_);
        const cv::Point2d p = kept.fromTable(*followed_);
        const double mx = 0.125 * kept.size().width, my = 0.125 * kept.size().height;
        keep = p.x >= mx && p.y >= my && p.x <= kept.size().width - 1 - mx && p.y <= kept.size().height - 1 - my;
      }
      if (keep)
        view_ = TableView::make(K_, table_T_camera, up, params_, *centre_);
      else
        centre_ = view_->gaze();
    } catch (const tf2::TransformException& e) {
      why = e.what();
    } catch (const Error& e) {
      why = e.what();
    }
  } else if (why.empty()) {
    why = "no workspace_frame";
  }
  stamp_ = header.stamp;
  findDepth(depth_wait_);
  if (!table_view_) return "";
  return view_ ? "" : "table view: " + why;
}

void TableInput::findDepth(double wait_s) {
  if (!depth_sub_ || !depth_.empty()) return;
  sensor_msgs::ImageConstPtr best;
  {
    std::unique_lock<std::mutex> lock(depth_mutex_);
    // A registered camera publishes colour and depth with one stamp; the depth may come a moment later.
    const auto same_stamp = [&] {
      for (const auto& m : depth_msgs_)
        if (std::abs((m->header.stamp - stamp_).toSec()) < 1e-4) return true;
      return false;
    };
    if (wait_s > 0) depth_cv_.wait_for(lock, std::chrono::duration<double>(wait_s), same_stamp);
    double best_dt = depth_max_offset_;
    for (const auto& m : depth_msgs_) {
      const double dt = std::abs((m->header.stamp - stamp_).toSec());
      if (dt <= best_dt) best_dt = dt, best = m;
    }
  }
  if (!best) return;
  try {
    const cv::Mat d = cv_bridge::toCvShare(best)->image;
    if (d.size() != image_size_) {
      ROS_WARN_THROTTLE(kThrottle, "neurodyn recogniser: depth image %d x %d is not registered to the %d x %d "
                        "colour image; not used", d.cols, d.rows, image_size_.width, image_size_.height);
    } else {
      depth_ = depthMetres(d);  // a 32FC1 image's header over the message's buffer: the message is kept
      depth_msg_ = best;
    }
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: depth image dropped: %s", e.what());
  }
}

void TableInput::follow(const std::optional<cv::Point2d>& input_px) {
  followed_.reset();
  if (!table_view_ || !view_ || !input_px || !std::isfinite(input_px->x) || !std::isfinite(input_px->y)) return;
  followed_ = view_->toTable(*input_px);
}

cv::Mat TableInput::input(const cv::Mat& camera_image) {
  if (!table_view_) return camera_image;
  if (!view_) throw Error("table view: no geometry for this frame");
  warper_.warp(*view_, camera_image, view_image_);
  return view_image_;
}

FeatureMaps TableInput::features(const cv::Mat& input, const FeatureParams& params) {
  FeatureMaps maps = computeFeatures(input, params);
  if (!table_view_ || warper_.seen().size() != maps.input_size) return maps;
  if (seen_maps_made_ != warper_.mapsMade() || seen_maps_.size() != maps.size()) {
    seen_maps_ = seenMapMask(warper_.seen(), maps, params);
    seen_maps_made_ = warper_.mapsMade();
  }
  return maskedMaps(maps, seen_maps_);
}

cv::Point2d TableInput::toCamera(cv::Point2d p) const {
  return table_view_ && view_ ? view_->toCamera(p) : p;
}

std::optional<cv::Point2d> TableInput::toInput(cv::Point2d camera_px) const {
  if (!table_view_) return camera_px;
  if (!view_) return std::nullopt;
  const auto p = view_->toView(camera_px);
  if (!p || p->x < 0 || p->y < 0 || p->x > view_->size().width - 1 || p->y > view_->size().height - 1)
    return std::nullopt;
  return p;
}

Estimate TableInput::toCamera(const Estimate& e) const {
  if (!table_view_ || !view_) return e;
  Estimate c = e;
  const double a = e.angle_deg * M_PI / 180.0;
  const cv::Point2d p = view_->toCamera(e.position);
  const cv::Point2d q = view_->toCamera(e.position + 10.0 * cv::Point2d(std::cos(a), -std::sin(a)));
  c.position = p;
  c.angle_deg = std::atan2(-(q.y - p.y), q.x - p.x) * 180.0 / M_PI;
  return c;
}

cv::Mat1b TableInput::maskToCamera(const cv::Mat1b& mask) const {
  if (mask.empty()) return cv::Mat1b();
  cv::Mat out;
  if (!table_view_ || !view_) {
    cv::resize(mask, out, image_size_, 0, 0, cv::INTER_NEAREST);
    return out;
  }
  cv::Mat full;
  cv::resize(mask, full, view_->size(), 0, 0, cv::INTER_NEAREST);
  cv::warpPerspective(full, out, cv::Mat(view_->cameraToView()), image_size_, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

double TableInput::learnedHeight(cv::Point2d input_px, const std::string& label, std::string* how, int symmetry) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  findDepth(0.0);  // the frame's depth may have come since it was processed
  if (!view_ || depth_.empty()) {
    if (how && depth_sub_) *how = "no depth image of this frame: height unknown";
    return nan;
  }
  const cv::Point2d cam = toCamera(input_px);
  const std::optional<cv::Point2d> at = table_view_ ? std::optional<cv::Point2d>(input_px) : view_->toView(camera_.rectifyPoint(cam));
  // The learned view's yaw (its angle 0) as pose() puts it on the table.
  double learned_yaw = std::nan("");
  if (table_view_) {
    learned_yaw = view_->yaw(0.0);
  } else if (workspace_T_camera_) {
    const TablePose tp = imageToTable(camera_, *workspace_T_camera_, cam, 0.0, table_z_);
    if (tp.valid) learned_yaw = tp.yaw;
  }
  const LearnedFootprint learned =
      learnFootprint(depth_, K_, view_->tableTCamera(), cam, learned_yaw, symmetry, !table_view_);
  if (!learned.valid) {
    if (how) *how = "no object in the depth image there";
    return nan;
  }
  if (!at) return nan;
  const double h = view_->heightOver(*at, learned.foot);
  learned_[label] = learned;
  if (how) {
    char text[128];
    std::snprintf(text, sizeof text, "height %.0f mm above the table (depth: top %.0f mm, %d px)", 1e3 * h,
                  1e3 * learned.top_m, learned.points);
    *how = text;
  }
  return h;
}

TableInput::Pose TableInput::pose(const Estimate& e, double height_m, double template_px, int symmetry) {
  Pose out;
  if (!have_camera_) {
    out.error = "no camera_info yet";
    return out;
  }
  if (!view_ || !workspace_T_camera_) {
    out.error = "no camera pose over the table (tf " + workspace_frame_ + " -> camera)";
    return out;
  }
  if (!std::isfinite(e.position.x) || !std::isfinite(e.position.y) || !std::isfinite(e.angle_deg)) {
    out.error = "the image position or angle is not a number";
    return out;
  }
  std::optional<cv::Point2d> at;
  if (table_view_) {
    at = e.position;
    out.yaw = view_->yaw(e.angle_deg);
  } else {
    at = view_->toView(camera_.rectifyPoint(e.position));
    const TablePose tp = imageToTable(camera_, *workspace_T_camera_, e.position, e.angle_deg * M_PI / 180.0, table_z_);
    if (!tp.valid) {
      out.error = tp.error;
      return out;
    }
    out.yaw = tp.yaw;
  }
  if (!at) {
    out.error = "the viewing ray does not meet the table in front of the camera";
    return out;
  }
  Eigen::Vector2d foot;
  bool have = false;
  const auto l = learned_.find(e.label);
  const LearnedFootprint* learned = l != learned_.end() ? &l->second : nullptr;
  findDepth(0.0);
  if (depth_for_pose_ && !depth_.empty()) {
    // Near the estimate without depth, within the learned footprint's reach, else half the template's
    // side on the table (metres per input pixel: the view's, or the camera's at the distance of that
    // table point).
    const Eigen::Vector2d near = view_->footAt(*at, height_m);
    const double mpp = table_view_ ? view_->metresPerPixel()
                                   : (view_->tableTCamera().inverse() * Eigen::Vector3d(near.x(), near.y(), 0)).z() / K_(0, 0);
    const double within = template_px > 0 && mpp > 0 ? 0.5 * template_px * mpp : std::numeric_limits<double>::infinity();
    const DepthPose dp = depthPose(depth_, K_, view_->tableTCamera(), toCamera(e.position), near, within, out.yaw,
                                   symmetry, learned, depth_pose_);
    if (dp.turn_from_depth) {
      out.yaw = dp.yaw_rad;
      out.turn_from_depth = true;
    }
    if (dp.valid) {
      foot = dp.foot;
      have = true;
      out.source = "depth";
      if (dp.moved_far) out.moved_camera_px = dp.camera_px;
    }
  }
  if (!have && learned) {
    // Without depth: from the learned solid's silhouette (while the node runs), else the ray at the
    // learned height. From the last frame's foot of that object: a few millimetres off, found in a
    // step or two.
    const std::optional<double> turn =
        symmetry == 0 ? std::nullopt : std::optional<double>(out.yaw - learned->yaw_rad);
    const auto last = silhouette_feet_.find(e.label);
    const Eigen::Vector2d f =
        footFromSilhouette(*learned, K_, view_->tableTCamera(), view_->toTable(*at), turn,
                           last != silhouette_feet_.end() ? std::optional<Eigen::Vector2d>(last->second) : std::nullopt);
    if (f.allFinite()) {
      foot = f;
      have = true;
      out.source = "height";
      silhouette_feet_[e.label] = f;
    }
  }
  if (!have && std::isfinite(height_m)) {
    foot = view_->footAt(*at, height_m);
    have = true;
    out.source = "height";
  }
  if (!have) {
    foot = view_->toTable(*at);
    out.source = "table";
  }
  out.position = Eigen::Vector3d(foot.x(), foot.y(), table_z_);
  out.valid = true;
  return out;
}

}  // namespace ros_edge
}  // namespace neurodyn
