#include "graspkit/core/file_io.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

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

}  // namespace
}  // namespace graspkit
