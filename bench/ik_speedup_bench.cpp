// The re-runnable rows of the kinematics speed-up log (docs/kinematics.md). Each benchmark
// times a baseline and a variant that are both still in the tree, interleaved call by call in
// the same process (the order alternates), so that the load of a shared machine falls on both
// alike; it reports the time per call of each and their ratio:
//   baseline_us, variant_us  mean CPU time of this thread per call, microseconds
//   speedup                  baseline_us / variant_us
// CPU time (CLOCK_THREAD_CPUTIME_ID), not wall-clock: time the scheduler gives to other
// processes is left out, which is what makes two builds comparable on a busy machine (a call
// is long enough, ≥ 20 µs, that the clock's own cost does not matter).
// Run:
//   build/bench/graspkit_microbench --benchmark_filter='IkSpeedup' --benchmark_repetitions=3
// The poses are those of `graspkit bench ik --seed 1` (FK of uniform random joints within the
// limits, the same generator and trial seeds), so the GA-Newton rows solve the same problems.
#include <time.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "graspkit/core/kinematics/fast_math.h"
#include "graspkit/core/kinematics/ga_newton_ik.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit {
namespace {

double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// As apps/graspkit/cmd_ik.cpp: uniform in [0, 1) from the top 53 bits of mt19937_64.
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::uint64_t TrialSeed(std::uint64_t seed, int trial) {
  return seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(trial);
}

std::vector<JointVector> RandomJoints(const RobotModel& model, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<JointVector> q(n);
  for (JointVector& qi : q) {
    for (int i = 0; i < 6; ++i) {
      qi[i] = model.lower_limits()[i] + (model.upper_limits()[i] - model.lower_limits()[i]) * Uniform01(rng);
    }
  }
  return q;
}

constexpr int kPoses = 1200;

// The poses of `graspkit bench ik --robot ur5 --n 1200 --seed 1`.
const std::vector<Eigen::Isometry3d>& BenchPoses() {
  static const std::vector<Eigen::Isometry3d> poses = [] {
    const RobotModel model = RobotModel::Ur5();
    std::vector<Eigen::Isometry3d> X;
    for (const JointVector& q : RandomJoints(model, kPoses, 1)) X.push_back(ForwardKinematics(model, q));
    return X;
  }();
  return poses;
}

// Calls baseline(i) and variant(i) for i = 0..n-1 per benchmark iteration, timing each call.
template <class Baseline, class Variant>
void Compare(benchmark::State& state, int n, Baseline&& baseline, Variant&& variant) {
  double t_baseline = 0.0, t_variant = 0.0;
  std::int64_t calls = 0;
  const auto time = [](auto&& f, int i) {
    const double t0 = ThreadSeconds();
    f(i);
    return ThreadSeconds() - t0;
  };
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      if (i % 2 == 0) {
        t_baseline += time(baseline, i);
        t_variant += time(variant, i);
      } else {
        t_variant += time(variant, i);
        t_baseline += time(baseline, i);
      }
    }
    calls += n;
  }
  state.counters["baseline_us"] = t_baseline / calls * 1e6;
  state.counters["variant_us"] = t_variant / calls * 1e6;
  state.counters["speedup"] = t_baseline / t_variant;
}

