// Helpers shared by the rostests' nodes (test/ros/test_*.cpp).
#pragma once
#include <string>

#include <ros/ros.h>

#include "neurodyn/Learn.h"

namespace neurodyn_test {

/// Spins the node's callbacks until pred() holds or wall_s seconds of wall time have passed; then
/// one last spin and pred() once more. The rostests wait on conditions, never on tuned sleeps.
template <class Pred>
bool waitFor(Pred pred, double wall_s) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_s);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    if (pred()) return true;
    ros::WallDuration(0.002).sleep();
  }
  ros::spinOnce();
  return pred();
}

/// Spins the node's callbacks for wall_s seconds (a stretch of time whose messages a test gathers).
inline void spinFor(double wall_s) { waitFor([] { return false; }, wall_s); }

/// A learn request for `label` at image pixel (x, y).
inline neurodyn::Learn learnAtPixel(const std::string& label, double x, double y) {
  neurodyn::Learn learn;
  learn.request.label = label;
  learn.request.use_point = true;
  learn.request.point.x = x;
  learn.request.point.y = y;
  return learn;
}

/// Calls /recognizer/learn with `learn`'s request until it succeeds, fails for another reason than the
/// recogniser's missing first image (it may start before the camera's first frame reaches it), or
/// wall_s seconds have passed. False when the service call itself fails; the response holds the last
/// answer.
inline bool learnOnceAnImageIsThere(neurodyn::Learn& learn, double wall_s = 20.0) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_s);
  for (;;) {
    if (!ros::service::call("/recognizer/learn", learn)) return false;
    if (learn.response.success || learn.response.message.find("no image received yet") == std::string::npos ||
        ros::WallTime::now() >= deadline)
      return true;
    ros::WallDuration(0.1).sleep();
  }
}

}  // namespace neurodyn_test
