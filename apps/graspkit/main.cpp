// graspkit — grasp detection and robot mapping from one RGB-D image. The research protocol (k-fold
// runs, comparisons, benches, studies) is graspkit-lab's (apps/graspkit-lab).
#include "commands.h"

#ifndef GRASPKIT_VERSION
#define GRASPKIT_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"graspkit: grasp rectangles, base-frame grasp poses and UR5 joint angles from one RGB-D image",
               "graspkit"};
  app.set_version_flag("--version", "graspkit " GRASPKIT_VERSION);
  using namespace graspkit::cli;
  RegisterDemo(app);
  RegisterDataset(app);
  RegisterDraw(app);
  RegisterScore(app);
  RegisterPose(app);
  RegisterKinematics(app);
  RegisterCalibrate(app);
  RegisterNets(app, Tier::kProduct);
  RegisterSim(app);
  RegisterSynth(app);
  RegisterServe(app);
  return RunCommandLine(app, argc, argv);
}
