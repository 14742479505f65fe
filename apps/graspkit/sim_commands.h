#pragma once
// What the `sim` command files share (cmd_sim.cpp, cmd_sim_trials.cpp). Built with the MuJoCo layer only.
#include <string>

#include "commands.h"
#include "graspkit/sim/scene.h"

namespace graspkit::cli {

// Options every sim command shares: which arm, and the high-fidelity models.
struct CellOpts {
  std::string robot = "ur5";
  std::string assets;
};
void AddCellOptions(CLI::App* cmd, CellOpts& o);
// @throws DataError when --assets is not a folder.
sim::SceneParams SceneFrom(const CellOpts& o);

void RegisterSimTrials(CLI::App& sim_cmd);  // cmd_sim_trials.cpp

}  // namespace graspkit::cli
