#include "neurodyn/ros/recognition_state.h"

namespace neurodyn {

const char* stateName(RecognitionState state) {
  switch (state) {
    case RecognitionState::kSearching: return "SEARCHING";
    case RecognitionState::kDeciding: return "DECIDING";
    case RecognitionState::kRecognized: return "RECOGNIZED";
    case RecognitionState::kLost: return "LOST";
  }
  return "?";
}

RecognitionState StateTracker::update(const Estimate& estimate) {
  if (estimate.decided) {
    ever_recognized_ = true;
    frames_undecided_ = 0;
    last_decision_ = estimate;
    return state_ = RecognitionState::kRecognized;
  }
  ++frames_undecided_;
  if (state_ == RecognitionState::kLost) return state_;
  if (ever_recognized_ && frames_undecided_ > lost_after_frames_) return state_ = RecognitionState::kLost;
  return state_ = (estimate.shift_peak || estimate.rotation_peak) ? RecognitionState::kDeciding
                                                                  : RecognitionState::kSearching;
}

RecognitionState StateTracker::timeout() {
  if (ever_recognized_) state_ = RecognitionState::kLost;
  return state_;
}

void StateTracker::reset() {
  state_ = RecognitionState::kSearching;
  ever_recognized_ = false;
  frames_undecided_ = 0;
  last_decision_ = Estimate();
}

}  // namespace neurodyn
