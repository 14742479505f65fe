// graspkit-lab — the research protocol beside the product: k-fold training and scoring with the
// levers and ablation variants (eval --folds), compare, misses, folds-export, the benches, the
// simulation studies, and train / detect with every knob. The product is graspkit (apps/graspkit).
#include "commands.h"

#ifndef GRASPKIT_VERSION
#define GRASPKIT_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"graspkit-lab: the research protocol of graspkit (k-fold runs, comparisons, benches)", "graspkit-lab"};
  app.set_version_flag("--version", "graspkit-lab " GRASPKIT_VERSION);
  using namespace graspkit::cli;
  RegisterNets(app, Tier::kLab);
  RegisterCompare(app);
  RegisterDiagnose(app);
  RegisterBench(app);
  RegisterSimStudies(app);  // sim calibration-study
  return RunCommandLine(app, argc, argv);
}
