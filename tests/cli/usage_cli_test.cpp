// The command line's shared checks (apps/graspkit/io.cpp): numbers, thread counts, seeds, and
// outputs checked before any work. Each case is one row of the reliability issue.
#include <fstream>

#include <gtest/gtest.h>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;

bool BuiltWithNets() { return RunGraspkit("train --print-config").out.find("\"model\"") != std::string::npos; }
bool BuiltWithSim() { return RunGraspkit("--help").out.find("not in this build") == std::string::npos; }

class UsageCli : public ::testing::Test {
 protected:
  void SetUp() override { WriteSample(dir_.path(), 100, true); }
  std::string Rgb() const { return Quote(dir_.path() / "pcd0100r.png"); }
  std::string Labels() const { return Quote(dir_.path() / "pcd0100cpos.txt"); }
  std::string Data() const { return " --data " + Quote(dir_.path()); }
  TempDir dir_;
};

// Row 3: a thread count is an integer in [1, 256]; 100000 used to start thousands of threads.
TEST_F(UsageCli, ThreadCountsHaveOneRange) {
  if (!BuiltWithNets()) GTEST_SKIP() << "built without the detector";
  const std::string range = "must be an integer in [1, 256], got 100000";
  ExpectOneLineError(RunGraspkit("detect " + Rgb() + " --threads 100000"), 2, "--threads: " + range);
  ExpectOneLineError(RunLab("eval" + Data() + " --eval-threads 100000"), 2, "--eval-threads: " + range);
  ExpectOneLineError(RunLab("bench detect --threads 100000"), 2, "--threads: " + range);
  ExpectOneLineError(RunGraspkit("train" + Data() + " --threads 100000"), 2, "--threads: " + range);
  ExpectOneLineError(RunGraspkit("detect " + Rgb() + " --threads 0"), 2, "--threads: must be an integer in [1, 256], got 0");
  ExpectOneLineError(RunGraspkit("detect " + Rgb() + " --threads 2.5"), 2, "got 2.5");
  if (BuiltWithSim()) {
    ExpectOneLineError(RunGraspkit("sim trials --detector default --threads 100000"), 2, "--threads: " + range);
  }
}

// Row 15: a negative seed is refused, not wrapped to 2^64 - 1.
TEST_F(UsageCli, NegativeSeedsAreRefused) {
  const std::string message = "--seed: must be a non-negative integer, got -1";
  ExpectOneLineError(RunGraspkit("ik --pose '0.4 0.1 0.3 3.14 0 0' --seed -1"), 2, message);
  ExpectOneLineError(RunLab("bench ik --n 1 --seed -1"), 2, message);
  ExpectOneLineError(RunGraspkit("ik --pose '0.4 0.1 0.3 3.14 0 0' --seed 1.5"), 2, "non-negative integer, got 1.5");
  if (BuiltWithNets()) {
    ExpectOneLineError(RunLab("train" + Data() + " --seed -1"), 2, message);
    ExpectOneLineError(RunLab("eval" + Data() + " --folds 2 --seed -1"), 2, message);
  }
  if (BuiltWithSim()) {
    ExpectOneLineError(RunGraspkit("sim trials --seed -1"), 2, message);
    ExpectOneLineError(RunGraspkit("sim trials --seed 4294967296"), 2, "--seed: must be an integer in [0, 4294967295]");
  }
}

// The flags of 2026-12-22 name themselves and their range.
TEST_F(UsageCli, GridAndBackboneFlagsNameTheirRange) {
  if (BuiltWithNets()) {
    ExpectOneLineError(RunLab("train" + Data() + " --center-backbone 4"), 2,
                       "--center-backbone: expected 0 or 8 to 1024, got 4");
  }
  if (BuiltWithSim()) {
    ExpectOneLineError(RunGraspkit("sim render --object banana,hammer --columns 0 -o x.png"), 2,
                       "--columns: must be an integer in [1, 16], got 0");
  }
}

