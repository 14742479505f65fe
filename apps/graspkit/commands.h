#pragma once
// The graspkit command line: each command file registers its subcommands here. This layer is
// the only one that reads argv, touches files named by the user, prints, and picks exit codes.

#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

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

// Helpers shared by the commands (io.cpp).
std::string ReadTextFile(const std::filesystem::path& path);
nlohmann::json ReadJsonFile(const std::filesystem::path& path);
// Writes via a temporary file in the same folder and a rename, so a failure never leaves a
// half-written file nor destroys the old one.
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text);
// Encodes the image by the path's extension (.png, .tiff, .jpg) and writes it atomically.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image);
// Prints JSON (2-space indent) to stdout.
void PrintJson(const nlohmann::json& j);

}  // namespace graspkit::cli
