// neurodyn ROS edge: between image pixels and the table plane, through the camera model and the
// camera's pose in the workspace frame (from tf2). The table is the plane z = height of the workspace
// frame, its normal the frame's z axis.
//
// Pixels are those of the image the recogniser sees: raw (distorted) unless `rectified` is set, so the
// point is rectified with the camera model's distortion before its ray is cast, and unrectified after
// projection.
#pragma once
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <image_geometry/pinhole_camera_model.h>
#include <opencv2/core.hpp>

namespace neurodyn {
namespace ros_edge {

/// Where a viewing ray meets the plane z = height: the point, or nothing when the ray runs parallel
/// to the plane or meets it behind its origin.
std::optional<Eigen::Vector3d> intersectTable(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                              double height);

/// The table point seen at pixel `px` (the viewing ray on the plane z = height of the workspace frame),
/// or nothing when the ray does not meet it in front of the camera.
std::optional<Eigen::Vector3d> pixelToTable(const image_geometry::PinholeCameraModel& camera,
                                            const Eigen::Isometry3d& workspace_T_camera, cv::Point2d px,
                                            double height, bool rectified = false);

struct TablePose {
  bool valid = false;
  std::string error;             ///< why not, when !valid
  Eigen::Vector3d position;      ///< on the table, workspace frame [m]
  double yaw = 0;                ///< about the table's normal [rad], the image angle carried onto the table
};

/// The table point seen at pixel `px`, and the yaw of an image direction `angle_rad` (counter-clockwise
/// as displayed) at that point: the direction is followed `probe_px` pixels in the image and both ends
/// are carried onto the table, so perspective is accounted for. `workspace_T_camera` maps the camera's
/// optical frame into the workspace frame.
TablePose imageToTable(const image_geometry::PinholeCameraModel& camera, const Eigen::Isometry3d& workspace_T_camera,
                       cv::Point2d px, double angle_rad, double table_height, bool rectified = false,
                       double probe_px = 10.0);

/// The pixel at which a point given in the camera's optical frame appears, or nothing when it is
/// behind the camera or outside the image.
std::optional<cv::Point2d> cameraPointToImage(const image_geometry::PinholeCameraModel& camera,
                                              const Eigen::Vector3d& point_camera, bool rectified = false);

}  // namespace ros_edge
}  // namespace neurodyn
