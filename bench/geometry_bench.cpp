// Micro-benchmarks of the geometry on the hot path of evaluation.
#include <benchmark/benchmark.h>

#include "graspkit/core/rotated_iou.h"

static void BM_RotatedIoU(benchmark::State& state) {
  const graspkit::Grasp a{100, 100, 60, 20, 0.3};
  const graspkit::Grasp b{110, 104, 50, 25, 0.5};
  for (auto _ : state) benchmark::DoNotOptimize(graspkit::RotatedIoU(a, b));
}
BENCHMARK(BM_RotatedIoU);
