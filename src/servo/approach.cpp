#include "neurodyn/servo/approach.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "neurodyn/core/error.h"
#include "neurodyn/servo/gating.h"

namespace neurodyn::servo {

double tableScale(const ChainKinematics& arm, const std::vector<double>& q, const std::vector<double>& v,
                  const Eigen::Isometry3d& w_M_b, double table_z, double margin, double horizon_s, Clearance* ahead) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const double now = arm.clearance(q, w_M_b, up, table_z, true).height_m;
  auto at = [&](double s) {
    std::vector<double> qn(q);
    for (std::size_t i = 0; i < q.size(); ++i) qn[i] += s * v[i] * horizon_s;
    return arm.clearance(qn, w_M_b, up, table_z, true);
  };
  auto fine = [&](double s) {
    const double h = at(s).height_m;
    return h >= margin || h >= now - 1e-9;
  };
  if (ahead) *ahead = at(1.0);
  if (fine(1.0)) return 1.0;
  double lo = 0, hi = 1;
  for (int k = 0; k < 12; ++k) (fine((lo + hi) / 2) ? lo : hi) = (lo + hi) / 2;
  return lo < 1e-3 ? 0.0 : lo;
}

Approach::Approach(const ChainKinematics& arm, const ApproachParams& p, const AdaptiveGainParams& gain,
                   const JointLimitAvoidanceParams& jl)
    : arm_(arm), p_(p), law_(gain, jl) {
  if (p_.max_velocity.empty()) p_.max_velocity = arm.maxVelocity();
  if (p_.max_velocity.size() != arm.joints().size())
    throw Error("Approach: max_velocity needs " + std::to_string(arm.joints().size()) + " values");
}

void Approach::reset() {
  phase_ = Phase::Idle;
  why_.clear();
  looks_.clear();
  second_look_.reset();
}

void Approach::abort(const std::string& why) {
  phase_ = Phase::Aborted;
  why_ = why;
}

void Approach::pause() {
  if (approaching()) resume_ = true;
}

std::string Approach::state() const {
  switch (phase_) {
    case Phase::Idle: return "idle";
    case Phase::Unreachable: return "unreachable: " + why_;
    case Phase::ToLook: return "approaching";
    case Phase::Looking: return "approaching: second look";
    case Phase::Descending: return "approaching: final descent";
    case Phase::Reached: return "reached";
    case Phase::Aborted: return "aborted: " + why_;
  }
  return "idle";
}

bool Approach::start(double t, const Eigen::Isometry3d& w_M_o, const std::vector<double>& q,
                     const Eigen::Isometry3d& w_M_b, const std::optional<Eigen::Vector3d>& w_p_camera) {
  reset();
  first_look_ = w_M_o;
  plan_ = planGrasp(arm_, w_M_b, w_M_o, q, p_.grasp);
  if (!plan_.reachable) {
    phase_ = Phase::Unreachable;
    why_ = plan_.why;
    return false;
  }
  look_ = LookPlan{};
  if (p_.second_look) {
    const Eigen::Vector3d cam = w_p_camera ? *w_p_camera : w_M_o.translation() + Eigen::Vector3d(0, 0, 1);
    LookParams lp = p_.look;
    if (!w_p_camera) lp.aside_m = 0;
    look_ = lookPose(arm_, w_M_b, plan_.grasp, plan_.q, w_M_o.translation(), cam, lp, p_.grasp);
  }
  // No reachable look pose: the second look is taken from the pre-grasp pose itself.
  if (p_.second_look && !look_.reachable) {
    look_.reachable = true;
    look_.pose = plan_.grasp.pre_grasp;
    look_.q = plan_.q;
  }
  phase_ = p_.second_look ? Phase::ToLook : Phase::Descending;
  t_start_ = t;
  resume_ = false;
  return true;
}

void Approach::observe(double t, const Eigen::Isometry3d& w_M_o) {
  if (phase_ == Phase::Looking && t >= t_look_ + p_.look_settle_s && t <= t_look_ + p_.look_settle_s + p_.look_window_s)
    looks_.emplace_back(t, w_M_o);
}

