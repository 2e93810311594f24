// neurodyn ROS edge: the state a recognition message reports, from the estimate of each frame.
// ROS-free, so that it is tested without a roscore.
//
//   RECOGNIZED  the loop holds a decision
//   DECIDING    no decision, but the shift or rotation field holds a peak
//   SEARCHING   neither
//   LOST        was recognised, then no decision for more than lost_after_frames frames in a row,
//               or no image for the image timeout; it stays until the next decision or a reset, and
//               keeps the last decision's label and pose
#pragma once
#include <cstdint>

#include "neurodyn/core/recognizer.h"

namespace neurodyn {

enum class RecognitionState : std::uint8_t { kSearching = 0, kDeciding = 1, kRecognized = 2, kLost = 3 };
const char* stateName(RecognitionState state);

class StateTracker {
public:
  explicit StateTracker(int lost_after_frames = 10) : lost_after_frames_(lost_after_frames) {}

  /// One frame's estimate in, the state to report out.
  RecognitionState update(const Estimate& estimate);
  /// No image for too long: LOST once something had been recognised, else unchanged.
  RecognitionState timeout();
  void reset();

  RecognitionState state() const { return state_; }
  /// The last decision (valid once something was recognised).
  const Estimate& lastDecision() const { return last_decision_; }
  bool everRecognized() const { return ever_recognized_; }
  void setLostAfterFrames(int frames) { lost_after_frames_ = frames; }

private:
  int lost_after_frames_;
  RecognitionState state_ = RecognitionState::kSearching;
  bool ever_recognized_ = false;
  int frames_undecided_ = 0;
  Estimate last_decision_;
};

}  // namespace neurodyn
