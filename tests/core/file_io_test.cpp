#include "graspkit/core/file_io.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "graspkit/core/error.h"

namespace graspkit {
namespace {
namespace fs = std::filesystem;

class FileIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("graspkit-fileio-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  int FilesIn() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(FileIo, WriteThenReadBack) {
  const fs::path f = dir_ / "a.txt";
  WriteFileAtomic(f, std::string("one\0two", 7));
  EXPECT_EQ(ReadFileToString(f), std::string("one\0two", 7));
  WriteFileAtomic(f, "replaced");
  EXPECT_EQ(ReadFileToString(f), "replaced");
  EXPECT_EQ(FilesIn(), 1);  // no temporary file left behind
}

TEST_F(FileIo, FailedWriterKeepsTheOldFileAndLeavesNoTemporary) {
  const fs::path f = dir_ / "keep.txt";
  WriteFileAtomic(f, "old");
  EXPECT_THROW(WriteFileAtomic(f,
                               [](const fs::path& tmp) {
                                 std::ofstream(tmp) << "half";
                                 throw std::runtime_error("writer failed");
                               }),
               std::runtime_error);
  EXPECT_EQ(ReadFileToString(f), "old");
  EXPECT_EQ(FilesIn(), 1);
}

TEST_F(FileIo, MissingFolderNamesThePath) {
  const fs::path f = dir_ / "no" / "such" / "x.txt";
  try {
    WriteFileAtomic(f, "x");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadFileToString(dir_ / "missing.txt"), DataError);
  EXPECT_THROW(ReadFileToString(dir_), DataError);
}

TEST_F(FileIo, WritableOutputFileNeedsItsFolder) {
  EXPECT_NO_THROW(CheckWritableOutputFile(dir_ / "model.pt"));
  try {
    CheckWritableOutputFile(dir_ / "no" / "model.pt");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CheckWritableOutputFile(dir_), DataError);  // a folder, not a file
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into any folder";
  const fs::path locked = dir_ / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  try {
    CheckWritableOutputFile(locked / "model.pt");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("is not writable"), std::string::npos) << e.what();
  }
  fs::permissions(locked, fs::perms::owner_all);
}

// The pid of a process that has exited and been reaped: no process has it (until reused).
pid_t DeadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST_F(FileIo, TemporaryNameCarriesTheWritersPid) {
  const fs::path f = dir_ / "m.pt";
  std::string seen;
  WriteFileAtomic(f, [&](const fs::path& tmp) {
    seen = tmp.filename().string();
    std::ofstream(tmp) << "x";
  });
  const std::string prefix = "m.pt.tmp-" + std::to_string(::getpid()) + "-";
  EXPECT_EQ(seen.rfind(prefix, 0), 0u) << seen;
}

TEST_F(FileIo, StaleTemporariesOfDeadWritersAreRemoved) {
  const fs::path f = dir_ / "m.pt";
  const pid_t dead = DeadPid();
  const fs::path stale = dir_ / ("m.pt.tmp-" + std::to_string(dead) + "-12345");
  const fs::path live = dir_ / ("m.pt.tmp-" + std::to_string(::getpid()) + "-678");  // a writer at work
  const fs::path old_form = dir_ / "m.pt.tmp-3141592653";                            // before the pid
  const fs::path recent_old_form = dir_ / "m.pt.tmp-2718281828";
  const fs::path other = dir_ / ("n.pt.tmp-" + std::to_string(dead) + "-1");         // another file's
  const fs::path unrelated = dir_ / "m.pt.tmp-notes";
  for (const fs::path& p : {stale, live, old_form, recent_old_form, other, unrelated}) std::ofstream(p) << "half";
  fs::last_write_time(old_form, fs::file_time_type::clock::now() - std::chrono::hours(1));
  EXPECT_EQ(RemoveStaleTemporaries(f), 2);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(old_form));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(recent_old_form));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(unrelated));
  // A missing folder, or a bare file name: nothing to do, no exception.
  EXPECT_EQ(RemoveStaleTemporaries(dir_ / "no" / "such" / "m.pt"), 0);
  EXPECT_NO_THROW(RemoveStaleTemporaries("graspkit-no-such-file.pt"));
}

}  // namespace
}  // namespace graspkit
