// graspkit — grasp detection and robot mapping from one RGB-D image.
#include <iostream>

#include "commands.h"
#include "graspkit/core/error.h"
#include "graspkit/core/memory_policy.h"

#ifndef GRASPKIT_VERSION
#define GRASPKIT_VERSION "unknown"
#endif

namespace {
// Every failure is one line on stderr, then the exit code (2 usage, 1 data).
int Fail(int code, const std::string& message) {
  std::cerr << "graspkit: error: " << graspkit::OneLine(message) << "\n";
  return code;
}
}  // namespace

int main(int argc, char** argv) {
  graspkit::KeepFreedMemory();  // one heavy job a process (graspkit/core/memory_policy.h)
  CLI::App app{"graspkit: grasp rectangles, base-frame grasp poses and UR5 joint angles from one RGB-D image",
               "graspkit"};
  app.set_version_flag("--version", "graspkit " GRASPKIT_VERSION);
  // At most one command; "none given" is checked after parsing so that an unknown argument is
  // reported by name first.
  app.require_subcommand(0, 1);
  app.fallthrough(false);
  graspkit::cli::RegisterDemo(app);
  graspkit::cli::RegisterDataset(app);
  graspkit::cli::RegisterDraw(app);
  graspkit::cli::RegisterScore(app);
  graspkit::cli::RegisterPose(app);
  graspkit::cli::RegisterKinematics(app);
  graspkit::cli::RegisterCalibrate(app);
  graspkit::cli::RegisterBench(app);
  graspkit::cli::RegisterNets(app);
  graspkit::cli::RegisterSim(app);
  graspkit::cli::RegisterSynth(app);
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      return Fail(2, "a command is required (see graspkit --help)");
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a command that stops on purpose (train on Ctrl-C)
    if (e.what() && *e.what()) std::cerr << "graspkit: " << graspkit::OneLine(e.what()) << "\n";
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    return Fail(2, std::string(e.what()) + " (see graspkit --help)");
  } catch (const std::invalid_argument& e) {
    return Fail(2, e.what());
  } catch (const std::exception& e) {  // graspkit::DataError and everything else a run can meet
    return Fail(1, e.what());
  } catch (...) {
    return Fail(1, "unexpected failure");
  }
  return 0;
}
