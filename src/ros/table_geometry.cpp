#include "neurodyn/ros/table_geometry.h"

#include <cmath>

namespace neurodyn {
namespace ros_edge {

std::optional<Eigen::Vector3d> intersectTable(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                              double height) {
  if (!origin.allFinite() || !direction.allFinite() || !std::isfinite(height)) return std::nullopt;
  const double dz = direction.z();
  if (std::abs(dz) < 1e-9 * std::max(1.0, direction.norm())) return std::nullopt;  // parallel
  const double t = (height - origin.z()) / dz;
  if (!(t > 0)) return std::nullopt;  // behind the camera
  return origin + t * direction;
}

namespace {

std::optional<Eigen::Vector3d> pixelOnTable(const image_geometry::PinholeCameraModel& camera,
                                            const Eigen::Isometry3d& workspace_T_camera, cv::Point2d px,
                                            double table_height, bool rectified) {
  const cv::Point2d uv = rectified ? px : camera.rectifyPoint(px);
  const cv::Point3d ray = camera.projectPixelTo3dRay(uv);
  const Eigen::Vector3d dir = workspace_T_camera.linear() * Eigen::Vector3d(ray.x, ray.y, ray.z);
  return intersectTable(workspace_T_camera.translation(), dir, table_height);
}

}  // namespace

std::optional<Eigen::Vector3d> pixelToTable(const image_geometry::PinholeCameraModel& camera,
                                            const Eigen::Isometry3d& workspace_T_camera, cv::Point2d px,
                                            double height, bool rectified) {
  if (!camera.initialized() || !std::isfinite(px.x) || !std::isfinite(px.y)) return std::nullopt;
  return pixelOnTable(camera, workspace_T_camera, px, height, rectified);
}

TablePose imageToTable(const image_geometry::PinholeCameraModel& camera, const Eigen::Isometry3d& workspace_T_camera,
                       cv::Point2d px, double angle_rad, double table_height, bool rectified, double probe_px) {
  TablePose pose;
  if (!camera.initialized()) {
    pose.error = "no camera_info received yet";
    return pose;
  }
  if (!std::isfinite(px.x) || !std::isfinite(px.y) || !std::isfinite(angle_rad)) {
    pose.error = "the image position or angle is not a number";
    return pose;
  }
  if (!workspace_T_camera.matrix().allFinite()) {
    pose.error = "the camera transform is not finite";
    return pose;
  }
  const auto at = pixelOnTable(camera, workspace_T_camera, px, table_height, rectified);
  if (!at) {
    pose.error = "the viewing ray does not meet the table in front of the camera";
    return pose;
  }
  // Counter-clockwise as displayed: image rows grow downwards.
  const cv::Point2d ahead(px.x + probe_px * std::cos(angle_rad), px.y - probe_px * std::sin(angle_rad));
  const auto tip = pixelOnTable(camera, workspace_T_camera, ahead, table_height, rectified);
  if (!tip || (*tip - *at).head<2>().norm() < 1e-12) {
    pose.error = "the object's direction does not map onto the table";
    return pose;
  }
  pose.valid = true;
  pose.position = *at;
  pose.yaw = std::atan2(tip->y() - at->y(), tip->x() - at->x());
  return pose;
}

std::optional<cv::Point2d> cameraPointToImage(const image_geometry::PinholeCameraModel& camera,
                                              const Eigen::Vector3d& p, bool rectified) {
  if (!camera.initialized() || !p.allFinite() || !(p.z() > 0)) return std::nullopt;
  const cv::Point2d uv_rect = camera.project3dToPixel(cv::Point3d(p.x(), p.y(), p.z()));
  const cv::Point2d uv = rectified ? uv_rect : camera.unrectifyPoint(uv_rect);
  const cv::Size size = camera.fullResolution();
  if (!(uv.x >= 0 && uv.y >= 0 && uv.x < size.width && uv.y < size.height)) return std::nullopt;
  return uv;
}

}  // namespace ros_edge
}  // namespace neurodyn
