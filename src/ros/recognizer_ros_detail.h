// What the files of RecognizerRos (recognizer_ros*.cpp) share and nothing else uses.
#pragma once

namespace neurodyn::recognizer_ros_detail {

constexpr double kThrottle = 2.0;  ///< [s] between repeats of one error in the log

}  // namespace neurodyn::recognizer_ros_detail
