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

}  // namespace neurodyn::servo
