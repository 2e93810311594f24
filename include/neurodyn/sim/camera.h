// neurodyn sim: the pinhole camera of the synthetic camera, as sensor_msgs/CameraInfo describes it.
//
// Conventions are image_geometry's (PinholeCameraModel::project3dToPixel): a point (x, y, z) in the
// optical frame (z forward, x right, y down) lands at u = fx * x / z + cx, v = fy * y / z + cy, where
// (0, 0) is the centre of the top-left pixel. The OpenGL projection built here reproduces exactly
// that: pixel column u covers GL window x in [u, u + 1] and is sampled at its centre u + 0.5.
#pragma once
#include <array>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace neurodyn::sim {

/// A distortion-free pinhole camera (CameraInfo's K and size; D is zero, R is identity, P = [K 0]).
struct CameraIntrinsics {
  double fx = 525.0;  ///< focal length [px]
  double fy = 525.0;  ///< [px]
  double cx = 319.5;  ///< principal point [px], pixel-centre convention of image_geometry
  double cy = 239.5;  ///< [px]
  int width = 640;    ///< [px]
  int height = 480;   ///< [px]
  double near_m = 0.05;  ///< near clipping distance [m]
  double far_m = 20.0;   ///< far clipping distance [m]
};

/// Throws neurodyn::Error naming the first bad field.
void validate(const CameraIntrinsics& k);

/// Pixel of a point in the optical frame (image_geometry's project3dToPixel).
cv::Point2d project(const CameraIntrinsics& k, const Eigen::Vector3d& p_optical);

/// Column-major OpenGL projection matrix in GL's eye frame (x right, y up, z backward), which is the
/// optical frame turned by 180 degrees about x: the modelview is opticalToGlEye() * optical_T_world.
std::array<float, 16> glProjection(const CameraIntrinsics& k);

/// The 180-degree turn about x from the optical frame to GL's eye frame.
Eigen::Isometry3d opticalToGlEye();

/// Metric depth along the optical axis from a GL depth-buffer value in [0, 1].
double depthFromBuffer(const CameraIntrinsics& k, float d);

}  // namespace neurodyn::sim
