// neurodyn sim: scenarios (config/scenarios/<name>.yaml) — which objects stand where, how they move.
//
//   head: {pan: 0.0, tilt: 1.2}              # initial head joints [rad], or
//   head: {look_at: [0.0, 0.0, 0.0]}         # turn the head to look at a workspace point [m]
//   robot: {x: -0.45, y: 0.0, z: 0.0, yaw_deg: 0, pitch_deg: 0, roll_deg: 0}
//                                            # where the robot's base_link truly stands in the
//                                            # workspace [m, deg]; every key optional, default as
//                                            # written. The simulation renders from it and publishes
//                                            # it as gt/base_link; tf's workspace -> base_link is the
//                                            # calibration's (launch/calibration.launch), never this.
//   objects:
//     - object: cola_can                     # catalogue name ("hand": the distractor)
//       name: can                            # instance name, tf frame gt/<name> (default: object)
//       x: 0.05                              # [m] in workspace; table top is z = 0
//       y: -0.10
//       z: 0.0                               # [m] above the table (a hand hovers)
//       yaw_deg: 30                          # about the table normal, counter-clockwise from above
//       next_to: {name: mug, direction_deg: 90, gap: 0.0}   # instead of x, y: touching `mug`
//       path:                                # optional: moves from (x, y, z) through the points
//         speed: 0.05                        # [m/s]
//         start_s: 2.0                       # [s] scenario time of departure
//         loop: false                        # back to the start and around again
//         points: [[0.1, 0.0], {x: 0.2, y: 0.1, z: 0.0, wait_s: 1.5}]
//
// Pushing is scripted: the pushed object's own path starts when the hand reaches it and moves at the
// hand's speed. Time is scenario time in seconds from the start, passed in by the caller.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "neurodyn/sim/catalogue.h"
#include "neurodyn/sim/scene.h"

namespace neurodyn::sim {

struct Waypoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< [m]
  double wait_s = 0;                            ///< pause on arrival [s]
};

struct Path {
  double speed = 0.05;    ///< [m/s]
  double start_s = 0;     ///< [s]
  bool loop = false;
  std::vector<Waypoint> points;
  /// Position at time t [s] of a path that starts at `from`.
  Eigen::Vector3d at(const Eigen::Vector3d& from, double t) const;
};

struct ScenarioObject {
  std::string name;
  ObjectSpec spec;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< start, workspace [m]
  double yaw = 0;                                     ///< [rad]
  Path path;                                          ///< empty: stands still
};

struct Scenario {
  std::string name;
  std::vector<ScenarioObject> objects;
  bool head_look_at = false;
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();
  double head_pan = 0, head_tilt = 1.0;  ///< [rad], when not look_at
  /// The robot's base_link in the workspace: the simulation's ground truth (default x = -0.45 m).
  Eigen::Isometry3d workspace_T_base = defaultRobotBase();
  static Eigen::Isometry3d defaultRobotBase() {
    return Eigen::Isometry3d(Eigen::Translation3d(-0.45, 0.0, 0.0));
  }
  Scene sceneAt(double t) const;
};

Scenario parseScenario(const std::string& yaml_text, const std::string& origin, const Catalogue& cat);
Scenario loadScenario(const std::string& path, const Catalogue& cat);

}  // namespace neurodyn::sim
