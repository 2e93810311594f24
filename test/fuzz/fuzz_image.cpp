// libFuzzer target: the image message check and conversion (ros_edge::imageToMat), the fields of a
// sensor_msgs/Image taken from the input: u32 width, u32 height, u32 step, u8 encoding length,
// encoding, then data. Images that convert go through the feature maps, as in the node.
#include <cstdint>
#include <cstring>
#include <string>

#include "neurodyn/core/error.h"
#include "neurodyn/core/features.h"
#include "neurodyn/core/params.h"
#include "neurodyn/ros/image_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 13) return 0;
  std::uint32_t w, h, step;
  std::memcpy(&w, data, 4);
  std::memcpy(&h, data + 4, 4);
  std::memcpy(&step, data + 8, 4);
  std::size_t n = data[12];
  data += 13;
  size -= 13;
  if (n > size) n = size;
  const std::string encoding(reinterpret_cast<const char*>(data), n);
  data += n;
  size -= n;
  cv::Mat image;
  try {
    image = neurodyn::ros_edge::imageToMat(w, h, step, encoding, data, size);
  } catch (const neurodyn::Error&) {
    return 0;
  }
  static const neurodyn::Params params;
  if (image.total() > 256 * 256) return 0;
  try {
    (void)neurodyn::computeFeatures(image, params.features);
  } catch (const neurodyn::Error&) {  // too small for the feature maps: the node drops it so too
  }
  return 0;
}
