#include "commands.h"

namespace graspkit::cli {

void RegisterBenchIk(CLI::App& bench);      // cmd_bench_ik.cpp
void RegisterBenchDetect(CLI::App& bench);  // cmd_nets.cpp
void RegisterBenchTrain(CLI::App& bench);   // cmd_nets.cpp

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print a table (or JSON with --json)");
  bench->require_subcommand(1);
  RegisterBenchIk(*bench);
  RegisterBenchDetect(*bench);
  RegisterBenchTrain(*bench);
}

}  // namespace graspkit::cli
