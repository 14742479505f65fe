// graspkit — grasp detection and robot mapping from one RGB-D image.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "commands.h"
#include "graspkit/core/error.h"

#ifndef GRASPKIT_VERSION
#define GRASPKIT_VERSION "unknown"
#endif

namespace {
// Every failure is one line on stderr, then the exit code (2 usage, 1 data).
int Fail(int code, const std::string& message) {
  std::cerr << "graspkit: error: " << graspkit::cli::OneLine(message) << "\n";
  return code;
}

// glibc hands the memory of large freed blocks back to the kernel (trimming the heap top, and
// mmap for blocks above a threshold), so every training step and detection faults its
// activations in again, page by page: 25 % of a training step's samples were kernel page faults
// (perf). One graspkit process runs one job, so it keeps what it has allocated: no trimming, no
// mmap'ed blocks, the heap grown 256 MB at a time. Measured on `train` (1 epoch, 100 frames,
// 2 threads): wall 27.7 -> 22.2 s, system time 5.8 -> 2.9 s, minor faults 748k -> 260k, peak
// memory +4 %; a fold of `eval --folds` went from 1.9 to 1.0 s per step (docs/detector.md).
// GLIBC_TUNABLES naming glibc.malloc wins over this.
void KeepFreedMemory() {
#if defined(__GLIBC__)
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc") != nullptr) return;
  mallopt(M_TRIM_THRESHOLD, -1);  // negative here means never trim (the value is unsigned inside)
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TOP_PAD, 256 << 20);
#endif
}
}  // namespace

int main(int argc, char** argv) {
  KeepFreedMemory();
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
  graspkit::cli::RegisterBench(app);
  graspkit::cli::RegisterNets(app);
  graspkit::cli::RegisterCompare(app);
  graspkit::cli::RegisterSim(app);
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