std::vector<double> Approach::drive(const std::vector<double>& q, const Eigen::Isometry3d& w_M_b,
                                    const Eigen::Isometry3d& w_M_target, const std::vector<double>& q_goal,
                                    bool cartesian) {
  std::vector<double> v(q.size());
  if (cartesian) {
    const Eigen::Isometry3d b_M_w = w_M_b.inverse();
    v = law_.compute(arm_.pose(q), b_M_w * w_M_target, arm_.jacobianInTip(q), q, arm_.lower(), arm_.upper(), q_goal,
                     p_.horizon_s);
  } else {  // the straight line in joint space (inside the limits' box from end to end)
    for (std::size_t i = 0; i < q.size(); ++i) v[i] = -p_.transfer_gain * (q[i] - q_goal[i]);
    const double s = limitScale(q, v, arm_.lower(), arm_.upper(), p_.horizon_s);
    for (double& x : v) x *= s;
  }
  v = limitVelocity(v, p_.max_velocity);
  // The table: the lowest link point within the look-ahead, the command scaled until it keeps the margin
  // (or at least does not go lower).
  Clearance ahead;
  const double scale = tableScale(arm_, q, v, w_M_b, p_.grasp.table_z_m, p_.grasp.table_margin_m,
                                  p_.table_horizon_s, &ahead);
  if (scale <= 0) {
    char b[200];
    std::snprintf(b, sizeof b, "the command would take %s to %.0f mm above the table (margin %.0f mm): refused",
                  ahead.link.c_str(), ahead.height_m * 1000, p_.grasp.table_margin_m * 1000);
    abort(b);
    return std::vector<double>(q.size(), 0.0);
  }
  for (double& x : v) x *= scale;
  return v;
}

std::vector<double> Approach::step(double t, const std::vector<double>& q, const Eigen::Isometry3d& w_M_b) {
  const std::vector<double> zero(arm_.joints().size(), 0.0);
  if (!approaching()) return zero;
  if (resume_) {
    resume_ = false;
    t_start_ = t;
    if (phase_ == Phase::Looking) {
      t_look_ = t;
      looks_.clear();
    }
  }
  if (t - t_start_ > p_.timeout_s) {
    abort("timeout");
    return zero;
  }
  const Eigen::Isometry3d w_M_g = w_M_b * arm_.pose(q);
  if (phase_ == Phase::ToLook) {
    const PoseError e = poseError(w_M_g, look_.pose);
    if (e.translation_m < p_.waypoint_translation_m && e.rotation_rad < p_.waypoint_rotation_rad) {
      phase_ = Phase::Looking;
      t_look_ = t;
      looks_.clear();
      return zero;
    }
    return drive(q, w_M_b, look_.pose, look_.q, false);
  }
  if (phase_ == Phase::Looking) {
    const double t_end = t_look_ + p_.look_settle_s + p_.look_window_s;
    if (t < t_end) return zero;
    if (looks_.empty()) {
      if (t > t_look_ + p_.look_wait_max_s) {
        char b[160];
        std::snprintf(b, sizeof b, "no second look (no object pose within %.1f s at the look pose)", p_.look_wait_max_s);
        abort(b);
      }
      return zero;
    }
    // The median of the second look's positions and of its yaws relative to the first (within the symmetry).
    std::vector<double> xs, ys, dyaw;
    const double y0 = yawOf(first_look_.linear());
    const int sym = p_.grasp.symmetry;
    const int m = sym <= 0 ? 0 : (p_.grasp.two_finger ? std::lcm(sym, 2) : sym);
    for (const auto& [ts, w_M_o] : looks_) {
      xs.push_back(w_M_o.translation().x());
      ys.push_back(w_M_o.translation().y());
      dyaw.push_back(m == 0 ? 0.0 : std::remainder(yawOf(w_M_o.linear()) - y0, 2 * M_PI / m));
    }
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    Eigen::Isometry3d second = first_look_;
    second.translation().x() = median(xs);
    second.translation().y() = median(ys);
    const double dy = median(dyaw);
    second.linear() = Eigen::AngleAxisd(dy, Eigen::Vector3d::UnitZ()).toRotationMatrix() * first_look_.linear();
    second_look_ = second;
    const double dp = (second.translation() - first_look_.translation()).head<2>().norm();
    if (dp > p_.moved_tolerance_m || std::abs(dy) > p_.moved_tolerance_rad) {
      char b[240];
      std::snprintf(b, sizeof b,
                    "target moved %.0f mm, %.1f deg between the first look and the second (%zu poses; tolerance "
                    "%.0f mm, %.0f deg)", dp * 1000, std::abs(dy) * 180 / M_PI, looks_.size(),
                    p_.moved_tolerance_m * 1000, p_.moved_tolerance_rad * 180 / M_PI);
      abort(b);
      return zero;
    }
    phase_ = Phase::Descending;
  }
  // Descending
  const PoseError e = poseError(w_M_g, plan_.grasp.pre_grasp);
  if (e.translation_m < p_.stop_translation_m && e.rotation_rad < p_.stop_rotation_rad) {
    phase_ = Phase::Reached;
    return zero;
  }
  return drive(q, w_M_b, plan_.grasp.pre_grasp, plan_.q, true);
}

}  // namespace neurodyn::servo
