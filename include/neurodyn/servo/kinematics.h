// neurodyn servo: a serial chain of the robot's URDF (kdl_parser + KDL), for the controllers' Jacobians.
// ROS-free apart from parsing the URDF text (no roscore). The Jacobian is given in the tip frame, as
// ViSP's eJe: rows v_x v_y v_z w_x w_y w_z of the tip's velocity twist expressed in the tip frame.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace neurodyn::servo {

class ChainKinematics {
public:
  /// The chain from link `base` to link `tip`; throws neurodyn::Error when the URDF does not parse or
  /// holds no such chain.
  ChainKinematics(const std::string& urdf_xml, const std::string& base, const std::string& tip);
  ~ChainKinematics();
  ChainKinematics(ChainKinematics&&) noexcept;
  ChainKinematics& operator=(ChainKinematics&&) noexcept;

  /// The movable joints' names in chain order (the order of q below).
  const std::vector<std::string>& joints() const { return joints_; }
  /// Pose of the tip in the base frame.
  Eigen::Isometry3d pose(const std::vector<double>& q) const;
  /// 6 x n Jacobian in the tip frame (ViSP's eJe). Throws neurodyn::Error for a q of the wrong size.
  Eigen::MatrixXd jacobianInTip(const std::vector<double>& q) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> joints_;
};

}  // namespace neurodyn::servo