// Row 16: a value that is not a number is reported as such, not as "not in range".
TEST_F(UsageCli, NonNumbersAreNamed) {
  ExpectOneLineError(RunGraspkit("pose --grasp '1 2 3 4 5' --depth d --camera c --hand-eye h --window abc"), 2,
                     "--window: \"abc\" is not a number");
  ExpectOneLineError(RunLab("bench ik --n abc"), 2, "--n: \"abc\" is not a number");
  // The label files' rule (IsPlainDecimal): hex is not taken as a number on the command line either.
  ExpectOneLineError(RunLab("bench ik --tabu-radius 0x1"), 2, "--tabu-radius: must be a finite number in [0, 10], got 0x1");
  ExpectOneLineError(RunGraspkit("ik --pose '0x1 0.1 0.3 3.14 0 0'"), 2, "\"0x1\" is not a number");
  ExpectOneLineError(RunLab("bench ik --tabu-radius abc"), 2, "--tabu-radius: \"abc\" is not a number");
  ExpectOneLineError(RunGraspkit("draw " + Rgb() + " " + Labels() + " -o x.png --thickness 3x"), 2,
                     "--thickness: \"3x\" is not a number");
  ExpectOneLineError(RunGraspkit("pose --grasp '1 2 3 4 5' --depth d --camera c --hand-eye h --window 51"), 2,
                     "--window: must be an integer in [0, 50], got 51");
  if (BuiltWithNets()) {
    ExpectOneLineError(RunGraspkit("train" + Data() + " --epochs abc"), 2, "--epochs: \"abc\" is not a number");
    ExpectOneLineError(RunLab("train" + Data() + " --lr abc"), 2, "--lr: \"abc\" is not a number");
    ExpectOneLineError(RunLab("detect " + Rgb() + " --top abc"), 2, "--top: \"abc\" is not a number");
  }
}

// Row 17: nan and inf are refused by every floating option, naming it.
TEST_F(UsageCli, NonFiniteNumbersNameTheFlag) {
  ExpectOneLineError(RunGraspkit("demo --reference --tool-m nan"), 2,
                     "--tool-m: must be a finite number in [0, 0.5], got nan");
  ExpectOneLineError(RunGraspkit("demo --reference --tool-m 0.6"), 2,
                     "--tool-m: must be a finite number in [0, 0.5], got 0.6");
  ExpectOneLineError(RunLab("bench ik --kdl-budget-ms inf"), 2, "--kdl-budget-ms: must be a finite number > 0");
  ExpectOneLineError(RunLab("bench ik --tabu-radius nan"), 2, "--tabu-radius: must be a finite number in [0, 10]");
  if (BuiltWithNets()) {
    ExpectOneLineError(RunGraspkit("detect " + Rgb() + " --depth d --camera c --hand-eye h --robot ur5 --tool-m inf"),
                       2, "--tool-m: must be a finite number in [0, 0.5], got inf");
    ExpectOneLineError(RunLab("train" + Data() + " --lr nan"), 2, "--lr: must be a finite number, got nan");
    ExpectOneLineError(RunLab("train" + Data() + " --width inf"), 2, "--width: must be a finite number > 0");
    ExpectOneLineError(RunLab("train" + Data() + " --max-minutes inf"), 2, "--max-minutes: must be a finite number");
  }
  if (BuiltWithSim()) {
    ExpectOneLineError(RunGraspkit("sim render --object banana -o x.png --yaw nan"), 2,
                       "--yaw: must be a finite number, got nan");
    ExpectOneLineError(RunGraspkit("sim torque --object wrench --angle-error 0,inf"), 2,
                       "--angle-error: must be a finite number, got inf");
  }
}

// Row 18: without --folds the checkpoint fixes the architecture and nothing is trained, so
// architecture and training flags would be ignored: they are refused before any image loads.
TEST_F(UsageCli, EvalRefusesFlagsItWouldIgnore) {
  if (!BuiltWithNets()) GTEST_SKIP() << "built without the detector";
  ExpectOneLineError(RunLab("eval" + Data() + " --model M --backbone 34"), 2,
                     "--backbone: the model M fixes the architecture; architecture flags need --folds");
  ExpectOneLineError(RunLab("eval" + Data() + " --preset paper"), 2,
                     "--preset: the default model fixes the architecture");
  ExpectOneLineError(RunLab("eval" + Data() + " --model M --epochs 3"), 2,
                     "--epochs: the model M is only scored; training flags need --folds");
  ExpectOneLineError(RunLab("eval" + Data() + " --model M --folds 2"), 2, "--model excludes --folds");
}

