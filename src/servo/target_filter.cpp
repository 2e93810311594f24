#include "neurodyn/servo/target_filter.h"

#include <algorithm>

#include <opencv2/video/tracking.hpp>

#include "neurodyn/core/error.h"

namespace neurodyn::servo {

struct TargetFilter::Impl {
  cv::KalmanFilter kf{4, 2, 0, CV_64F};
};

TargetFilter::TargetFilter(const TargetFilterParams& params) : impl_(std::make_unique<Impl>()), params_(params) {
  if (!(params.position_noise > 0) || !(params.acceleration_noise > 0))
    throw Error("TargetFilter: position_noise and acceleration_noise must be > 0");
  cv::setIdentity(impl_->kf.measurementMatrix);  // 2 x 4: (x, y) of the state
  cv::setIdentity(impl_->kf.measurementNoiseCov, cv::Scalar::all(params.position_noise * params.position_noise));
}
TargetFilter::~TargetFilter() = default;
TargetFilter::TargetFilter(TargetFilter&&) noexcept = default;
TargetFilter& TargetFilter::operator=(TargetFilter&&) noexcept = default;

void TargetFilter::reset() { initialised_ = false; }

void TargetFilter::start(double t_s, const Eigen::Vector2d& p) {
  cv::KalmanFilter& kf = impl_->kf;
  kf.statePost = (cv::Mat_<double>(4, 1) << p.x(), p.y(), 0.0, 0.0);
  // Position as uncertain as one measurement; velocity up to about 0.1 m/s either way.
  const double r = params_.position_noise * params_.position_noise;
  kf.errorCovPost = cv::Mat::diag((cv::Mat_<double>(4, 1) << r, r, 0.01, 0.01));
  t_ = t_s;
  initialised_ = true;
}

bool TargetFilter::update(double t_s, const Eigen::Vector2d& p) {
  if (!initialised_ || t_s - t_ > params_.max_gap) {
    start(t_s, p);
    return true;
  }
  const double dt = t_s - t_;
  if (dt < 0) return false;
  cv::KalmanFilter& kf = impl_->kf;
  // Constant velocity over dt, white-noise acceleration of variance q (the discretised model).
  kf.transitionMatrix = (cv::Mat_<double>(4, 4) << 1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1);
  const double q = params_.acceleration_noise * params_.acceleration_noise;
  const double a = q * dt * dt * dt * dt / 4, b = q * dt * dt * dt / 2, c = q * dt * dt;
  kf.processNoiseCov = (cv::Mat_<double>(4, 4) << a, 0, b, 0, 0, a, 0, b, b, 0, c, 0, 0, b, 0, c);
  const cv::Mat prior = kf.predict();
  const Eigen::Vector2d predicted(prior.at<double>(0), prior.at<double>(1));
  if ((p - predicted).norm() > params_.reset_distance) {
    start(t_s, p);
    return true;
  }
  kf.correct((cv::Mat_<double>(2, 1) << p.x(), p.y()));
  t_ = t_s;
  return true;
}

Eigen::Vector2d TargetFilter::velocity() const {
  if (!initialised_) return Eigen::Vector2d::Zero();
  const cv::Mat& s = impl_->kf.statePost;
  return Eigen::Vector2d(s.at<double>(2), s.at<double>(3));
}

Eigen::Vector2d TargetFilter::position(double t_s) const {
  if (!initialised_) return Eigen::Vector2d::Zero();
  const cv::Mat& s = impl_->kf.statePost;
  const double dt = std::max(0.0, t_s - t_);
  return Eigen::Vector2d(s.at<double>(0), s.at<double>(1)) + dt * velocity();
}

}  // namespace neurodyn::servo
