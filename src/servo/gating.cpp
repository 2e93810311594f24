#include "neurodyn/servo/gating.h"

#include <algorithm>
#include <cmath>

namespace neurodyn::servo {

bool isStale(double now_s, double stamp_s, double max_age_s) {
  if (max_age_s <= 0) return false;
  return now_s - stamp_s > max_age_s;
}

const char* holdName(Hold h) {
  switch (h) {
    case Hold::None: return "none";
    case Hold::NoEstimate: return "no estimate yet";
    case Hold::NotRecognized: return "recognition state is not RECOGNIZED";
    case Hold::Stale: return "estimate is stale";
    case Hold::NoCameraInfo: return "no camera_info yet";
    case Hold::NoJointStates: return "no joint_states yet";
    case Hold::NoTransform: return "transform not available";
    case Hold::Disabled: return "disabled";
  }
  return "?";
}

Hold gate(const GateInput& in) {
  if (!in.enabled) return Hold::Disabled;
  if (!in.have_estimate) return Hold::NoEstimate;
  if (!in.recognized) return Hold::NotRecognized;
  if (in.stale) return Hold::Stale;
  if (!in.have_camera_info) return Hold::NoCameraInfo;
  if (!in.have_joint_states) return Hold::NoJointStates;
  if (!in.have_transform) return Hold::NoTransform;
  return Hold::None;
}

std::vector<double> limitVelocity(const std::vector<double>& v, const std::vector<double>& limit) {
  std::vector<double> out(v.size(), 0.0);
  if (v.size() != limit.size()) return out;
  double scale = 1.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return out;
    if (limit[i] > 0 && std::abs(v[i]) > limit[i]) scale = std::min(scale, limit[i] / std::abs(v[i]));
  }
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * scale;
  return out;
}

void VelocityEstimator::add(double t_s, const Eigen::Vector3d& p) {
  if (!samples_.empty() && t_s < samples_.back().first) samples_.clear();  // time went back
  samples_.emplace_back(t_s, p);
  while (!samples_.empty() && samples_.front().first < t_s - window_) samples_.pop_front();
}

Eigen::Vector3d VelocityEstimator::velocity() const {
  if (int(samples_.size()) < min_samples_) return Eigen::Vector3d::Zero();
  if (samples_.back().first - samples_.front().first < window_ / 2) return Eigen::Vector3d::Zero();
  double mt = 0;
  Eigen::Vector3d mp = Eigen::Vector3d::Zero();
  for (const auto& s : samples_) mt += s.first, mp += s.second;
  mt /= samples_.size();
  mp /= double(samples_.size());
  double stt = 0;
  Eigen::Vector3d stp = Eigen::Vector3d::Zero();
  for (const auto& s : samples_) {
    stt += (s.first - mt) * (s.first - mt);
    stp += (s.first - mt) * (s.second - mp);
  }
  return stt > 0 ? Eigen::Vector3d(stp / stt) : Eigen::Vector3d::Zero();
}

}  // namespace neurodyn::servo
