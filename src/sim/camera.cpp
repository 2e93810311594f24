#include "neurodyn/sim/camera.h"

#include <cmath>
#include <string>

#include "neurodyn/core/error.h"

namespace neurodyn::sim {

void validate(const CameraIntrinsics& k) {
  auto bad = [](const std::string& what) { throw Error("camera intrinsics: " + what); };
  if (!(k.fx > 0) || !std::isfinite(k.fx)) bad("fx must be positive");
  if (!(k.fy > 0) || !std::isfinite(k.fy)) bad("fy must be positive");
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy)) bad("cx, cy must be finite");
  if (k.width < 1 || k.height < 1 || k.width > 8192 || k.height > 8192)
    bad("width and height must be in 1..8192");
  if (!(k.near_m > 0) || !(k.far_m > k.near_m)) bad("need 0 < near_m < far_m");
}

cv::Point2d project(const CameraIntrinsics& k, const Eigen::Vector3d& p) {
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

std::array<float, 16> glProjection(const CameraIntrinsics& k) {
  // A GL eye point (x, -y, -z) is the optical point (x, y, z) (x right, y down, z forward); w_clip = z:
  //   x_ndc = 2 (u + 0.5) / W - 1        with u = fx x / z + cx
  //   y_ndc = 1 - 2 (v + 0.5) / H        with v = fy y / z + cy   (GL's window y points up)
  //   z_ndc = the usual perspective depth between near and far.
  // Pixel u covers window x in [u, u + 1] and GL samples it at u + 0.5: image_geometry's centre.
  const double W = k.width, H = k.height, n = k.near_m, f = k.far_m;
  double m[4][4] = {};  // m[row][col]
  m[0][0] = 2.0 * k.fx / W;
  m[0][2] = 1.0 - 2.0 * (k.cx + 0.5) / W;
  m[1][1] = 2.0 * k.fy / H;
  m[1][2] = 2.0 * (k.cy + 0.5) / H - 1.0;
  m[2][2] = -(f + n) / (f - n);
  m[2][3] = -2.0 * f * n / (f - n);
  m[3][2] = -1.0;
  std::array<float, 16> out{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(m[r][c]);
  return out;
}

Eigen::Isometry3d opticalToGlEye() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return t;
}

double depthFromBuffer(const CameraIntrinsics& k, float d) {
  const double n = k.near_m, f = k.far_m;
  const double z_ndc = 2.0 * d - 1.0;
  return 2.0 * f * n / ((f + n) - z_ndc * (f - n));
}

}  // namespace neurodyn::sim
