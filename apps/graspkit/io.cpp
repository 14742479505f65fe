// What the commands share: JSON in and out, number options and their checks.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/memory_policy.h"
#include "graspkit/core/text.h"
#include "graspkit/data/cornell.h"
#include "graspkit/pipeline/pipeline_input_files.h"

namespace graspkit::cli {
namespace fs = std::filesystem;

std::string ReadTextFile(const fs::path& path) { return ReadFileToString(path); }

nlohmann::json ReadJsonFile(const fs::path& path) { return ParseJson(ReadTextFile(path), path.string()); }

void WriteTextFileAtomic(const fs::path& path, const std::string& text) { WriteFileAtomic(path, text); }

nlohmann::json JointsJson(const JointVector& q) { return std::vector<double>(q.data(), q.data() + 6); }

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
      if (used != tok.size() || (std::isfinite(x) && !IsPlainDecimal(tok))) throw std::invalid_argument(tok);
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

namespace {

// The one number check behind every numeric option: `text` must be a number ("x" is not a
// number), then finite, an integer when asked (decimal only: no fraction, exponent or hex), and
// in [lo, hi]; `expected` words the range ("an integer in [1, 256]").
CLI::Validator NumberCheck(long double lo, long double hi, bool integer, const std::string& expected,
                           const std::string& name) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const bool blank = text.empty() || std::isspace(static_cast<unsigned char>(text.front()));
        const long double value = blank ? 0 : std::strtold(text.c_str(), &end);
        if (blank || end == text.c_str() || *end != '\0') return "\"" + text + "\" is not a number";
        // strtold also takes hex, inf and nan: only a plain decimal is a finite value here.
        const bool decimal = IsPlainDecimal(text);
        const bool decimal_integer = decimal && text.find_first_of(".eE") == std::string::npos;
        if (integer && lo == 0 && decimal_integer && value < 0) return "must be a non-negative integer, got " + text;
        if (!decimal || (integer && !decimal_integer) || value < lo || value > hi) {
          return "must be " + expected + ", got " + text;
        }
        return {};
      },
      expected, name);
}

std::string Num(long double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%Lg", x);
  return buf;
}

constexpr long double kHuge = std::numeric_limits<long double>::max();

}  // namespace

CLI::Validator Positive() {
  return NumberCheck(std::numeric_limits<double>::denorm_min(), kHuge, false, "a finite number > 0", "POSITIVE");
}
CLI::Validator Finite() { return NumberCheck(-kHuge, kHuge, false, "a finite number", "FINITE"); }
CLI::Validator FiniteRange(double lo, double hi) {
  return NumberCheck(lo, hi, false, "a finite number in [" + Num(lo) + ", " + Num(hi) + "]", "FINITE_RANGE");
}
CLI::Validator IntRange(long long lo, long long hi) {
  return NumberCheck(lo, hi, true, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
                     "INT_RANGE");
}
CLI::Validator PositiveInt() {
  return NumberCheck(1, std::numeric_limits<int>::max(), true, "an integer > 0", "POSITIVE_INT");
}
CLI::Validator Threads() { return IntRange(1, kMaxThreads); }
CLI::Validator Seed(unsigned long long max) {
  const std::string range = max == std::numeric_limits<unsigned long long>::max()
                                ? "a non-negative integer"
                                : "an integer in [0, " + std::to_string(max) + "]";
  return NumberCheck(0, static_cast<long double>(max), true, range, "SEED");
}

CLI::Option* AddDepthScaleOption(CLI::App* cmd, double& scale) {
  return cmd
      ->add_option("--depth-scale", scale,
                   "Metres per depth unit: needed for 16-bit PNG depth (0.001 for millimetres); default 1 for "
                   "float TIFF in metres")
      ->check(Positive());
}

cv::Mat ReadCameraDepth(const std::string& path, const CameraIntrinsics& K, double scale) {
  std::vector<std::string> warnings;
  cv::Mat depth = graspkit::ReadCameraDepth(path, K, scale, &warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "graspkit: warning: %s\n", w.c_str());
  return depth;
}

namespace {
// Every failure is one line on stderr, then the exit code (2 usage, 1 data).
int Fail(const std::string& program, int code, const std::string& message) {
  std::cerr << program << ": error: " << OneLine(message) << "\n";
  return code;
}
}  // namespace

int RunCommandLine(CLI::App& app, int argc, char** argv) {
  KeepFreedMemory();  // one heavy job a process (graspkit/core/memory_policy.h)
  const std::string program = app.get_name();
  // At most one command; "none given" is checked after parsing so that an unknown argument is
  // reported by name first.
  app.require_subcommand(0, 1);
  app.fallthrough(false);
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) return Fail(program, 2, "a command is required (see " + program + " --help)");
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a command that stops on purpose (train on Ctrl-C)
    if (e.what() && *e.what()) std::cerr << program << ": " << OneLine(e.what()) << "\n";
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    return Fail(program, 2, std::string(e.what()) + " (see " + program + " --help)");
  } catch (const std::invalid_argument& e) {
    return Fail(program, 2, e.what());
  } catch (const std::exception& e) {  // graspkit::DataError and everything else a run can meet
    return Fail(program, 1, e.what());
  } catch (...) {
    return Fail(program, 1, "unexpected failure");
  }
  return 0;
}

}  // namespace graspkit::cli
