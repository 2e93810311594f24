// neurodyn servo: the gazed-at object's position and velocity on the table, from the recogniser's
// table points, by a constant-velocity Kalman filter (OpenCV's cv::KalmanFilter; ROS-free).
//
// State (x, y, vx, vy) in the workspace's table plane [m, m/s]; each measurement is one recognised
// table point (x, y) at its image's stamp. The model is white-noise acceleration: between stamps dt
// apart the state moves by its velocity and gains the covariance of an acceleration of standard
// deviation acceleration_noise [m/s^2]. A measurement farther than reset_distance from the
// prediction (another object, a jump of the estimate) starts the filter afresh there, with zero
// velocity. Times are seconds on one clock, passed in.
#pragma once
#include <memory>

#include <Eigen/Core>

namespace neurodyn::servo {

struct TargetFilterParams {
  double position_noise = 0.002;    ///< [m] standard deviation of one table point's error
  double acceleration_noise = 0.1;  ///< [m/s^2] standard deviation of the target's acceleration
  double reset_distance = 0.08;     ///< [m] a measurement this far from the prediction restarts
  double max_gap = 0.5;             ///< [s] a measurement this long after the last one restarts
};

class TargetFilter {
public:
  explicit TargetFilter(const TargetFilterParams& params = {});
  ~TargetFilter();
  TargetFilter(TargetFilter&&) noexcept;
  TargetFilter& operator=(TargetFilter&&) noexcept;

  void reset();
  bool initialised() const { return initialised_; }
  /// One table point measured at t_s. A stamp before the last one is ignored (returns false).
  bool update(double t_s, const Eigen::Vector2d& p);
  /// The filtered position carried to t_s by the filtered velocity (the last estimate's if t_s is
  /// earlier); zeros before the first update.
  Eigen::Vector2d position(double t_s) const;
  Eigen::Vector2d velocity() const;
  /// The time of the last measurement [s].
  double stamp() const { return t_; }

private:
  void start(double t_s, const Eigen::Vector2d& p);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TargetFilterParams params_;
  bool initialised_ = false;
  double t_ = 0;
};

}  // namespace neurodyn::servo
