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


#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"

namespace graspkit::cli {
namespace fs = std::filesystem;

std::string ReadTextFile(const fs::path& path) { return ReadFileToString(path); }

nlohmann::json ReadJsonFile(const fs::path& path) { return ParseJson(ReadTextFile(path), path.string()); }

void WriteTextFileAtomic(const fs::path& path, const std::string& text) { WriteFileAtomic(path, text); }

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
