// The parsers of outside data on the inputs fuzzing found wrong (test/fuzz/), and the image
// message conversion that was factored out of the node to be fuzzed.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "neurodyn/core/error.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/ros/image_input.h"
#include "neurodyn/sim/catalogue.h"
#include "neurodyn/sim/scenario.h"

using namespace neurodyn;
using neurodyn::ros_edge::checkImage;
using neurodyn::ros_edge::ImageFault;
using neurodyn::ros_edge::imageToMat;

namespace {

const sim::Catalogue& catalogue() {
  static const sim::Catalogue c = sim::loadCatalogue(std::string(NEURODYN_SOURCE_DIR) + "/config/objects.yaml");
  return c;
}

TEST(ImageInput, RefusesWhatTheNodeRefused) {
  EXPECT_EQ(checkImage(4, 4, 12, "bgr16", 48).kind, ImageFault::kEncoding);
  EXPECT_EQ(checkImage(0, 4, 12, "bgr8", 0).kind, ImageFault::kSize);
  EXPECT_EQ(checkImage(4, 4, 11, "bgr8", 44).kind, ImageFault::kStep);
  EXPECT_EQ(checkImage(4, 4, 12, "bgr8", 47).kind, ImageFault::kData);
  EXPECT_EQ(checkImage(4, 4, 12, "bgr8", 48).kind, ImageFault::kNone);
  EXPECT_EQ(checkImage(4, 4, 4, "mono8", 16).kind, ImageFault::kNone);
}

// A side over INT_MAX with a matching data size would overflow cv::Mat's int sizes: sides are
// limited (a 4 GB message is not needed to show it: the check comes first).
TEST(ImageInput, RefusesSidesLargerThanTheLimit) {
  const std::uint32_t big = 0x80000001u;
  EXPECT_EQ(checkImage(big, 1, big, "mono8", big).kind, ImageFault::kSize);
  EXPECT_EQ(checkImage(1, ros_edge::kMaxImageSide + 1, 3, "bgr8", 3u * (ros_edge::kMaxImageSide + 1)).kind,
            ImageFault::kSize);
  EXPECT_EQ(checkImage(ros_edge::kMaxImageSide, 1, 3 * ros_edge::kMaxImageSide, "bgr8",
                       3 * ros_edge::kMaxImageSide).kind,
            ImageFault::kNone);
}

TEST(ImageInput, ConvertsRgbSharesBgrAndMonoHonoursStep) {
  std::vector<std::uint8_t> rgb = {1, 2, 3, 4, 5, 6, 99, 99,  // 2 px + 2 bytes of padding per row
                                   7, 8, 9, 10, 11, 12, 99, 99};
  const cv::Mat bgr = imageToMat(2, 2, 8, "rgb8", rgb.data(), rgb.size());
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(1, 1), cv::Vec3b(12, 11, 10));
  const cv::Mat shared = imageToMat(2, 2, 8, "bgr8", rgb.data(), rgb.size());
  EXPECT_EQ(shared.data, rgb.data());
  EXPECT_EQ(shared.at<cv::Vec3b>(1, 0), cv::Vec3b(7, 8, 9));
  const cv::Mat mono = imageToMat(3, 2, 8, "mono8", rgb.data(), rgb.size());
  EXPECT_EQ(mono.type(), CV_8UC1);
  EXPECT_EQ(mono.at<std::uint8_t>(1, 2), 9);
  EXPECT_THROW(imageToMat(2, 2, 8, "rgb8", rgb.data(), rgb.size() - 1), Error);
}

// Found while reading the scenario parser for its fuzz target: the [x, y, z] form of a path point
// and head.look_at took .nan and .inf, which the map form already refused.
TEST(ScenarioParser, RefusesNonFinitePointsInEveryForm) {
  const std::string ok = "objects:\n  - {object: hand, path: {points: [[0.1, 0.2]]}}\n";
  EXPECT_NO_THROW(sim::parseScenario(ok, "ok", catalogue()));
  for (const char* bad : {"objects:\n  - {object: hand, path: {points: [[.nan, 0.2]]}}\n",
                          "objects:\n  - {object: hand, path: {points: [[0.1, 0.2, .inf]]}}\n",
                          "objects:\n  - {object: hand, path: {points: [{x: .nan}]}}\n",
                          "head: {look_at: [0, .nan, 0]}\nobjects: []\n"})
    EXPECT_THROW(sim::parseScenario(bad, "bad", catalogue()), Error) << bad;
}

