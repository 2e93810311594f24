// The camera the ROS edge's unit tests look through (test_markers, test_table_geometry). Apart from
// test_util.h, which the ROS-free core tests include: this one needs sensor_msgs and image_geometry.
#pragma once
#include <string>

#include <Eigen/Geometry>
#include <image_geometry/pinhole_camera_model.h>
#include <sensor_msgs/CameraInfo.h>

namespace neurodyn_test {

/// 640 x 480, f = 500 px, principal point in the middle, radial distortion k1, in frame `frame_id`.
inline image_geometry::PinholeCameraModel pinholeCamera(double k1 = 0.0, const std::string& frame_id = "") {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = frame_id;
  info.width = 640;
  info.height = 480;
  info.distortion_model = "plumb_bob";
  info.D = {k1, 0.0, 0.0, 0.0, 0.0};
  info.K = {500, 0, 320, 0, 500, 240, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0};
  image_geometry::PinholeCameraModel m;
  m.fromCameraInfo(info);
  return m;
}

/// The optical frame (z forward, x right, y down) `height` m above the table at (0.3, 0.1), looking
/// straight down, image right along the workspace's x (image up: +y).
inline Eigen::Isometry3d lookingDown(double height = 1.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  t.translation() = Eigen::Vector3d(0.3, 0.1, height);
  return t;
}

}  // namespace neurodyn_test
