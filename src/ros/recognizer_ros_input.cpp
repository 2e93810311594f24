// RecognizerRos: the image input and stepping (camera_info, images, the recogniser's step per frame, the
// image timeout, the counters).
#include "neurodyn/ros/recognizer_ros.h"

#include <chrono>
#include <optional>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/image_input.h"
#include "neurodyn/ros/table_input.h"

#include "recognizer_ros_detail.h"

namespace neurodyn {

using recognizer_ros_detail::kThrottle;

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
    const FeatureMaps maps = table_input_->features(last_input_, params_.features);
    const Clock::time_point t1 = Clock::now();
    if (scene_enabled_) {
      estimate = stepScene(maps, msg->header.stamp);  // counts its own iterations
    } else {
      for (int i = 0; i < iterations_per_frame_; ++i) estimate = recognizer_.step(maps, memory_, params_.dynamics.dt);
      figures_.iterations += iterations_per_frame_;
    }
    figures_.iteration_ms += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
  }
  ++figures_.frames;
  figures_.frame_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  last_estimate_ = estimate;
  const RecognitionState state = tracker_.update(estimate);
  // The table view stays put on the table around the object being followed (with the scene: the
  // one ~find follows, so that the entries' places stay where they are in the view).
  if (scene_enabled_) {
    const SceneEntry* followed = followedEntry();
    table_input_->follow(followed ? std::optional<cv::Point2d>(followed->position) : std::nullopt);
  } else {
    const bool following = state == RecognitionState::kRecognized || state == RecognitionState::kDeciding;
    table_input_->follow(following ? std::optional<cv::Point2d>(estimate.position) : std::nullopt);
  }
  publish(msg->header, state, estimate);
  if (scene_enabled_) {
    if (memory_.empty()) scene_->reset();  // nothing learned: an empty scene
    publishScene(msg->header);
  }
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

void RecognizerRos::countDropped() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++figures_.dropped;
}

}  // namespace neurodyn
