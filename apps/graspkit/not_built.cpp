// The commands of a layer this build leaves out (configured without the detector, MuJoCo or
// gRPC): each is still listed, says so in its help, and fails with one line naming what it needs.
// The command files themselves are compiled only with their layer (CMakeLists.txt), so this is
// the one place that knows the build can lack them.
#include "commands.h"

namespace graspkit::cli {
namespace {

// `parent NAME ...` with any arguments: throws Error(message) (UsageError: exit 2, DataError: 1).
template <typename Error>
[[maybe_unused]] void NotBuilt(CLI::App& parent, const std::string& name, const std::string& help,
                               const std::string& message) {
  auto* cmd = parent.add_subcommand(name, help);
  cmd->allow_extras();
  cmd->callback([message] { throw Error(message); });
}

[[maybe_unused]] void NoNets(CLI::App& parent, const std::string& name) {
  NotBuilt<UsageError>(parent, name, "(not built: configure with -DGRASPKIT_WITH_NETS=ON)",
                       name + ": built without the detector (-DGRASPKIT_WITH_NETS=OFF)");
}

}  // namespace

#ifndef GRASPKIT_HAS_NETS
void RegisterNets(CLI::App& app, Tier) {
  for (const char* name : {"train", "eval", "detect"}) NoNets(app, name);
}
void RegisterCompare(CLI::App& app) {
  for (const char* name : {"compare", "misses", "folds-export"}) NoNets(app, name);
}
void RegisterDiagnose(CLI::App& app) { NoNets(app, "diagnose"); }
void RegisterBenchNets(CLI::App& bench) {
  for (const char* name : {"detect", "train"}) NoNets(bench, name);
}
#endif

#ifndef GRASPKIT_HAS_SERVE
void RegisterServe(CLI::App& app) {
  for (const std::string name : {"serve", "detect-remote"}) {
    NotBuilt<UsageError>(app, name, "(not built: needs libgrpc++-dev and protobuf-compiler-grpc, scripts/setup)",
                         name + ": built without gRPC (scripts/setup installs it)");
  }
}
void RegisterBenchServe(CLI::App& bench) {
  NotBuilt<UsageError>(bench, "serve", "(not built: needs gRPC, scripts/setup)",
                       "bench serve: built without gRPC (scripts/setup installs it)");
}
#endif

#ifndef GRASPKIT_HAS_SIM
void RegisterSim(CLI::App& app) {
  NotBuilt<DataError>(app, "sim", "MuJoCo simulation (not in this build)",
                      "this graspkit was built without MuJoCo (libmujoco-dev) and EGL: no sim");
}
void RegisterSimStudies(CLI::App& app) {
  if (app.get_subcommands([](const CLI::App* s) { return s->get_name() == "sim"; }).empty()) RegisterSim(app);
}
void RegisterSynth(CLI::App& app) {
  NotBuilt<DataError>(app, "synth", "Synthetic scenes with simulation-verified labels (not in this build)",
                      "this graspkit was built without MuJoCo (libmujoco-dev) and EGL: no synth");
}
#endif

}  // namespace graspkit::cli
