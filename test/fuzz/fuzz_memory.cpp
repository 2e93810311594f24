// libFuzzer target: the memory file loader (Memory::loadBytes, the body of Memory::load).
// An input that starts with the file's magic bytes is loaded as it is. Any other input is taken as
// a payload and wrapped in a correct header and CRC32 first, so that the fuzzer gets past the
// checksum and reaches the view parser. A memory that loads is then matched against one image, so
// that whatever values a file can carry (NaN, infinities, huge floats) also go through the matchers.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/feedforward.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/recognizer.h"

namespace {

std::vector<char> wrap(const std::uint8_t* data, std::size_t size) {
  std::vector<char> f = {'N', 'D', 'Y', 'N', 'M', 'E', 'M', '\0'};
  const std::uint32_t version = neurodyn::Memory::kFileVersion;
  const std::uint64_t n = size;
  f.insert(f.end(), reinterpret_cast<const char*>(&version), reinterpret_cast<const char*>(&version) + 4);
  f.insert(f.end(), reinterpret_cast<const char*>(&n), reinterpret_cast<const char*>(&n) + 8);
  f.insert(f.end(), reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size);
  const std::uint32_t c = static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(f.data()), static_cast<uInt>(f.size())));
  f.insert(f.end(), reinterpret_cast<const char*>(&c), reinterpret_cast<const char*>(&c) + 4);
  return f;
}

const neurodyn::FeatureMaps& maps() {
  static const neurodyn::FeatureMaps m = [] {
    cv::Mat3b img(64, 64, cv::Vec3b(20, 40, 60));
    cv::circle(img, {32, 32}, 12, cv::Scalar(30, 160, 220), -1);
    return neurodyn::computeFeatures(img, neurodyn::Params().features);
  }();
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const neurodyn::Params params;
  std::vector<char> bytes;
  if (size >= 8 && std::memcmp(data, "NDYNMEM", 8) == 0)
    bytes.assign(reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size);
  else
    bytes = wrap(data, size);
  neurodyn::Memory memory(params);
  try {
    memory.loadBytes(bytes, "fuzz.ndynmem");
  } catch (const neurodyn::Error&) {
    return 0;
  }
  if (memory.empty()) return 0;
  neurodyn::FeedForwardMatcher matcher(params);
  (void)matcher.match(maps(), memory);
  neurodyn::Recognizer recognizer(params);
  (void)recognizer.step(maps(), memory, params.dynamics.dt);
  return 0;
}
