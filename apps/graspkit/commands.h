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

#include "graspkit/core/error.h"
#include "graspkit/core/grasp.h"
#include "graspkit/vision/gnuplot.h"
#include "graspkit/vision/image_io.h"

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
void RegisterNets(CLI::App& app);        // train | eval | detect | compare
void RegisterDetect(CLI::App& app);      // detect (cmd_detect.cpp; called by RegisterNets)
void RegisterCompare(CLI::App& app);     // compare (cmd_compare.cpp; called by RegisterNets)

// Helpers shared by the commands (io.cpp).
std::string ReadTextFile(const std::filesystem::path& path);
nlohmann::json ReadJsonFile(const std::filesystem::path& path);
// Writes via a temporary file in the same folder, fsync and a rename, so a failure never leaves
// a half-written file nor destroys the old one.
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text);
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

// GnuplotJob / RunGnuplot (graspkit/vision/gnuplot.h) and OneLine (graspkit/core/error.h) are
// the libraries'; the commands use them unqualified.

#ifdef GRASPKIT_HAS_NETS
/// The detector model to load: nets::ResolveModelPath(flag) (graspkit/nets/model_lookup.h).
/// @throws DataError naming what was tried.
std::filesystem::path ResolveModel(const std::string& flag);

#endif

}  // namespace graspkit::cli
