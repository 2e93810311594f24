#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "neurodyn/core/error.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/receptive_field.h"
#include "test_util.h"

using namespace neurodyn;
namespace fs = std::filesystem;

namespace {

class MemoryFile : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("neurodyn_memory_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  Memory learned() const {
    Memory m;
    m.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {40, 60, 220}, {200, 160, 30}),
            "mug", {63.5, 63.5});
    m.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {200, 60, 20}, {20, 200, 30}, 1),
            "ball", {63.5, 63.5}, 12.5);
    m.learn(neurodyn_test::syntheticObject({128, 128}, {60, 70}, 30, {40, 60, 220}, {200, 160, 30}),
            "mug", {60, 70}, 30);
    return m;
  }

  static std::vector<char> bytes(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void write(const std::string& p, const std::vector<char>& b) {
    std::ofstream out(p, std::ios::binary);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
  static std::string loadError(const std::string& p) {
    Memory m;
    try {
      m.load(p);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

}  // namespace

TEST_F(MemoryFile, SaveLoadRoundTripIsExact) {
  const Memory a = learned();
  a.save(path("m.ndm"));
  Memory b;
  b.load(path("m.ndm"));
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const View &x = a.views()[i], &y = b.views()[i];
    EXPECT_EQ(x.label, y.label);
    EXPECT_EQ(x.centre, y.centre);
    EXPECT_EQ(x.angle_deg, y.angle_deg);
    for (int c = 0; c < kHistogramChannels; ++c) EXPECT_EQ(x.hist[c], y.hist[c]);
    EXPECT_EQ(cv::norm(x.shape, y.shape, cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(b.labels(), (std::vector<std::string>{"ball", "mug"}));
  // Saving what was loaded reproduces the file byte for byte.
  b.save(path("again.ndm"));
  EXPECT_EQ(bytes(path("m.ndm")), bytes(path("again.ndm")));
}

TEST_F(MemoryFile, EmptyMemoryRoundTrips) {
  Memory().save(path("empty.ndm"));
  Memory m = learned();
  m.load(path("empty.ndm"));
  EXPECT_TRUE(m.empty());
}

TEST_F(MemoryFile, SaveLeavesNoTemporaryFileAndReplacesThePrevious) {
  learned().save(path("m.ndm"));
  Memory one;
  one.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {40, 60, 220}, {200, 160, 30}),
            "only", {63.5, 63.5});
  one.save(path("m.ndm"));
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  Memory b;
  b.load(path("m.ndm"));
  EXPECT_EQ(b.size(), 1u);
}

TEST_F(MemoryFile, TruncatedFileIsRefused) {
  learned().save(path("m.ndm"));
  auto b = bytes(path("m.ndm"));
  for (std::size_t keep : {b.size() - 1, b.size() / 2, std::size_t(30), std::size_t(10)}) {
    write(path("t.ndm"), std::vector<char>(b.begin(), b.begin() + keep));
    const std::string e = loadError(path("t.ndm"));
    EXPECT_NE(e.find("truncated"), std::string::npos) << keep << ": " << e;
    EXPECT_NE(e.find(path("t.ndm")), std::string::npos) << e;
  }
}

TEST_F(MemoryFile, BitFlipIsRefusedAnywhere) {
  learned().save(path("m.ndm"));
  const auto b = bytes(path("m.ndm"));
  for (std::size_t at : {std::size_t(9), std::size_t(25), b.size() / 3, b.size() - 10, b.size() - 2}) {
    auto c = b;
    c[at] ^= 0x10;
    write(path("f.ndm"), c);
    const std::string e = loadError(path("f.ndm"));
    EXPECT_FALSE(e.empty()) << "flip at " << at << " was accepted";
    EXPECT_NE(e.find(path("f.ndm")), std::string::npos) << e;
  }
  auto c = b;
  c[b.size() / 2] ^= 0x01;
  write(path("f.ndm"), c);
  EXPECT_NE(loadError(path("f.ndm")).find("checksum"), std::string::npos);
}

TEST_F(MemoryFile, ForeignMissingAndOtherLayoutAreRefused) {
  write(path("x.png"), {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'});
  EXPECT_NE(loadError(path("x.png")).find("not a neurodyn memory file"), std::string::npos);
  EXPECT_NE(loadError(path("missing.ndm")).find("cannot open"), std::string::npos);

  learned().save(path("m.ndm"));
  Params other;
  other.histograms.hue_bins = 8;
  Memory m(other);
  try {
    m.load(path("m.ndm"));
    FAIL() << "a memory of another layout was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hue_bins"), std::string::npos) << e.what();
  }
}

TEST_F(MemoryFile, AFailedLoadKeepsWhatWasLearned) {
  Memory m = learned();
  write(path("bad.ndm"), {'N', 'D', 'Y', 'N', 'M', 'E', 'M', '\0', 1, 0});
  EXPECT_THROW(m.load(path("bad.ndm")), Error);
  EXPECT_EQ(m.size(), 3u);
}

TEST_F(MemoryFile, SaveIntoAMissingFolderFailsClearly) {
  const Memory m = learned();
  try {
    m.save(path("no/such/folder/m.ndm"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.ndm"), std::string::npos);
  }
}

TEST(Memory, LearnValidatesItsArguments) {
  Memory m;
  const cv::Mat img = neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {40, 60, 220}, {200, 160, 30});
  EXPECT_THROW(m.learn(img, "", {63, 63}), Error);
  EXPECT_THROW(m.learn(img, "x", {200, 63}), Error);
  EXPECT_THROW(m.learn(img, "x", {std::nan(""), 63}), Error);
  EXPECT_THROW(m.learn(cv::Mat(), "x", {0, 0}), Error);
  EXPECT_THROW(m.learn(cv::Mat(64, 64, CV_16UC1, cv::Scalar(0)), "x", {3, 3}), Error);
  // From feature maps: the same checks, and empty maps.
  const FeatureMaps maps = computeFeatures(img, FeatureParams());
  EXPECT_THROW(m.learn(maps, "", {63, 63}), Error);
  EXPECT_THROW(m.learn(maps, "x", {200, 63}), Error);
  EXPECT_THROW(m.learn(maps, "x", {63, 63}, std::nan("")), Error);
  EXPECT_THROW(m.learn(FeatureMaps(), "x", {0, 0}), Error);
  EXPECT_TRUE(m.empty());
  // Learned from the image or from its maps: the same view.
  const View& a = m.learn(img, "a", {63.5, 63.5}, 5.0);
  const std::vector<float> hue_a = a.hist[kHue];
  const View& b = m.learn(maps, "b", {63.5, 63.5}, 5.0);
  EXPECT_EQ(b.hist[kHue], hue_a);
  EXPECT_EQ(cv::norm(m.views()[0].shape, m.views()[1].shape, cv::NORM_INF), 0.0);
}

TEST(Memory, LearnKeepsTheSymmetryAndHeightItIsGiven) {
  Memory m;
  const cv::Mat img = neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {40, 60, 220}, {200, 160, 30});
  const View& plain = m.learn(img, "box", {63.5, 63.5});
  EXPECT_EQ(plain.symmetry, 1);
  EXPECT_TRUE(std::isnan(plain.height_m));
  const View& can = m.learn(img, "can", {63.5, 63.5}, 10.0, 0, 0.06);
  EXPECT_EQ(can.symmetry, 0);
  EXPECT_DOUBLE_EQ(can.height_m, 0.06);
  EXPECT_DOUBLE_EQ(can.angle_deg, 10.0);
  // Learned in one call or learned and then set: the same view.
  Memory two;
  two.learn(img, "can", {63.5, 63.5}, 10.0);
  View set = two.views()[0];
  set.symmetry = 0;
  set.height_m = 0.06;
  EXPECT_EQ(cv::norm(set.shape, m.views()[1].shape, cv::NORM_INF), 0.0);
  EXPECT_EQ(set.hist[kHue], m.views()[1].hist[kHue]);
  EXPECT_THROW(m.learn(img, "x", {63.5, 63.5}, 0.0, -1), Error);
  EXPECT_THROW(m.learn(img, "x", {63.5, 63.5}, 0.0, 1, INFINITY), Error);
  EXPECT_EQ(m.size(), 2u);
}

TEST(Memory, SeveralViewsPerObjectAndForget) {
  Memory m;
  const cv::Mat img = neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {40, 60, 220}, {200, 160, 30});
  const auto r0 = m.revision();
  m.learn(img, "a", {63.5, 63.5});
  m.learn(img, "a", {60, 60}, 90);
  m.learn(img, "b", {63.5, 63.5});
  EXPECT_GT(m.revision(), r0);
  EXPECT_EQ(m.size(), 3u);
  EXPECT_EQ(m.views()[0].hist[kHue].size(), std::size_t(channelBins(kHue, Params().histograms)));
  EXPECT_EQ(m.views()[0].shape.rows, 15);
  EXPECT_EQ(m.forget("a"), 2u);
  EXPECT_EQ(m.forget("nobody"), 0u);
  EXPECT_EQ(m.labels(), std::vector<std::string>{"b"});
}

TEST_F(MemoryFile, SeveralExtentsRoundTripAndAreCheckedOnLoad) {
  Params p;
  p.histograms.rf_sigmas = {8.0, 16.0, 24.0};
  Memory a(p);
  a.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, {40, 60, 220}, {200, 160, 30}), "mug",
          {63.5, 63.5});
  EXPECT_EQ(a.views()[0].hist[kY].size(), std::size_t(3 * p.histograms.orientation_bins));
  a.save(path("m.ndm"));
  Memory b(p);
  b.load(path("m.ndm"));
  EXPECT_EQ(b.views()[0].hist[kY], a.views()[0].hist[kY]);
  Memory c;  // default extents
  try {
    c.load(path("m.ndm"));
    FAIL() << "a memory of other extents was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rf_sigmas"), std::string::npos) << e.what();
  }
}

TEST_F(MemoryFile, TheColourLayoutRoundTripsAndIsCheckedOnAdd) {
  const Memory a = learned();
  for (const View& v : a.views()) {
    ASSERT_TRUE(v.hasLayout());
    for (const cv::Mat1f& m : v.layout) EXPECT_EQ(m.size(), v.shape.size());
  }
  a.save(path("layout.ndm"));
  Memory b;
  b.load(path("layout.ndm"));
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(cv::norm(a.views()[i].layout[c], b.views()[i].layout[c], cv::NORM_INF), 0.0);
  // A view without a layout (a memory of before it was kept) is accepted; a wrong one is not.
  View none = a.views()[0];
  for (auto& m : none.layout) m.release();
  EXPECT_NO_THROW(b.add(none));
  View wrong = a.views()[0];
  wrong.layout[1](0, 0) = 1.5f;
  EXPECT_THROW(b.add(wrong), Error);
  wrong = a.views()[0];
  wrong.layout[2] = cv::Mat1f(3, 3, 0.5f);
  EXPECT_THROW(b.add(wrong), Error);
}
