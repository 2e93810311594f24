// neurodyn core: the one exception type the core throws. The ROS edge catches it, logs it and goes on.
#pragma once
#include <stdexcept>
#include <string>

namespace neurodyn {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace neurodyn
