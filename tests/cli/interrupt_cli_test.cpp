// graspkit train under Ctrl-C, train's checks before any work, and damaged checkpoints, from the
// command line (issue 14 rows 4, 6, 7, 13, 22). Tiny synthetic folder, no shared data needed.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/child_process.h"
#include "cli/cli_util.h"
#include "graspkit/core/file_io.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

const std::string kTinyModel =
    " --width 0.125 --channels 16 --head-hidden 16 --input 64x64 --batch 2 --threads 1 --seed 3";

bool BuiltWithNets() { return RunGraspkit("train --print-config").out.find("\"model\"") != std::string::npos; }

std::vector<std::string> Words(const std::string& s) {
  std::vector<std::string> out;
  std::string w;
  for (const char c : s + " ") {
    if (c != ' ') {
      w += c;
    } else if (!w.empty()) {
      out.push_back(w);
      w.clear();
    }
  }
  return out;
}

class TrainCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!BuiltWithNets()) GTEST_SKIP() << "graspkit built without GRASPKIT_WITH_NETS";
    for (int id = 100; id < 104; ++id) WriteSample(dir_.path(), id, true);
  }
  TempDir dir_;
};

// Row 22: Ctrl-C stops at the next iteration, writes the checkpoint, says where, exits 130; the
// run then resumes from it.
TEST_F(TrainCli, InterruptWritesACheckpointThatResumes) {
  const std::string ckpt = (dir_.path() / "t.pt").string();
  std::vector<std::string> args{"train", "--data", dir_.path().string(), "-o", ckpt, "--epochs", "20",
                                "--checkpoint-every", "0"};
  for (const std::string& w : Words(kTinyModel)) args.push_back(w);
  ChildProcess train(GRASPKIT_LAB_EXE, args);
  ASSERT_GT(train.pid(), 0);
  ASSERT_TRUE(train.WaitForStderr("training on ", 120)) << train.err();
  ::kill(train.pid(), SIGINT);
  const int status = train.Wait();
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ": "
                                 << train.err();
  EXPECT_EQ(WEXITSTATUS(status), 130) << train.err();
  const std::string message = "graspkit-lab: interrupted: checkpoint written to " + ckpt + " (resume with --resume)\n";
  ASSERT_GE(train.err().size(), message.size());
  EXPECT_EQ(train.err().substr(train.err().size() - message.size()), message) << train.err();
  ASSERT_TRUE(std::filesystem::exists(ckpt));

  // The checkpoint loads and the run goes on from it to the end.
  const RunResult r = RunLab("train --data " + Quote(dir_.path().string()) + " -o " + Quote(ckpt) + kTinyModel +
                                  " --epochs 20 --resume --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.json()["finished"].get<bool>());
  EXPECT_EQ(r.json()["epochs_completed"], 20);
  EXPECT_EQ(r.json()["steps"], 40);
}

// Row 13: an output that cannot be written fails before any work, naming it (not its temp file).
TEST_F(TrainCli, UnwritableOutputIsCheckedUpFront) {
  // --data names a missing folder: the output is checked first.
  const std::string data = " --data " + Quote((dir_.path() / "no-such-data").string());
  std::ofstream(dir_.path() / "file") << "x";
  const std::string under_file = (dir_.path() / "file" / "t.pt").string();
  ExpectOneLineError(RunGraspkit("train" + data + " -o " + Quote(under_file)), 1, "cannot write " + under_file);
  ExpectOneLineError(RunGraspkit("train" + data + " -o " + Quote(dir_.path().string())), 1, "it is a folder");

  const std::filesystem::path ro = dir_.path() / "read-only";
  std::filesystem::create_directories(ro);
  ::chmod(ro.c_str(), 0555);
  if (::access(ro.c_str(), W_OK) == 0) {
    ::chmod(ro.c_str(), 0755);
    GTEST_SKIP() << "running as root: a 0555 folder is writable";
  }
  const std::string out = (ro / "t.pt").string();
  const RunResult r = RunGraspkit("train" + data + " -o " + Quote(out));
  ::chmod(ro.c_str(), 0755);
  ExpectOneLineError(r, 1, "cannot write " + out + ": the folder " + ro.string() + " is not writable");
  EXPECT_EQ(r.err.find(".tmp-"), std::string::npos) << r.err;
}

// Rows 6 and 7: a given bad architecture value is a usage error, not the preset in silence. The
// flag's own check or ModelConfig::Validate may catch it: the line names the flag or the field.
void ExpectUsageErrorNaming(const RunResult& r, const std::string& flag, const std::string& field) {
  ExpectOneLineError(r, 2, "");
  EXPECT_TRUE(r.err.find(flag) != std::string::npos || r.err.find(field) != std::string::npos) << r.err;
}

TEST_F(TrainCli, BadArchitectureValuesAreUsageErrors) {
  const std::string base = "train -q --data " + Quote(dir_.path().string()) + " -o " +
                           Quote((dir_.path() / "t.pt").string()) + " ";
  for (const char* v : {"0", "-1", "nan"}) {
    ExpectUsageErrorNaming(RunLab(base + "--width " + v), "--width", "backbone_width");
  }
  ExpectUsageErrorNaming(RunLab(base + "--channels 0"), "--channels", "pyramid_channels");
  ExpectUsageErrorNaming(RunLab(base + "--channels 100000000"), "--channels", "pyramid_channels");
  ExpectUsageErrorNaming(RunLab(base + "--head-hidden 0"), "--head-hidden", "head_hidden");
  ExpectOneLineError(RunLab(base + "--input 160000x128000"), 2,
                     "input_width: expected a multiple of 16 in [64, 4096], got 160000");
  ExpectOneLineError(RunLab(base + "--input 320x100000"), 2, "input_height");
  ExpectUsageErrorNaming(RunLab(base + "--monitor-images -3" + kTinyModel), "monitor", "-3");
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "t.pt"));
}

// Row 4: the shipped model with 4 KB of flipped bytes is a corrupt checkpoint, not 0 grasps.
TEST_F(TrainCli, FlippedBytesInTheModelAreOneLineError) {
  const std::filesystem::path shipped = std::filesystem::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt";
  if (!std::filesystem::exists(shipped)) GTEST_SKIP() << "no " << shipped;
  std::string bytes = ReadFileToString(shipped);
  for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 4096; ++i) bytes[i] = static_cast<char>(bytes[i] ^ 0x5A);
  const std::string bad = (dir_.path() / "default.pt").string();
  std::ofstream(bad, std::ios::binary) << bytes;
  const std::string image = Quote((dir_.path() / "pcd0100r.png").string());
  ExpectOneLineError(RunGraspkit("detect " + image + " --model " + Quote(bad)), 1, bad + ": corrupt checkpoint (entry ");
  ExpectOneLineError(RunGraspkit("eval -q --data " + Quote(dir_.path().string()) + " --model " + Quote(bad)), 1,
                     "fails its CRC check");
}

}  // namespace
}  // namespace graspkit::test
