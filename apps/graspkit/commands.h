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

#include "graspkit/core/grasp.h"

namespace graspkit::cli {

// A bad command line value that CLI11 cannot see (exit code 2).
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

void RegisterDemo(CLI::App& app);
void RegisterDataset(CLI::App& app);
void RegisterDraw(CLI::App& app);
void RegisterScore(CLI::App& app);
void RegisterPose(CLI::App& app);
void RegisterKinematics(CLI::App& app);  // ik
void RegisterBench(CLI::App& app);       // bench ...
void RegisterSim(CLI::App& app);         // sim torque | trials | render
void RegisterNets(CLI::App& app);        // train | eval | detect
void RegisterDetect(CLI::App& app);      // detect (cmd_detect.cpp; called by RegisterNets)
void RegisterCompare(CLI::App& app);     // compare (two eval --folds runs)

// Helpers shared by the commands (io.cpp).
std::string ReadTextFile(const std::filesystem::path& path);
nlohmann::json ReadJsonFile(const std::filesystem::path& path);
// Writes via a temporary file in the same folder, fsync and a rename, so a failure never leaves
// a half-written file nor destroys the old one.
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text);
// Encodes the image by the path's extension (.png, .tiff, .jpg) and writes it atomically.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image);
// Prints JSON (2-space indent) to stdout.
void PrintJson(const nlohmann::json& j);

// CLI11 check: a number > 0 ("must be > 0, got 0" rather than CLI::PositiveNumber's
// "not in range 0.000000 to 1.797e308").
CLI::Validator Positive();

// Exactly `count` finite numbers separated by white space, for options like --pose "x y z r p y".
// `expected` describes them in the error ("\"x y z roll pitch yaw\"").
// @throws UsageError naming `option` and the bad token.
std::vector<double> ParseNumbers(const std::string& text, const std::string& option, int count,
                                 const std::string& expected);

// 'text' quoted for /bin/sh.
std::string ShellQuote(const std::string& text);

// A private folder under the system temp dir, removed with everything in it at scope exit.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A gnuplot run in a scratch folder (its working directory): the inputs are written there
// first, the script writes its outputs there under relative names, and on success each output
// is moved atomically to its destination. gnuplot's own messages never reach the terminal.
struct GnuplotJob {
  std::string script;
  std::vector<std::pair<std::string, std::string>> inputs;               // file name → contents
  std::vector<std::pair<std::string, std::filesystem::path>> outputs;    // file name → destination
};
// @throws DataError with gnuplot's first message line when it is missing or fails, or when
//   an output was not produced; no destination is touched then.
void RunGnuplot(const GnuplotJob& job);

// Collapses a message to one line (exception texts from OpenCV end in newlines).
std::string OneLine(const std::string& message);

#ifdef GRASPKIT_HAS_NETS
/// The detector model to load: nets::ResolveModelPath(flag) (graspkit/nets/model_lookup.h).
/// @throws DataError naming what was tried.
std::filesystem::path ResolveModel(const std::string& flag);

/// One image through a detector model (`model` as ResolveModel's flag), for commands that only
/// need its grasps.
struct DetectedGrasps {
  std::filesystem::path model;
  std::string describe;
  std::vector<Grasp> grasps;  ///< Best first.
  double total_ms = 0.0;      ///< The detection (first in its process: includes building kernels).
};
DetectedGrasps DetectOnce(const cv::Mat& bgr, const std::string& model, int threads);
#endif

}  // namespace graspkit::cli
