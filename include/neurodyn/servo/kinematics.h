// neurodyn servo: a serial chain of the robot's URDF (kdl_parser + KDL), for the controllers' Jacobians,
// inverse kinematics and clearances. ROS-free apart from parsing the URDF text (no roscore). The
// Jacobian is given in the tip frame, as ViSP's eJe: rows v_x v_y v_z w_x w_y w_z of the tip's velocity
// twist expressed in the tip frame.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace neurodyn::servo {

/// The lowest point of a chain's links against a plane (see ChainKinematics::clearance).
struct Clearance {
  double height_m = 0;  ///< signed distance of the lowest link point above the plane [m]
  std::string link;     ///< the link it belongs to
};

class ChainKinematics {
public:
  /// The chain from link `base` to link `tip`; throws neurodyn::Error when the URDF does not parse or
  /// holds no such chain. The joints' position and velocity limits and the links' geometry (collision,
  /// else visual: boxes, cylinders, spheres) are read from the same URDF.
  ChainKinematics(const std::string& urdf_xml, const std::string& base, const std::string& tip);
  ~ChainKinematics();
  ChainKinematics(ChainKinematics&&) noexcept;
  ChainKinematics& operator=(ChainKinematics&&) noexcept;

  /// The movable joints' names in chain order (the order of q below).
  const std::vector<std::string>& joints() const { return joints_; }
  /// Position limits [rad] (continuous joints: -+1e9) and velocity limits [rad/s] (0: none given).
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  const std::vector<double>& maxVelocity() const { return velocity_; }
  /// Replaces the position limits (same length as joints(), lower <= upper); throws otherwise.
  void setLimits(const std::vector<double>& lower, const std::vector<double>& upper);

  /// Pose of the tip in the base frame.
  Eigen::Isometry3d pose(const std::vector<double>& q) const;
  /// 6 x n Jacobian in the tip frame (ViSP's eJe). Throws neurodyn::Error for a q of the wrong size.
  Eigen::MatrixXd jacobianInTip(const std::vector<double>& q) const;

  /// Joint values that put the tip at `base_M_tip` (within 0.1 mm and 0.01 degrees), inside the position
  /// limits: KDL's joint-limited Newton-Raphson solver (ChainIkSolverPos_NR_JL) started from `seed`.
  /// None when it does not converge.
  std::optional<std::vector<double>> inverse(const Eigen::Isometry3d& base_M_tip,
                                             const std::vector<double>& seed) const;
  /// An upper bound of how far the tip can be from the shoulder [m] (the sum of the segments' lengths
  /// after it): a tip pose farther than this cannot be reached at all.
  double reach() const { return reach_; }
  /// The shoulder: the origin of the last movable joint that no earlier joint moves (it lies on every
  /// earlier joint's axis), in the base frame.
  const Eigen::Vector3d& shoulder() const { return shoulder_; }

  /// The lowest point of every link's geometry (the corners of its boxes' and cylinders' bounding boxes,
  /// by forward kinematics of each segment) above the plane n . x = d of the frame w, the chain's base
  /// at w_M_b; n a unit normal. Links without geometry count by their frame's origin. moving_only: only
  /// the links from the first movable joint on (not the fixed mount before it).
  Clearance clearance(const std::vector<double>& q, const Eigen::Isometry3d& w_M_b, const Eigen::Vector3d& n,
                      double d, bool moving_only = false) const;
  /// Every link point (as clearance() uses them) in the frame w.
  std::vector<Eigen::Vector3d> linkPoints(const std::vector<double>& q, const Eigen::Isometry3d& w_M_b) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> joints_;
  std::vector<double> lower_, upper_, velocity_;
  double reach_ = 0;
  int first_moving_ = -1;
  Eigen::Vector3d shoulder_ = Eigen::Vector3d::Zero();
};

/// The Euclidean distance between two joint vectors [rad]; infinity for vectors of different lengths.
double jointDistance(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace neurodyn::servo
