#include "commands.h"

namespace graspkit::cli {

// Filled in by the kinematics work (issue 3).
void RegisterKinematics(CLI::App&) {}
void RegisterBenchIk(CLI::App&) {}

}  // namespace graspkit::cli