// GaNewtonParams::ga.early_handover: the a1 test after every evaluation batch (variant, the
// default) against once per generation (baseline, the paper's flow chart).
void BM_IkSpeedup_EarlyHandover(benchmark::State& state) {
  const RobotModel model = RobotModel::Ur5();
  const auto& poses = BenchPoses();
  GaWorkspace ws_baseline, ws_variant;
  const auto solve = [&](int i, bool early, GaWorkspace* ws) {
    GaNewtonParams params;
    params.seed = TrialSeed(1, i);
    params.ga.early_handover = early;
    benchmark::DoNotOptimize(GaNewtonIk(model, poses[i], params, ws));
  };
  Compare(
      state, kPoses, [&](int i) { solve(i, false, &ws_baseline); },
      [&](int i) { solve(i, true, &ws_variant); });
}
BENCHMARK(BM_IkSpeedup_EarlyHandover)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// A GaWorkspace reused between solves (variant, what `graspkit bench ik` does) against a fresh
// one per solve (baseline: GaNewtonIk without a workspace).
void BM_IkSpeedup_ReusedWorkspace(benchmark::State& state) {
  const RobotModel model = RobotModel::Ur5();
  const auto& poses = BenchPoses();
  GaWorkspace ws;
  const auto solve = [&](int i, GaWorkspace* w) {
    GaNewtonParams params;
    params.seed = TrialSeed(1, i);
    benchmark::DoNotOptimize(GaNewtonIk(model, poses[i], params, w));
  };
  Compare(
      state, kPoses, [&](int i) { solve(i, nullptr); }, [&](int i) { solve(i, &ws); });
}
BENCHMARK(BM_IkSpeedup_ReusedWorkspace)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Forward kinematics in GA-sized batches of 64 joint vectors: ForwardKinematicsBatch (variant:
// structure of arrays, polynomial sin/cos, AVX2 clone where the CPU has it) against a loop of
// ForwardKinematics (baseline, never cloned). Per call = 16 batches, 1024 poses.
void BM_IkSpeedup_ForwardKinematicsBatch(benchmark::State& state) {
  const RobotModel model = RobotModel::Ur5();
  constexpr int kBatch = 64, kBatchesPerCall = 16, kCalls = 16;
  constexpr int kPerCall = kBatch * kBatchesPerCall;
  const std::vector<JointVector> q = RandomJoints(model, kPerCall * kCalls, 7);
  std::vector<Eigen::Isometry3d> X(q.size());
  Compare(
      state, kCalls,
      [&](int c) {
        for (int k = c * kPerCall; k < (c + 1) * kPerCall; ++k) X[k] = ForwardKinematics(model, q[k]);
        benchmark::ClobberMemory();
      },
      [&](int c) {
        for (int b = 0; b < kBatchesPerCall; ++b) {
          const int k = c * kPerCall + b * kBatch;
          ForwardKinematicsBatch(model, &q[k], kBatch, &X[k]);
        }
        benchmark::ClobberMemory();
      });
}
BENCHMARK(BM_IkSpeedup_ForwardKinematicsBatch)->Unit(benchmark::kMicrosecond);

// The loops the polynomial sin/cos and atan2 of fast_math.h exist for: 8192 values per call,
// the C library (baseline, calls that no clone vectorises) against fast_math (variant), both
// compiled for AVX2 as well, like the library's batch kernels.
constexpr int kValues = 8192;

GRASPKIT_SIMD_CLONES void LibmSinCos(const double* x, double* s, double* c, int n) {
  for (int i = 0; i < n; ++i) {
    s[i] = std::sin(x[i]);
    c[i] = std::cos(x[i]);
  }
}
GRASPKIT_SIMD_CLONES void FastSinCos(const double* x, double* s, double* c, int n) {
  for (int i = 0; i < n; ++i) fast_math::SinCos(x[i], &s[i], &c[i]);
}
GRASPKIT_SIMD_CLONES void LibmAtan2(const double* y, const double* x, double* a, int n) {
  for (int i = 0; i < n; ++i) a[i] = std::atan2(y[i], x[i]);
}
GRASPKIT_SIMD_CLONES void FastAtan2(const double* y, const double* x, double* a, int n) {
  for (int i = 0; i < n; ++i) a[i] = fast_math::Atan2(y[i], x[i]);
}

std::vector<double> UniformValues(double lo, double hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> v(kValues);
  for (double& x : v) x = lo + (hi - lo) * Uniform01(rng);
  return v;
}

void BM_IkSpeedup_SinCos(benchmark::State& state) {
  const std::vector<double> x = UniformValues(-8.0, 8.0, 3);
  std::vector<double> s(kValues), c(kValues);
  Compare(
      state, 64,
      [&](int) {
        LibmSinCos(x.data(), s.data(), c.data(), kValues);
        benchmark::ClobberMemory();
      },
      [&](int) {
        FastSinCos(x.data(), s.data(), c.data(), kValues);
        benchmark::ClobberMemory();
      });
}
BENCHMARK(BM_IkSpeedup_SinCos)->Unit(benchmark::kMicrosecond);

void BM_IkSpeedup_Atan2(benchmark::State& state) {
  const std::vector<double> y = UniformValues(-1.0, 1.0, 4), x = UniformValues(-1.0, 1.0, 5);
  std::vector<double> a(kValues);
  Compare(
      state, 64,
      [&](int) {
        LibmAtan2(y.data(), x.data(), a.data(), kValues);
        benchmark::ClobberMemory();
      },
      [&](int) {
        FastAtan2(y.data(), x.data(), a.data(), kValues);
        benchmark::ClobberMemory();
      });
}
BENCHMARK(BM_IkSpeedup_Atan2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace graspkit
