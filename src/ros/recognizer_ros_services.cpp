// RecognizerRos: the services (learn, forget, list, save, load, reset, find) and the clicked point.
#include "neurodyn/ros/recognizer_ros.h"

#include <cmath>
#include <cstdio>
#include <map>

#include <image_geometry/pinhole_camera_model.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/memory_folder.h"
#include "neurodyn/ros/table_geometry.h"
#include "neurodyn/ros/table_input.h"

#include "recognizer_ros_detail.h"

namespace neurodyn {

using recognizer_ros_detail::kThrottle;

namespace {

// A service's answer: body() runs under the node's lock and fills res (success and message); a
// neurodyn::Error, an OpenCV or any other exception it throws becomes res.message ("NAME: what"),
// with success false. The outcome is logged; the call itself always succeeds (the answer says how).
template <class Response, class Body>
bool answer(const char* name, std::mutex& mutex, Response& res, Body body) {
  res.success = false;
  try {
    std::lock_guard<std::mutex> lock(mutex);
    body();
  } catch (const cv::Exception& e) {
    res.success = false;
    res.message = std::string(name) + " (OpenCV): " + e.what();
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string(name) + ": " + e.what();
  }
  if (!res.success) ROS_ERROR_THROTTLE(kThrottle, "neurodyn recogniser: %s", res.message.c_str());
  else ROS_INFO("neurodyn recogniser: %s", res.message.c_str());
  return true;
}

}  // namespace


std::string RecognizerRos::learnAt(const std::string& label, cv::Point2d centre) {
  if (last_input_.empty()) throw Error("no usable image yet (the table view needs camera_info and tf)");
  const std::optional<cv::Point2d> at = table_input_->toInput(centre);
  if (!at) throw Error("the point does not lie on the table inside the table view");
  std::string how;
  const double height = table_input_->learnedHeight(*at, label, &how);
  memory_.learn(table_input_->features(last_input_, params_.features), label, *at, 0.0, 1, std::isfinite(height) ? height : std::nan(""));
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
  return answer("learn", mutex_, res, [&] {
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
  });
}

bool RecognizerRos::forget(Forget::Request& req, Forget::Response& res) {
  return answer("forget", mutex_, res, [&] {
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
  });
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
  return answer("save", mutex_, res, [&] {
    const std::string path = resolveInFolder(memory_dir_, req.name);
    memory_.save(path);
    res.success = true;
    res.message = "saved " + std::to_string(memory_.size()) + " views to " + path;
  });
}

bool RecognizerRos::load(SaveLoad::Request& req, SaveLoad::Response& res) {
  return answer("load", mutex_, res, [&] {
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
  });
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
  if (!scene_follow_.empty()) {  // the scene follows any object again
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
  return answer("find", mutex_, res, [&] {
    if (!req.label.empty() && memory_.empty()) {
      res.message = "find: the memory is empty; learn '" + req.label + "' first";
    } else if (scene_enabled_) {
      res.message = findInScene(req.label);  // throws for an unknown label, changing nothing
      res.success = true;
    } else {
      recognizer_.setTarget(req.label, memory_);  // throws for an unknown label, changing nothing
      tracker_.reset();
      last_estimate_ = Estimate();
      res.success = true;
      res.message = req.label.empty() ? "looking for any learned object" : "looking for '" + req.label + "'";
    }
  });
}

}  // namespace neurodyn
