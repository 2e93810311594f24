// neurodyn servo: the control-law-free decisions of the controllers, ROS-free and ViSP-free so that
// unit tests see them alone: when an estimate is too old, whether a controller may move at all, and
// how a joint velocity is brought within its limits.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace neurodyn::servo {

/// True when an estimate stamped `stamp_s` is older than `max_age_s` at `now_s` (all seconds on one
/// clock). A max_age_s <= 0 turns the check off; an estimate from the future (clock jumps) is not stale.
bool isStale(double now_s, double stamp_s, double max_age_s);

/// Why a controller commands zero this cycle; Hold::None: it may move.
enum class Hold { None, NoEstimate, NotRecognized, Stale, NoCameraInfo, NoJointStates, NoTransform, Disabled };
const char* holdName(Hold h);

struct GateInput {
  bool enabled = true;
  bool have_estimate = false;   ///< any recognition (or pose) received
  bool recognized = false;      ///< its state is RECOGNIZED
  bool stale = false;           ///< isStale() of its stamp
  bool have_camera_info = true;
  bool have_joint_states = false;
  bool have_transform = false;
};
/// The first reason, in the order of GateInput's fields, to hold still; Hold::None when none.
Hold gate(const GateInput& in);

/// `v` scaled down as a whole (its direction kept) so that |v_i| <= limit_i for every i; a non-finite
/// entry, or vectors of different lengths, give all zeros. Limits <= 0 mean "no limit" for that joint.
std::vector<double> limitVelocity(const std::vector<double>& v, const std::vector<double>& limit);

}  // namespace neurodyn::servo
