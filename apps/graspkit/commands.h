#pragma once
// The graspkit command line: each command file registers its subcommands here. This layer is
// the only one that reads argv, touches files named by the user, prints, and picks exit codes.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/camera.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/grasp.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/core/text.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#include "graspkit/sim/scene.h"  // types only: no MuJoCo header
#include "graspkit/vision/gnuplot.h"
#include "graspkit/vision/image_io.h"

namespace graspkit::cli {

// A bad command line value that CLI11 cannot see (exit code 2).
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

void RegisterDemo(CLI::App& app);  // cmd_demo.cpp
void RegisterDataset(CLI::App& app);
void RegisterDraw(CLI::App& app);
void RegisterScore(CLI::App& app);
void RegisterPose(CLI::App& app);
void RegisterKinematics(CLI::App& app);  // ik
void RegisterSim(CLI::App& app);         // sim torque | trials | render
void RegisterSynth(CLI::App& app);       // synth (cmd_synth.cpp)
void RegisterCalibrate(CLI::App& app);   // calibrate intrinsics | hand-eye (cmd_calibrate.cpp)

// Which executable registers a command: the product (graspkit: one screen of help per command)
// or the lab (graspkit-lab: the research protocol, every knob).
enum class Tier { kProduct, kLab };
void RegisterNets(CLI::App& app, Tier tier);  // train | eval | detect (nets_flags.cpp)
void RegisterCompare(CLI::App& app);          // lab: compare | misses | folds-export (cmd_compare.cpp)
void RegisterDiagnose(CLI::App& app);         // lab: diagnose (cmd_diagnose.cpp)
void RegisterBench(CLI::App& app);            // lab: bench ik | detect | train | serve (cmd_bench_ik.cpp)
void RegisterBenchNets(CLI::App& bench);      // lab: bench detect | train (cmd_bench.cpp)
void RegisterBenchServe(CLI::App& bench);     // lab: bench serve (cmd_bench_serve.cpp)
void RegisterSimStudies(CLI::App& app);       // lab: sim calibration-study (beside cmd_sim_calibration.cpp)
void RegisterServe(CLI::App& app);            // serve | detect-remote (cmd_serve.cpp, cmd_detect_remote.cpp)
// Without their layer, each of these registers its commands as "not built" stubs (not_built.cpp).

// Parses argv into `app` and runs the command: every failure one line on stderr, exit code 2 for
// a bad command line, 1 for bad data, 130 after Ctrl-C (io.cpp).
int RunCommandLine(CLI::App& app, int argc, char** argv);

// Helpers shared by the commands (io.cpp); ReadJsonFile is graspkit/config/json_config.h's, and
// every file is written with graspkit/core/file_io.h's WriteFileAtomic.
// Prints JSON (2-space indent) to stdout.
void PrintJson(const nlohmann::json& j);
// A command's report on stdout: `j` as PrintJson prints it with --json, else `text` as it is.
void PrintReport(bool json, const nlohmann::json& j, const std::string& text);
// Each warning on stderr as "graspkit: warning: WARNING".
void PrintWarnings(const std::vector<std::string>& warnings);

// Whether the option `name` was given on the command line; false for one `cmd` does not have
// (a lab option in the product).
bool Given(const CLI::App& cmd, const std::string& name);

// `f()`, a std::invalid_argument it throws reported as the UsageError "FLAG: <its message>".
template <typename F>
auto ForFlag(const std::string& flag, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw UsageError(flag + ": " + e.what());
  }
}
// A CLI11 check by a library parser: `parse(text)`'s std::invalid_argument message is the error.
// `desc` is what the help shows after the type ("TEXT:COLSxROWS"); default `name`.
template <typename Parse>
CLI::Validator ParsedBy(Parse parse, const std::string& name, const std::string& desc = "") {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      desc.empty() ? name : desc, name);
}

// CLI11 checks. CLI11 prefixes each message with the option's name, so a failure reads
// "--window: \"abc\" is not a number" or "--threads: must be an integer in [1, 256], got 100000".
// Every one of them reports a value that is not a number as such, before any range.

// A finite number > 0 ("must be > 0, got 0" rather than CLI::PositiveNumber's
// "not in range 0.000000 to 1.797e308").
CLI::Validator Positive();
// A finite number (nan and inf are refused).
CLI::Validator Finite();
// A finite number in [lo, hi].
CLI::Validator FiniteRange(double lo, double hi);
// A decimal integer in [lo, hi] (no fraction, no exponent, no hex).
CLI::Validator IntRange(long long lo, long long hi);
// A decimal integer >= 1 that fits an int (counts such as --epochs, --batch).
CLI::Validator PositiveInt();
// A thread count: an integer in [1, kMaxThreads]. The cap keeps a typo such as 100000 from
// starting thousands of threads; the hardware may have fewer cores.
inline constexpr int kMaxThreads = 256;
CLI::Validator Threads();
// A seed: a non-negative decimal integer <= max ("must be a non-negative integer, got -1" rather
// than the unsigned wrap-around).
CLI::Validator Seed(unsigned long long max = 18446744073709551615ull);
// The simulator's seeds (std::uint32_t): Seed(4294967295).
CLI::Validator Seed32();

// Depth for `pose` and `detect`: the --depth-scale option (0 = not given), and the image read at
// the camera's size with that scale, its depths checked to be plausible (DataError) and a warning
// line on stderr when most of it holds no reading.
inline constexpr const char* kDepthScaleFlag = "--depth-scale";  // also how depth errors name it
CLI::Option* AddDepthScaleOption(CLI::App* cmd, double& scale);
cv::Mat ReadCameraDepth(const std::string& path, const CameraIntrinsics& K, double scale);

// ParseNumbers (lists such as --pose "x y z r p y") is graspkit/core/text.h's.

// Every file of `files` read and checked (ReadPipelineInput), its warnings on stderr.
PipelineInput ReadInput(const PipelineInputFiles& files);

// detect's and detect-remote's input beside the RGB image: --depth with --depth-scale, --camera and
// --hand-eye (the three together), then --robot, --tool-m, --current and --background.
struct InputFlags {
  PipelineInputFiles files;  // as ReadPipelineInput takes them
  std::string current;       // --current "q1 ... q6"
  void Add(CLI::App* cmd);
  PipelineInput Read();  // --current parsed into files.q_current, then ReadInput
};

// The sim commands' shared options (cmd_sim.cpp): arm, high-fidelity models, a folder of objects.
void AddCellOptions(CLI::App* cmd, sim::CellSpec& o);
void AddObjectSetOptions(CLI::App* cmd, sim::CellSpec& o, bool lab);  // lab: also --object-density
sim::SceneParams SceneFrom(
    const sim::CellSpec& o);  // @throws DataError (bad --assets, no object loads); a line a skip
void RegisterSimTrials(CLI::App& sim_cmd);      // cmd_sim_trials.cpp
void RegisterSimClutter(CLI::App& sim_cmd, Tier tier);  // cmd_sim_clutter.cpp
void RegisterSimCalibration(CLI::App& sim_cmd);         // cmd_sim_calibration.cpp

}  // namespace graspkit::cli
