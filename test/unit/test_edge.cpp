// The ROS edge's ROS-free helpers: file names kept inside the memory folder, the reported state.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "neurodyn/core/error.h"
#include "neurodyn/ros/memory_folder.h"
#include "neurodyn/ros/recognition_state.h"

using namespace neurodyn;
namespace fs = std::filesystem;

namespace {

struct TempFolder {
  TempFolder() {
    char tmpl[] = "/tmp/neurodyn_edge_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempFolder() { fs::remove_all(path); }
  std::string path;
};

Estimate estimate(bool decided, bool peaks, const char* label = "cup") {
  Estimate e;
  e.decided = decided;
  e.shift_peak = e.rotation_peak = peaks || decided;
  e.label = label;
  return e;
}

}  // namespace

TEST(MemoryFolder, AcceptsNamesInside) {
  TempFolder dir;
  EXPECT_EQ(resolveInFolder(dir.path, "a.ndm"), fs::weakly_canonical(dir.path + "/a.ndm").string());
  EXPECT_NO_THROW(resolveInFolder(dir.path, "sub/b.ndm"));
  EXPECT_NO_THROW(resolveInFolder(dir.path, "./c.ndm"));
}

TEST(MemoryFolder, RefusesNamesThatLeave) {
  TempFolder dir;
  for (const char* name : {"", "/etc/passwd", "../x.ndm", "sub/../../x.ndm", "..", ".", "sub/.."})
    EXPECT_THROW(resolveInFolder(dir.path, name), Error) << "'" << name << "'";
  // A symbolic link inside the folder that points out of it.
  fs::create_directory_symlink("/tmp", dir.path + "/out");
  EXPECT_THROW(resolveInFolder(dir.path, "out/x.ndm"), Error);
}

TEST(MemoryFolder, SetsAFileAside) {
  TempFolder dir;
  const std::string file = dir.path + "/memory.ndm";
  std::ofstream(file) << "garbage";
  const std::string aside = setAside(file);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::exists(aside));
  EXPECT_EQ(aside.rfind(file + ".corrupt-", 0), 0u) << aside;
  EXPECT_THROW(setAside(file), Error) << "nothing left to move";
}

TEST(StateTracker, FollowsTheEstimate) {
  StateTracker t(2);
  EXPECT_EQ(t.update(estimate(false, false)), RecognitionState::kSearching);
  EXPECT_EQ(t.update(estimate(false, true)), RecognitionState::kDeciding);
  EXPECT_EQ(t.update(estimate(true, true)), RecognitionState::kRecognized);
  // Up to lost_after_frames undecided frames report what the fields hold, then LOST.
  EXPECT_EQ(t.update(estimate(false, true, "other")), RecognitionState::kDeciding);
  EXPECT_EQ(t.update(estimate(false, false, "other")), RecognitionState::kSearching);
  EXPECT_EQ(t.update(estimate(false, true, "other")), RecognitionState::kLost);
  EXPECT_EQ(t.update(estimate(false, true, "other")), RecognitionState::kLost) << "LOST stays";
  EXPECT_EQ(t.lastDecision().label, "cup");
  EXPECT_EQ(t.update(estimate(true, true, "cup")), RecognitionState::kRecognized);
  t.reset();
  EXPECT_EQ(t.state(), RecognitionState::kSearching);
  EXPECT_FALSE(t.everRecognized());
}

TEST(StateTracker, TimeoutLosesOnlyWhatWasRecognized) {
  StateTracker t(10);
  t.update(estimate(false, true));
  EXPECT_EQ(t.timeout(), RecognitionState::kDeciding) << "nothing was recognised";
  t.update(estimate(true, true));
  EXPECT_EQ(t.timeout(), RecognitionState::kLost);
  EXPECT_STREQ(stateName(t.state()), "LOST");
}
