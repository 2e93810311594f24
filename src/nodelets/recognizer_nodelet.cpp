// The nodelet neurodyn/Recognizer: wiring only; everything is in neurodyn::RecognizerRos.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/recognizer_ros.h"

namespace neurodyn {

class RecognizerNodelet : public nodelet::Nodelet {
private:
  void onInit() override {
    try {
      impl_ = std::make_unique<RecognizerRos>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      // Without its parameters the recogniser cannot run; say why, loudly, and stay inert.
      NODELET_FATAL("neurodyn recogniser cannot start: %s", e.what());
    }
  }

  std::unique_ptr<RecognizerRos> impl_;
};

}  // namespace neurodyn

PLUGINLIB_EXPORT_CLASS(neurodyn::RecognizerNodelet, nodelet::Nodelet)
