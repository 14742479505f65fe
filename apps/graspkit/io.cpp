// What the commands share: JSON in and out, number options and their checks.
#include <cstdio>
#include <iostream>
#include <limits>

#include "commands.h"
#include "graspkit/core/error.h"
#include "graspkit/core/memory_policy.h"
#include "graspkit/core/text.h"
#include "graspkit/pipeline/pipeline_input_files.h"

namespace graspkit::cli {
namespace fs = std::filesystem;

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

void PrintReport(bool json, const nlohmann::json& j, const std::string& text) {
  if (json) return PrintJson(j);
  std::fputs(text.c_str(), stdout);
}

bool Given(const CLI::App& cmd, const std::string& name) {
  const CLI::Option* opt = cmd.get_option_no_throw(name);
  return opt != nullptr && opt->count() > 0;
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::fprintf(stderr, "graspkit: warning: %s\n", w.c_str());
}

namespace {

// The one number check behind every numeric option (core/text.h CheckNumberText).
CLI::Validator NumberCheck(long double lo, long double hi, bool integer, const std::string& expected,
                           const std::string& name) {
  const NumberRule rule{lo, hi, integer, expected};
  return CLI::Validator([rule](std::string& text) { return CheckNumberText(text, rule); }, expected, name);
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
CLI::Validator Seed32() { return Seed(std::numeric_limits<std::uint32_t>::max()); }

CLI::Option* AddDepthScaleOption(CLI::App* cmd, double& scale) {
  return cmd
      ->add_option(kDepthScaleFlag, scale,
                   "Metres per depth unit: needed for 16-bit PNG depth (0.001 for millimetres); default 1 for "
                   "float TIFF in metres")
      ->check(Positive());
}

cv::Mat ReadCameraDepth(const std::string& path, const CameraIntrinsics& K, double scale) {
  std::vector<std::string> warnings;
  cv::Mat depth = graspkit::ReadCameraDepth(path, K, {scale, kDepthScaleFlag}, &warnings);
  PrintWarnings(warnings);
  return depth;
}

PipelineInput ReadInput(const PipelineInputFiles& files) {
  std::vector<std::string> warnings;
  PipelineInput input = ReadPipelineInput(files, &warnings);
  PrintWarnings(warnings);
  return input;
}

void InputFlags::Add(CLI::App* cmd) {
  PipelineInputFiles& f = files;
  f.depth_scale_name = kDepthScaleFlag;
  auto* depth = cmd->add_option("--depth", f.depth, "Depth image: float32 TIFF in metres, or 16-bit PNG");
  AddDepthScaleOption(cmd, f.depth_scale)->needs(depth);
  auto* camera = cmd->add_option("--camera", f.camera, "Camera intrinsics JSON");
  auto* hand_eye = cmd->add_option("--hand-eye", f.hand_eye, "Hand-eye JSON: the camera in the robot base");
  depth->needs(camera)->needs(hand_eye);
  camera->needs(depth);
  hand_eye->needs(depth);
  auto* robot = cmd->add_option("--robot", f.robot, "Plan the joints of this arm: ur5 or ur5e")->needs(depth);
  cmd->add_option("--tool-m", f.tool_m, "Flange to gripper centre, metres (default 0.15)")
      ->check(FiniteRange(0.0, 0.5))
      ->needs(robot);
  cmd->add_option("--current", current, "The arm's joints now, \"q1 ... q6\" in radians (default: home)")
      ->needs(robot);
  cmd->add_option("--background", f.background, "Image of the empty scene: what matches it is ignored");
}

PipelineInput InputFlags::Read() {
  if (!current.empty()) {
    const std::vector<double> q = ParseNumbers(current, "--current", 6, "\"q1 ... q6\" (rad)");
    files.q_current = Eigen::Map<const JointVector>(q.data());
  }
  return ReadInput(files);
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