// Found by fuzz_params: a key that is a map or a list threw YAML::TypedBadConversion out of parseParams.
TEST(ParamsParser, KeysThatAreNotScalarsAreAnError) {
  for (const char* bad : {"{{}}", "{[1, 2]: 3}", "features: {{a: 1}: 2}", "? [x]\n: 1\n"})
    EXPECT_THROW(parseParams(bad, "bad.yaml"), Error) << bad;
}

// What fuzz_memory does with an input that is not a whole memory file: the payload in a correct
// header (magic bytes, this build's version, its length) and CRC32, so that it reaches the parser.
std::vector<char> wrapMemoryPayload(const std::vector<char>& payload) {
  std::vector<char> f = {'N', 'D', 'Y', 'N', 'M', 'E', 'M', '\0'};
  const std::uint32_t version = Memory::kFileVersion;
  const std::uint64_t n = payload.size();
  f.insert(f.end(), reinterpret_cast<const char*>(&version), reinterpret_cast<const char*>(&version) + 4);
  f.insert(f.end(), reinterpret_cast<const char*>(&n), reinterpret_cast<const char*>(&n) + 8);
  f.insert(f.end(), payload.begin(), payload.end());
  const std::uint32_t c = static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(f.data()), static_cast<uInt>(f.size())));
  f.insert(f.end(), reinterpret_cast<const char*>(&c), reinterpret_cast<const char*>(&c) + 4);
  return f;
}

std::vector<char> readInput(const std::string& name) {
  std::ifstream in(std::string(NEURODYN_SOURCE_DIR) + "/test/fuzz/" + name, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// This process's address space now [bytes] (VmSize), 0 if unknown.
std::size_t addressSpace() {
  std::ifstream in("/proc/self/status");
  std::string key;
  std::size_t kb = 0;
  while (in >> key)
    if (key == "VmSize:" && in >> kb) return kb * 1024;
  return 0;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;  // its shadow memory needs more address space than any limit here
#else
constexpr bool kAddressSanitizer = false;
#endif

// In a death test's child: loads `file` with the address space limited to 256 MB more than now;
// exits 0 when the loader refuses it with an Error, 2 on std::bad_alloc, 1 when it loads.
[[noreturn]] void loadWithLittleMemory(const std::vector<char>& file) {
  const rlim_t limit = addressSpace() + (256u << 20);
  const rlimit lim{limit, limit};
  setrlimit(RLIMIT_AS, &lim);
  try {
    Memory m{Params()};
    m.loadBytes(file, "regression_view_count");
  } catch (const Error&) {
    std::_Exit(0);
  } catch (...) {
    std::_Exit(2);  // std::bad_alloc: it tried to reserve the announced views
  }
  std::_Exit(1);
}

// 59 bytes announcing 8.4 million views (under the limit of 10 million): the loader reserved room for
// all of them, 3 GB, before reading the first (libFuzzer: out-of-memory). It must refuse the file
// with an Error, and do so in a process that may not grow by more than 256 MB.
TEST(MemoryParser, AViewCountThePayloadCannotHoldIsRefusedInLittleMemory) {
  const std::vector<char> file = wrapMemoryPayload(readInput("memory/regression_view_count"));
  ASSERT_GT(file.size(), 59u);
  Memory memory{Params()};
  EXPECT_THROW(memory.loadBytes(file, "regression_view_count"), Error);
  EXPECT_TRUE(memory.empty());
  if (kAddressSanitizer || addressSpace() == 0) GTEST_SKIP() << "no address-space limit under AddressSanitizer";
  ::testing::FLAGS_gtest_death_test_style = "threadsafe";
  EXPECT_EXIT(loadWithLittleMemory(file), ::testing::ExitedWithCode(0), "");
}

}  // namespace
