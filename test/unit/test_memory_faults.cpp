// A save that fails part-way (disk full, folder not writable) leaves the previous memory
// file intact and loadable, and no temporary file behind. The failing save runs in a forked child
// (a file size limit, or another user), so the limit never touches the test process itself.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>

#include "neurodyn/core/error.h"
#include "neurodyn/core/memory.h"
#include "test_util.h"

using namespace neurodyn;
namespace fs = std::filesystem;

namespace {

class MemoryFaults : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("neurodyn_faults_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = (dir_ / "memory.ndynmem").string();
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  static void learn(Memory& m, int n) {
    for (int i = 0; i < n; ++i)
      m.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 10.0 * i, {40, 60, 220}, {200, 160, 30}, i % 3),
              "object" + std::to_string(i), {63.5, 63.5}, 10.0 * i);
  }
  /// Runs `body` in a child; its exit status: 0 when the save threw neurodyn::Error, 1 when it did
  /// not, 2 for anything else.
  static int inChild(const std::function<void()>& body) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      int code = 2;
      try {
        body();
        code = 1;
      } catch (const Error&) {
        code = 0;
      } catch (...) {
      }
      ::_exit(code);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
  }
  std::size_t filesInFolder() const {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) (void)e, ++n;
    return n;
  }
  /// The previous file is there, loads, and holds the `views` it held.
  void expectPreviousIntact(std::size_t views) {
    Memory back;
    ASSERT_NO_THROW(back.load(file_));
    EXPECT_EQ(back.size(), views);
    EXPECT_EQ(filesInFolder(), 1u) << "a temporary file was left behind";
  }
  fs::path dir_;
  std::string file_;
};

// The disk fills during the save: a file size limit (RLIMIT_FSIZE) below the new file's size makes
// write() fail with EFBIG half-way, as ENOSPC would.
TEST_F(MemoryFaults, DiskFullDuringSaveKeepsThePreviousFile) {
  Memory m;
  learn(m, 2);
  m.save(file_);
  const auto previous = fs::file_size(file_);
  learn(m, 4);
  const int rc = inChild([&] {
    ::signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG instead of the signal killing us
    const rlim_t limit = static_cast<rlim_t>(previous + 100);
    const struct rlimit r = {limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &r);
    m.save(file_);
  });
  EXPECT_EQ(rc, 0) << "the save on a full disk did not fail with neurodyn::Error";
  expectPreviousIntact(2);
  // Once there is room again, the same memory saves.
  ASSERT_NO_THROW(m.save(file_));
  Memory back;
  back.load(file_);
  EXPECT_EQ(back.size(), 6u);
}

// The folder is not writable: as an ordinary user by its mode; as root (CI may be root, and root
// ignores modes) by saving from a child that has become the unprivileged user nobody.
TEST_F(MemoryFaults, ReadOnlyFolderKeepsThePreviousFile) {
  Memory m;
  learn(m, 2);
  m.save(file_);
  learn(m, 1);
  const bool root = ::geteuid() == 0;
  if (!root) fs::permissions(dir_, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                             fs::perm_options::remove);
  const int rc = inChild([&] {
    if (root && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    m.save(file_);
  });
  fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
  ASSERT_NE(rc, 3) << "could not become user nobody";
  EXPECT_EQ(rc, 0) << "the save into a read-only folder did not fail with neurodyn::Error";
  expectPreviousIntact(2);
}

// A save killed before its rename leaves "<file>.tmp.<pid>"; the next save removes it (its process
// is gone), so crashes do not fill the folder.
TEST_F(MemoryFaults, TemporaryOfAKilledSaveIsRemovedByTheNextSave) {
  Memory m;
  learn(m, 1);
  m.save(file_);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::pause();
    ::_exit(0);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  const std::string stale = file_ + ".tmp." + std::to_string(pid);
  { std::FILE* f = std::fopen(stale.c_str(), "w"); ASSERT_NE(f, nullptr); std::fputs("half", f); std::fclose(f); }
  const std::string live = file_ + ".tmp." + std::to_string(::getppid());  // a process that runs
  { std::FILE* f = std::fopen(live.c_str(), "w"); ASSERT_NE(f, nullptr); std::fclose(f); }
  m.save(file_);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live)) << "a temporary of a running process was removed";
  fs::remove(live);
  expectPreviousIntact(1);
}

}  // namespace
