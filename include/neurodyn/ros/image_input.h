// neurodyn ROS edge: an image message's fields checked and turned into the cv::Mat the core takes.
// ROS-free (only the message's fields: width, height, step, encoding, data), so that it is unit-tested
// and fuzzed without a roscore or a message type (test/fuzz/image).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace neurodyn {
namespace ros_edge {

/// Larger sides are refused: cv::Mat takes int sizes, and no camera of this robot comes near.
constexpr std::uint32_t kMaxImageSide = 16384;

enum class ImageFault { kNone, kEncoding, kSize, kStep, kData };
struct ImageCheck {
  ImageFault kind = ImageFault::kNone;
  std::string text;  ///< what is wrong, in words ("" when nothing is)
};

/// The checks a message must pass before its data is looked at: encoding bgr8, rgb8 or mono8; both
/// sides non-zero and at most kMaxImageSide; step at least one row; data exactly step x height bytes.
ImageCheck checkImage(std::uint32_t width, std::uint32_t height, std::uint32_t step,
                      const std::string& encoding, std::size_t data_bytes);

/// An 8-bit BGR (bgr8, rgb8) or mono (mono8) image. bgr8 and mono8 share `data` (which must outlive
/// the result); rgb8 is converted into a new buffer. Throws neurodyn::Error when checkImage fails.
cv::Mat imageToMat(std::uint32_t width, std::uint32_t height, std::uint32_t step,
                   const std::string& encoding, const std::uint8_t* data, std::size_t data_bytes);

}  // namespace ros_edge
}  // namespace neurodyn
