// neurodyn sim: what the renderer draws — the table, the light, and objects in their poses.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "neurodyn/sim/catalogue.h"

namespace neurodyn::sim {

/// The table: its top is the plane z = 0 of the `workspace` frame, centred on the origin.
struct TableParams {
  double length_x = 1.2;              ///< extent along workspace x, away from the robot [m]
  double width_y = 1.6;               ///< extent along workspace y [m]
  double thickness = 0.04;            ///< [m]
  double floor_z = -0.75;             ///< the floor under it [m]
  cv::Vec3b colour{205, 180, 140};    ///< wood-like base colour, RGB
  double texture_period = 0.4;        ///< the procedural grain repeats every this many metres
};

struct LightParams {
  Eigen::Vector3d direction{-0.3, 0.25, 1.0};  ///< towards the (directional) light, workspace frame
  double ambient = 0.38;                        ///< [0..1]
  double diffuse = 0.62;                        ///< [0..1]
  cv::Vec3b background{95, 100, 110};           ///< where no surface is, RGB
};

/// One object in the scene. `workspace_T_object` is its pose frame: origin on the table under the
/// object (or wherever a hand hovers), z up, x its long axis (see Rest); this is the ground truth.
struct Placement {
  std::string name;      ///< instance name, unique in the scene (tf frame gt/<name>)
  ObjectSpec spec;
  Eigen::Isometry3d workspace_T_object = Eigen::Isometry3d::Identity();
};

struct Scene {
  TableParams table;
  LightParams light;
  std::vector<Placement> objects;
};

/// A pose frame on the table at (x, y) [m] turned by yaw [rad] about the table normal, raised by z.
Eigen::Isometry3d tablePose(double x, double y, double yaw, double z = 0.0);

}  // namespace neurodyn::sim
