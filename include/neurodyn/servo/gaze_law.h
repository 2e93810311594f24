// neurodyn servo: the head's gaze law, image-based visual servoing with ViSP (ROS-free).
//
// One vpFeaturePoint (the object's normalised image coordinates x, y and its depth Z), desired at a
// given normalised point (the image centre), in vpServo's EYEINHAND_L_cVe_eJe mode: cVe from the
// camera's pose relative to the head's end link (c_M_e), eJe the head's Jacobian in that link, both
// given every cycle; the gain is ViSP's vpAdaptiveGain. The output is the joints' velocities [rad/s].
#pragma once
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace neurodyn::servo {

struct AdaptiveGainParams {
  double gain_at_zero = 4.0;      ///< lambda(0) [1/s], for small errors
  double gain_at_infinity = 1.5;  ///< lambda(inf) [1/s], for large errors
  double slope_at_zero = 30.0;    ///< lambda'(0)
};

class GazeLaw {
public:
  explicit GazeLaw(const AdaptiveGainParams& gain = {});
  ~GazeLaw();
  void setGain(const AdaptiveGainParams& gain);
  /// x, y: normalised image coordinates of the object; Z: its depth along the optical axis [m];
  /// xd, yd: the desired normalised point; c_M_e: the head's end link in the camera frame; eJe: 6 x n.
  /// `sdot`: the feature's own motion [1/s] (the target's, not the camera's), fed forward through the
  /// task's Jacobian pseudo-inverse as ViSP's moving-target term: qdot = -lambda J+ e - J+ sdot.
  /// Returns n joint velocities; throws neurodyn::Error for Z <= 0 or an eJe that is not 6 rows.
  std::vector<double> compute(double x, double y, double Z, double xd, double yd,
                              const Eigen::Isometry3d& c_M_e, const Eigen::MatrixXd& eJe,
                              const Eigen::Vector2d& sdot = Eigen::Vector2d::Zero());
  /// The image motion (x', y') [1/s] of a point at p_c [m] in the camera moving at v_c [m/s] there.
  static Eigen::Vector2d pointMotion(const Eigen::Vector3d& p_c, const Eigen::Vector3d& v_c);
  /// The feature error s - s* of the last compute().
  Eigen::Vector2d error() const { return error_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::Vector2d error_ = Eigen::Vector2d::Zero();
};

}  // namespace neurodyn::servo
