#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"

namespace graspkit::cli {
namespace fs = std::filesystem;

std::string ReadTextFile(const fs::path& path) { return ReadFileToString(path); }

nlohmann::json ReadJsonFile(const fs::path& path) { return ParseJson(ReadTextFile(path), path.string()); }

void WriteTextFileAtomic(const fs::path& path, const std::string& text) { WriteFileAtomic(path, text); }

void WriteImageAtomic(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception&) {
    ok = false;
  }
  GRASPKIT_CHECK_DATA(ok, "cannot encode an image as \"", path.extension().string(), "\" for ", path.string(),
                      " (use .png, .tiff or .jpg)");
  WriteTextFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

std::vector<double> ParseNumbers(const std::string& text, const std::string& option, int count,
                                 const std::string& expected) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    double x = 0.0;
    try {
      size_t used = 0;
      x = std::stod(tok, &used);
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw UsageError(option + ": \"" + tok + "\" is not a number (expected " + expected + ")");
    }
    if (!std::isfinite(x)) throw UsageError(option + ": values must be finite, got \"" + text + "\"");
    v.push_back(x);
  }
  if (static_cast<int>(v.size()) != count) {
    throw UsageError(option + " expects " + std::to_string(count) + " numbers " + expected + ", got \"" + text +
                     "\"");
  }
  return v;
}

std::string ShellQuote(const std::string& text) {
  std::string q = "'";
  for (const char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("graspkit-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void RunGnuplot(const GnuplotJob& job) {
  ScratchDir scratch;
  for (const auto& [name, contents] : job.inputs) WriteTextFileAtomic(scratch.path() / name, contents);
  WriteTextFileAtomic(scratch.path() / "plot.gp", job.script);
  const fs::path log = scratch.path() / "gnuplot.log";
  const std::string cmd = "cd " + ShellQuote(scratch.path().string()) + " && gnuplot plot.gp >" +
                          ShellQuote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::string first_line;
  {
    std::ifstream in(log);
    while (first_line.empty() && std::getline(in, first_line)) {
    }
  }
  if (rc != 0) {
    const bool missing = WIFEXITED(rc) && WEXITSTATUS(rc) == 127;
    throw DataError(missing ? std::string("gnuplot is not installed (Debian package gnuplot-nox)")
                            : "gnuplot failed: " + (first_line.empty() ? "exit status " + std::to_string(rc)
                                                                       : OneLine(first_line)));
  }
  for (const auto& [name, dest] : job.outputs) {
    std::error_code ec;
    GRASPKIT_CHECK_DATA(fs::is_regular_file(scratch.path() / name, ec), "gnuplot did not write ", name,
                        first_line.empty() ? "" : ": " + OneLine(first_line));
  }
  for (const auto& [name, dest] : job.outputs) {
    WriteTextFileAtomic(dest, ReadFileToString(scratch.path() / name));
  }
}

std::string OneLine(const std::string& message) {
  std::string out;
  bool space = false;
  for (const char c : message) {
    if (c == '\n' || c == '\r' || c == '\t') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "must be a number, got \"" + text + "\"";
        if (!(value > 0)) return "must be > 0, got " + text;
        return {};
      },
      "> 0", "POSITIVE");
}

}  // namespace graspkit::cli