// Row 19: an output that is not an image name is a command-line mistake (exit 2), found before
// any work.
TEST_F(UsageCli, ImageOutputsNeedAnImageExtension) {
  ExpectOneLineError(RunGraspkit("draw " + Rgb() + " " + Labels() + " -o " + Quote(dir_.path() / "out.txt")), 2,
                     "-o: " + (dir_.path() / "out.txt").string() + " is not an image file name");
  // Checked before the inputs are read: the missing image is not reached.
  ExpectOneLineError(RunGraspkit("draw none.png none.txt -o out.txt"), 2, "out.txt is not an image file name");
  const RunResult upper = RunGraspkit("draw " + Rgb() + " " + Labels() + " -o " + Quote(dir_.path() / "o.PNG"));
  EXPECT_EQ(upper.code, 0) << upper.err;
  if (BuiltWithNets()) {
    ExpectOneLineError(RunGraspkit("detect none.png -o out.txt"), 2, "-o: out.txt is not an image file name");
  }
  if (BuiltWithSim()) {
    ExpectOneLineError(RunGraspkit("sim render --object banana -o out.txt"), 2, "-o: out.txt is not an image file name");
  }
  EXPECT_FALSE(fs::exists("out.txt"));
}

// Row 21: one rule for every user-named output file: its folder must exist (no command creates
// it); folder-valued outputs are created.
TEST_F(UsageCli, OutputFilesNeedAnExistingFolder) {
  const fs::path nodir = dir_.path() / "nodir";
  const std::string missing = ": folder " + nodir.string() + " does not exist";
  ExpectOneLineError(RunGraspkit("dataset to-pred " + Quote(dir_.path()) + " -o " + Quote(nodir / "p.json")), 1,
                     "cannot write " + (nodir / "p.json").string() + missing);
  ExpectOneLineError(RunGraspkit("draw " + Rgb() + " " + Labels() + " -o " + Quote(nodir / "d.png")), 1,
                     "cannot write " + (nodir / "d.png").string() + missing);
  // Checked before the work: the missing inputs are not reached.
  ExpectOneLineError(RunGraspkit("draw none.png none.txt -o " + Quote(nodir / "d.png")), 1, missing);
  // A folder where the file should go.
  ExpectOneLineError(RunGraspkit("dataset to-pred " + Quote(dir_.path()) + " -o " + Quote(dir_.path())), 1,
                     "it is a folder");
  // A file where the folder should be.
  std::ofstream(dir_.path() / "file") << "x";
  ExpectOneLineError(RunGraspkit("draw " + Rgb() + " " + Labels() + " -o " + Quote(dir_.path() / "file" / "d.png")),
                     1, "is not a folder");
  if (BuiltWithNets()) {
    ExpectOneLineError(RunGraspkit("detect none.png -o " + Quote(nodir / "d.png")), 1, missing);
    ExpectOneLineError(RunGraspkit("eval" + Data() + " --per-image " + Quote(nodir / "s.csv")), 1, missing);
    // train follows the same rule (it used to create the folder), for each of its outputs.
    ExpectOneLineError(RunGraspkit("train" + Data() + " -o " + Quote(nodir / "t.pt")), 1,
                       "cannot write " + (nodir / "t.pt").string() + missing);
    ExpectOneLineError(RunGraspkit("train" + Data() + " --log " + Quote(nodir / "l.csv")), 1, missing);
    ExpectOneLineError(RunLab("train" + Data() + " --plot " + Quote(dir_.path() / "p.txt")), 2, "--plot");
  }
  EXPECT_FALSE(fs::exists(nodir));
  // Folder-valued outputs are made, with their parents.
  const RunResult demo = RunGraspkit("demo --reference -o " + Quote(nodir / "demo"));
  ASSERT_EQ(demo.code, 0) << demo.err;
  EXPECT_TRUE(fs::exists(nodir / "demo" / "r.png"));
  ExpectOneLineError(RunGraspkit("demo --reference -o " + Quote(dir_.path() / "file")), 1,
                     "-o: " + (dir_.path() / "file").string() + " exists and is not a folder");
}

}  // namespace
}  // namespace graspkit::test
