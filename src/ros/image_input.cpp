#include "neurodyn/ros/image_input.h"

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"

namespace neurodyn {
namespace ros_edge {

ImageCheck checkImage(std::uint32_t width, std::uint32_t height, std::uint32_t step,
                      const std::string& encoding, std::size_t data_bytes) {
  // The names of sensor_msgs/image_encodings.h, spelled out to keep this file ROS-free.
  const bool mono = encoding == "mono8";
  if (encoding != "bgr8" && encoding != "rgb8" && !mono)
    return {ImageFault::kEncoding, "unsupported encoding '" + encoding + "' (bgr8, rgb8 or mono8)"};
  if (width == 0 || height == 0)
    return {ImageFault::kSize, "zero-size image (" + std::to_string(width) + " x " + std::to_string(height) + ")"};
  if (width > kMaxImageSide || height > kMaxImageSide)
    return {ImageFault::kSize, "image of " + std::to_string(width) + " x " + std::to_string(height) +
                                   " is larger than " + std::to_string(kMaxImageSide) + " on a side"};
  const std::size_t row = static_cast<std::size_t>(width) * (mono ? 1 : 3);
  if (step < row)
    return {ImageFault::kStep, "step " + std::to_string(step) + " is shorter than a row of " +
                                   std::to_string(width) + " " + encoding + " pixels (" + std::to_string(row) +
                                   " bytes)"};
  const std::size_t want = static_cast<std::size_t>(step) * height;
  if (data_bytes != want)
    return {ImageFault::kData, "data holds " + std::to_string(data_bytes) + " bytes, step x height is " +
                                   std::to_string(want)};
  return {};
}

cv::Mat imageToMat(std::uint32_t width, std::uint32_t height, std::uint32_t step,
                   const std::string& encoding, const std::uint8_t* data, std::size_t data_bytes) {
  const ImageCheck check = checkImage(width, height, step, encoding, data_bytes);
  if (check.kind != ImageFault::kNone) throw Error(check.text);
  const bool mono = encoding == "mono8";
  // cv::Mat only reads through this header; the const_cast does not lead to a write.
  const cv::Mat shared(static_cast<int>(height), static_cast<int>(width), mono ? CV_8UC1 : CV_8UC3,
                       const_cast<std::uint8_t*>(data), step);
  if (encoding != "rgb8") return shared;
  cv::Mat bgr;
  cv::cvtColor(shared, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace ros_edge
}  // namespace neurodyn
