#include "graspkit/core/kinematics/ga_newton_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>

#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/fast_math.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Added to the fitness inside a tabu region: larger than any real fitness (≤ about 1e7).
constexpr double kTabuPenalty = 1e12;

// xoshiro256+ seeded through splitmix64: fast, and the same stream on every platform (the
// standard distributions are not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& s : s_) {
      seed += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      s = z ^ (z >> 31);
    }
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n).
  int Index(int n) { return static_cast<int>(Uniform() * n); }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t Next() {
    const std::uint64_t result = s_[0] + s_[3];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  std::uint64_t s_[4];
};

void CheckTarget(const Eigen::Isometry3d& X_BT) {
  GRASPKIT_CHECK_ARG(IsRotation(X_BT.linear(), 1e-6) && X_BT.translation().allFinite(),
                     "target pose X_BT is not a finite rigid transform");
}

std::string Describe(const PoseError& e) {
  std::ostringstream os;
  os << "position error " << e.position_m * 1e3 << " mm, orientation error " << RadToDeg(e.orientation_rad)
     << " deg";
  return os.str();
}

// Fills an unreachable result when the target lies beyond the reach bound; false otherwise.
bool BeyondReach(const RobotModel& model, const Eigen::Isometry3d& X_BT, IkResult* result) {
  const double dist = X_BT.translation().norm();
  if (dist <= model.reach_bound_m()) return false;
  result->status = IkStatus::kUnreachable;
  std::ostringstream os;
  os << "unreachable: the target is " << dist << " m from the base origin, " << model.name()
     << " reaches at most " << model.reach_bound_m() << " m";
  result->reason = os.str();
  return true;
}

// The 6-D error [p_target − p; log(R_target·Rᵀ)] in B that a Newton step drives to zero.
Vector6d TwistError(const Eigen::Isometry3d& X_target, const Eigen::Isometry3d& X) {
  Vector6d e;
  e.head<3>() = X_target.translation() - X.translation();
  const Eigen::AngleAxisd aa(X_target.linear() * X.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

// One Newton phase from q (in place): damped least squares (Levenberg-Marquardt) on the 6-D
// pose error. A step that does not reduce |e| is rejected and the damping raised ×10; an
// accepted one lowers it ÷10, so the iteration is Gauss-Newton near the solution and gradient
// descent where the Jacobian is near singular (at the workspace boundary, for instance).
// Only accepted steps are iterations: each appends its iterate's error to `result` (after the
// seed's) and counts in newton_iterations; a rejected step leaves q unchanged and counts in
// newton_rejected_steps. True when the tolerances are met.
bool RunNewton(const RobotModel& model, const Eigen::Isometry3d& X_BT, const NewtonParams& p, JointVector* q,
               PoseError* error, IkResult* result) {
  Matrix6d J;
  Eigen::Isometry3d X = ForwardKinematicsAndJacobian(model, *q, &J);
  Vector6d e = TwistError(X_BT, X);
  double mu = p.damping * p.damping;
  *error = ComputePoseError(X_BT, X);
  result->newton_errors.push_back(*error);
  int accepted = 0, rejected = 0;
  while (true) {
    if (error->position_l1_m < p.position_tolerance_m &&
        error->orientation_rad < p.orientation_tolerance_rad) {
      return true;
    }
    if (accepted == p.max_iterations) return false;
    const Matrix6d A = J * J.transpose() + mu * Matrix6d::Identity();
    JointVector dq = J.transpose() * A.ldlt().solve(e);
    const double biggest = dq.cwiseAbs().maxCoeff();
    if (!std::isfinite(biggest)) return false;
    if (biggest > p.max_step_rad) dq *= p.max_step_rad / biggest;
    const JointVector q_try = model.WrapIntoLimits(*q + dq, *q);
    Matrix6d J_try;
    const Eigen::Isometry3d X_try = ForwardKinematicsAndJacobian(model, q_try, &J_try);
    const Vector6d e_try = TwistError(X_BT, X_try);
    if (e_try.squaredNorm() < e.squaredNorm()) {
      *q = q_try;
      X = X_try;
      J = J_try;
      e = e_try;
      mu = std::max(mu * 0.1, p.damping * p.damping);
      ++accepted;
      ++result->newton_iterations;
      *error = ComputePoseError(X_BT, X);
      result->newton_errors.push_back(*error);
    } else {
      mu = std::max(mu * 10.0, 1e-12);
      ++result->newton_rejected_steps;
      if (++rejected == p.max_rejected_steps) return false;
    }
  }
}

// δ2 of eq 16, deg², from the entries of R and cos(pitch) = √(r21² + r22²), in RpyFromRotation's
// convention, its gimbal-lock case included. Straight-line code (selects, no compares), so a loop
// over it vectorises.
inline double OrientationTerm(const Eigen::Vector3d& rpy_target, double r00, double r10, double r20, double r21,
                              double r22, double r01, double r11, double cos_pitch) {
  using fast_math::Atan2;
  using fast_math::LessMask;
  using fast_math::Select;
  const double pitch = Atan2(-r20, cos_pitch);
  const std::uint64_t lock = LessMask(1.0 - 1e-12, std::abs(r20));
  const double roll = Select(lock, 0.0, Atan2(r21, r22));
  const double yaw = Select(lock, Atan2(-r01, r11), Atan2(r10, r00));
  double d2 = 0.0;
  for (const double d0 : {roll - rpy_target[0], pitch - rpy_target[1], yaw - rpy_target[2]}) {
    // Both angles lie in [−π, π], so one turn wraps the difference.
    const double d = Select(LessMask(kPi, d0), d0 - 2.0 * kPi, Select(LessMask(d0, -kPi), d0 + 2.0 * kPi, d0));
    d2 += d * d;
  }
  return RadToDeg(RadToDeg(d2));
}

// OrientationTerm of a block of poses laid out across the block: r[e][b] is entry e (r00, r10,
// r20, r21, r22, r01, r11, cos pitch) of pose b.
constexpr int kFitnessBlock = 8;
GRASPKIT_SIMD_CLONES void OrientationTerms(const double (&r)[8][kFitnessBlock], const Eigen::Vector3d& rpy_target,
                                           double* out) {
  for (int b = 0; b < kFitnessBlock; ++b) {
    out[b] = OrientationTerm(rpy_target, r[0][b], r[1][b], r[2][b], r[3][b], r[4][b], r[5][b], r[6][b], r[7][b]);
  }
}

}  // namespace

// The GA of §3.3 on one target. Genes g ∈ [0, 1]⁶ map to joints q = lower + g·(upper − lower).
// Population 1 holds the N fittest individuals, the best first (elitism); each generation appends
// the crossover children and the mutants, evaluates them in one batch, adds the annealing
// result, and keeps the best N of all.
class GaEngine {
 public:
  GaEngine(const RobotModel& model, const Eigen::Isometry3d& X_BT, const GaParams& params, Rng* rng,
           GaWorkspace* ws, IkResult* result)
      : model_(model), p_(params), rng_(*rng), ws_(*ws), result_(*result) {
    p_BT_mm_ = X_BT.translation() * 1e3;
    rpy_target_ = RpyFromRotation(X_BT.linear());
    range_ = model.upper_limits() - model.lower_limits();
    const int n = p_.population_size;
    const auto capacity = static_cast<std::size_t>(std::max(3 * n + 2, n * p_.greedy_candidates));
    for (auto* v : {&ws_.genes_, &ws_.sorted_genes_, &ws_.joints_}) v->resize(capacity);
    for (auto* v : {&ws_.fitness_, &ws_.sorted_fitness_}) v->resize(capacity);
    ws_.poses_.resize(capacity);
    ws_.order_.resize(capacity);
    ws_.mating_.reserve(n);
    ws_.tabu_.clear();
  }

  JointVector ToJoints(const JointVector& g) const { return model_.lower_limits() + g.cwiseProduct(range_); }

  // Joints where an earlier Newton phase got stuck: the GA avoids their neighbourhood.
  void AddTabu(const JointVector& q, double radius_rad) {
    ws_.tabu_.push_back(q);
    tabu_radius_ = radius_rad;
  }

  // Runs one round: greedy initialisation, then generations until `stop(best fitness, genes)`
  // says so or max_generations have run. Returns the best genes; *best_fitness gets its fitness.
  template <typename StopFn>
  JointVector Run(StopFn stop, double* best_fitness) {
    const int n = p_.population_size, k = p_.greedy_candidates;
    stopped_ = false;
    best_ = std::numeric_limits<double>::infinity();
    // Greedy initialisation: each individual is the best of k uniform draws, all drawn and
    // evaluated in one batch.
    for (int i = 0; i < n * k; ++i) {
      for (int j = 0; j < 6; ++j) ws_.genes_[i][j] = rng_.Uniform();
    }
    EvaluateBatch(0, n * k);
    for (int i = 0; i < n; ++i) {
      const auto first = ws_.fitness_.begin() + i * k;
      const int best = static_cast<int>(std::min_element(first, first + k) - ws_.fitness_.begin());
      ws_.genes_[i] = ws_.genes_[best];
      ws_.fitness_[i] = ws_.fitness_[best];
    }
    size_ = n;
    SelectBest(n);
    result_.fitness_per_generation.push_back(best_);
    for (int gen = 0; gen < p_.max_generations && !stopped_; ++gen) {
      if (stop(best_, best_genes_)) break;
      ++result_.ga_generations;
      Generation(gen);
      result_.fitness_per_generation.push_back(best_);
    }
    *best_fitness = best_;
    return best_genes_;
  }

 private:
  // Fitness error1 = δ1 + δ2 (eqs 14-16), mm² + deg², of the tool pose X that joints q reach;
  // plus a penalty inside a tabu region.
  double Fitness(const JointVector& q, const Eigen::Isometry3d& X) const {
    const Eigen::Matrix3d& R = X.linear();
    return (X.translation() * 1e3 - p_BT_mm_).squaredNorm() +
           OrientationTerm(rpy_target_, R(0, 0), R(1, 0), R(2, 0), R(2, 1), R(2, 2), R(0, 1), R(1, 1),
                           std::sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2))) +
           TabuPenalty(q);
  }

  // One individual (the annealing moves, which depend on each other).
  double Evaluate(const JointVector& g) {
    ++result_.ga_evaluations;
    const JointVector q = ToJoints(g);
    const double f = Fitness(q, ForwardKinematics(model_, q));
    Track(g, f);
    return f;
  }

  // Individuals [from, to) of the pool in one pass: joints, batched forward kinematics, then
  // the fitness in blocks laid out across the poses. Raises the hand-over flag when one of them
  // is below a1.
  void EvaluateBatch(int from, int to) {
    if (to <= from) return;
    for (int i = from; i < to; ++i) ws_.joints_[i] = ToJoints(ws_.genes_[i]);
    ForwardKinematicsBatch(model_, &ws_.joints_[from], to - from, &ws_.poses_[from]);
    constexpr int kB = kFitnessBlock;
    alignas(64) double r[8][kB], d1[kB], d2[kB];
    for (int base = from; base < to; base += kB) {
      const int nb = std::min(kB, to - base);
      for (int b = 0; b < kB; ++b) {
        const Eigen::Isometry3d& X = ws_.poses_[b < nb ? base + b : base];
        const Eigen::Matrix3d& R = X.linear();
        r[0][b] = R(0, 0), r[1][b] = R(1, 0), r[2][b] = R(2, 0), r[3][b] = R(2, 1);
        r[4][b] = R(2, 2), r[5][b] = R(0, 1), r[6][b] = R(1, 1);
        r[7][b] = std::sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2));  // a call: kept out of the loop below
        d1[b] = (X.translation() * 1e3 - p_BT_mm_).squaredNorm();
      }
      OrientationTerms(r, rpy_target_, d2);
      for (int b = 0; b < nb; ++b) {
        const int i = base + b;
        ws_.fitness_[i] = d1[b] + d2[b] + TabuPenalty(ws_.joints_[i]);
        Track(ws_.genes_[i], ws_.fitness_[i]);
      }
    }
    result_.ga_evaluations += to - from;
  }

  // Remembers the best individual seen and raises the hand-over flag below a1.
  void Track(const JointVector& g, double f) {
    if (f < best_) {
      best_ = f;
      best_genes_ = g;
    }
    if (p_.early_handover && f < p_.handover_fitness) stopped_ = true;
  }

  static void Clamp01(JointVector* g) { *g = g->cwiseMax(0.0).cwiseMin(1.0); }

  double TabuPenalty(const JointVector& q) const {
    if (ws_.tabu_.empty()) return 0.0;
    for (const JointVector& t : ws_.tabu_) {
      bool inside = true;
      for (int i = 0; i < 6 && inside; ++i) inside = std::abs(WrapPi(q[i] - t[i])) < tabu_radius_;
      if (inside) return kTabuPenalty;
    }
    return 0.0;
  }

  void Generation(int gen) {
    const int n = p_.population_size;
    // Crossover: population 2 is drawn from population 1 with the crossover probability, and
    // its members pair up in turn; two-point crossover swaps the genes between two cut points.
    ws_.mating_.clear();
    for (int i = 0; i < n; ++i) {
      if (rng_.Uniform() < p_.crossover_probability) ws_.mating_.push_back(i);
    }
    for (int i = static_cast<int>(ws_.mating_.size()) - 1; i > 0; --i) {
      std::swap(ws_.mating_[i], ws_.mating_[rng_.Index(i + 1)]);
    }
    for (std::size_t k = 0; k + 1 < ws_.mating_.size(); k += 2) {
      JointVector& a = ws_.genes_[size_++];
      JointVector& b = ws_.genes_[size_++];
      a = ws_.genes_[ws_.mating_[k]];
      b = ws_.genes_[ws_.mating_[k + 1]];
      int lo = rng_.Index(7), hi = rng_.Index(7);
      if (lo > hi) std::swap(lo, hi);
      for (int j = lo; j < hi; ++j) std::swap(a[j], b[j]);
    }
    // Mutation: inversion (reverse the genes between two points), then the local search of
    // eq 13 on the mutant.
    for (int i = 0; i < n; ++i) {
      if (rng_.Uniform() >= p_.mutation_probability) continue;
      JointVector& x = ws_.genes_[size_++];
      x = ws_.genes_[i];
      int lo = rng_.Index(6), hi = rng_.Index(6);
      if (lo > hi) std::swap(lo, hi);
      std::reverse(x.data() + lo, x.data() + hi + 1);
      if (rng_.Uniform() < p_.local_search_pull_probability) {
        x += (ws_.genes_[0] - x) * rng_.Uniform();
      } else {
        for (int j = 0; j < 6; ++j) x[j] += rng_.Uniform(-p_.local_search_step, p_.local_search_step);
      }
      Clamp01(&x);
    }
    EvaluateBatch(n, size_);
    if (stopped_) return;
    // Simulated annealing around this generation's best.
    if (p_.annealing_steps > 0) {
      const double cool = std::pow(p_.annealing_cooling, gen);
      double temperature = p_.annealing_temperature * ws_.fitness_[0] * cool;
      const double step = p_.annealing_step * cool;
      JointVector x = ws_.genes_[0], sa_best = x;
      double fx = ws_.fitness_[0], f_sa_best = fx;
      for (int k = 0; k < p_.annealing_steps; ++k) {
        JointVector y = x;
        for (int j = 0; j < 6; ++j) y[j] += rng_.Uniform(-step, step);
        Clamp01(&y);
        const double fy = Evaluate(y);
        if (stopped_) return;
        if (fy < fx || rng_.Uniform() < std::exp(-(fy - fx) / std::max(temperature, 1e-300))) {
          x = y;
          fx = fy;
          if (fx < f_sa_best) {
            f_sa_best = fx;
            sa_best = x;
          }
        }
        temperature *= p_.annealing_cooling;
      }
      ws_.genes_[size_] = sa_best;
      ws_.fitness_[size_] = f_sa_best;
      ++size_;
    }
    // Elitist selection: the best N of population 1 and the new individuals form the next
    // population 1.
    SelectBest(n);
  }

  // Keeps the n fittest of the pool in ws_.genes_[0, n), the best at 0; the order of the others
  // does not matter (mating pairs are shuffled).
  void SelectBest(int n) {
    const int m = size_;
    const int keep = std::min(n, m);
    // (fitness, index) pairs: the selection compares contiguous keys, not fitness_[order_[i]].
    auto& order = ws_.order_;
    for (int i = 0; i < m; ++i) order[i] = {ws_.fitness_[i], i};
    if (keep < m) std::nth_element(order.begin(), order.begin() + keep - 1, order.begin() + m);
    std::iter_swap(order.begin(), std::min_element(order.begin(), order.begin() + keep));
    for (int i = 0; i < keep; ++i) {
      ws_.sorted_genes_[i] = ws_.genes_[order[i].second];
      ws_.sorted_fitness_[i] = order[i].first;
    }
    ws_.genes_.swap(ws_.sorted_genes_);
    ws_.fitness_.swap(ws_.sorted_fitness_);
    size_ = keep;
  }

  const RobotModel& model_;
  const GaParams& p_;
  Rng& rng_;
  GaWorkspace& ws_;
  IkResult& result_;
  Eigen::Vector3d p_BT_mm_;
  Eigen::Vector3d rpy_target_;
  JointVector range_;
  double tabu_radius_ = 0.0;
  int size_ = 0;
  bool stopped_ = false;
  double best_ = 0.0;
  JointVector best_genes_ = JointVector::Constant(0.5);
};

PoseError ComputePoseError(const Eigen::Isometry3d& X_target, const Eigen::Isometry3d& X) {
  PoseError e;
  const Eigen::Vector3d dp = X.translation() - X_target.translation();
  e.position_m = dp.norm();
  e.position_l1_m = dp.cwiseAbs().sum();
  e.orientation_rad = RotationDistance(X_target.linear(), X.linear());
  const Eigen::Vector3d rpy_t = RpyFromRotation(X_target.linear());
  const Eigen::Vector3d rpy = RpyFromRotation(X.linear());
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = WrapPi(rpy[i] - rpy_t[i]);
    e.rpy_l1_rad += std::abs(d);
    d2 += RadToDeg(d) * RadToDeg(d);
  }
  e.fitness = (dp * 1e3).squaredNorm() + d2;
  return e;
}

void GaParams::Validate() const {
  GRASPKIT_CHECK_ARG(population_size >= 4, "ga.population_size must be >= 4, got ", population_size);
  GRASPKIT_CHECK_ARG(crossover_probability >= 0 && crossover_probability <= 1,
                     "ga.crossover_probability must be in [0, 1], got ", crossover_probability);
  GRASPKIT_CHECK_ARG(mutation_probability >= 0 && mutation_probability <= 1,
                     "ga.mutation_probability must be in [0, 1], got ", mutation_probability);
  GRASPKIT_CHECK_ARG(greedy_candidates >= 1, "ga.greedy_candidates must be >= 1, got ", greedy_candidates);
  GRASPKIT_CHECK_ARG(local_search_pull_probability >= 0 && local_search_pull_probability <= 1,
                     "ga.local_search_pull_probability must be in [0, 1], got ",
                     local_search_pull_probability);
  GRASPKIT_CHECK_ARG(local_search_step >= 0, "ga.local_search_step must be >= 0, got ", local_search_step);
  GRASPKIT_CHECK_ARG(annealing_steps >= 0, "ga.annealing_steps must be >= 0, got ", annealing_steps);
  GRASPKIT_CHECK_ARG(annealing_step > 0, "ga.annealing_step must be > 0, got ", annealing_step);
  GRASPKIT_CHECK_ARG(annealing_temperature > 0, "ga.annealing_temperature must be > 0, got ",
                     annealing_temperature);
  GRASPKIT_CHECK_ARG(annealing_cooling > 0 && annealing_cooling <= 1,
                     "ga.annealing_cooling must be in (0, 1], got ", annealing_cooling);
  GRASPKIT_CHECK_ARG(handover_fitness >= 0, "ga.handover_fitness must be >= 0, got ", handover_fitness);
  GRASPKIT_CHECK_ARG(max_generations >= 0, "ga.max_generations must be >= 0, got ", max_generations);
}

void NewtonParams::Validate() const {
  GRASPKIT_CHECK_ARG(position_tolerance_m > 0, "newton.position_tolerance_m must be > 0, got ",
                     position_tolerance_m);
  GRASPKIT_CHECK_ARG(orientation_tolerance_rad > 0, "newton.orientation_tolerance_rad must be > 0, got ",
                     orientation_tolerance_rad);
  GRASPKIT_CHECK_ARG(max_iterations >= 1, "newton.max_iterations must be >= 1, got ", max_iterations);
  GRASPKIT_CHECK_ARG(max_rejected_steps >= 1, "newton.max_rejected_steps must be >= 1, got ",
                     max_rejected_steps);
  GRASPKIT_CHECK_ARG(damping >= 0, "newton.damping must be >= 0, got ", damping);
  GRASPKIT_CHECK_ARG(max_step_rad > 0, "newton.max_step_rad must be > 0, got ", max_step_rad);
}

void GaNewtonParams::Validate() const {
  ga.Validate();
  newton.Validate();
  GRASPKIT_CHECK_ARG(max_rounds >= 1, "max_rounds must be >= 1, got ", max_rounds);
  GRASPKIT_CHECK_ARG(tabu_radius_rad >= 0, "tabu_radius_rad must be >= 0, got ", tabu_radius_rad);
}

void GaOnlyParams::Validate() const {
  ga.Validate();
  GRASPKIT_CHECK_ARG(position_tolerance_m > 0, "position_tolerance_m must be > 0, got ",
                     position_tolerance_m);
  GRASPKIT_CHECK_ARG(orientation_tolerance_rad > 0, "orientation_tolerance_rad must be > 0, got ",
                     orientation_tolerance_rad);
}

const char* ToString(IkStatus status) {
  switch (status) {
    case IkStatus::kSuccess:
      return "success";
    case IkStatus::kUnreachable:
      return "unreachable";
    case IkStatus::kNotConverged:
      return "not converged";
  }
  return "unknown";
}

IkResult GaNewtonIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const GaNewtonParams& params,
                    GaWorkspace* workspace) {
  params.Validate();
  CheckTarget(X_BT);
  IkResult result;
  if (BeyondReach(model, X_BT, &result)) return result;
  GaWorkspace local;
  Rng rng(params.seed);
  GaEngine ga(model, X_BT, params.ga, &rng, workspace != nullptr ? workspace : &local, &result);
  const auto never = [](double, const JointVector&) { return false; };
  // With the per-generation check (the paper's flow chart) the threshold is tested here.
  const auto below_a1 = [&](double f, const JointVector&) { return f < params.ga.handover_fitness; };
  PoseError best_error;
  best_error.position_m = std::numeric_limits<double>::infinity();
  JointVector best_q = JointVector::Zero();
  for (int round = 0; round < params.max_rounds; ++round) {
    double fitness = 0.0;
    const JointVector genes =
        params.ga.early_handover ? ga.Run(never, &fitness) : ga.Run(below_a1, &fitness);
    JointVector q = ga.ToJoints(genes);
    ++result.rounds;
    PoseError error;
    const bool converged = RunNewton(model, X_BT, params.newton, &q, &error, &result);
    if (converged || error.position_m < best_error.position_m) {
      best_error = error;
      best_q = q;
    }
    if (converged) {
      result.status = IkStatus::kSuccess;
      break;
    }
    ga.AddTabu(q, params.tabu_radius_rad);
  }
  result.q = best_q;
  result.error = best_error;
  if (!result) {
    std::ostringstream os;
    os << "not converged: " << result.rounds << " GA hand-overs, none reached "
       << params.newton.position_tolerance_m * 1e3 << " mm / "
       << RadToDeg(params.newton.orientation_tolerance_rad) << " deg within " << params.newton.max_iterations
       << " Newton iterations (best: " << Describe(best_error)
       << "); the pose may be unreachable within the joint limits";
    result.reason = os.str();
  }
  return result;
}

IkResult GaIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const GaOnlyParams& params,
              GaWorkspace* workspace) {
  params.Validate();
  CheckTarget(X_BT);
  IkResult result;
  if (BeyondReach(model, X_BT, &result)) return result;
  GaWorkspace local;
  Rng rng(params.seed);
  GaParams ga_params = params.ga;
  ga_params.early_handover = false;  // the GA alone never hands over
  GaEngine ga(model, X_BT, ga_params, &rng, workspace != nullptr ? workspace : &local, &result);
  const auto within_tolerance = [&](double, const JointVector& genes) {
    const PoseError e = ComputePoseError(X_BT, ForwardKinematics(model, ga.ToJoints(genes)));
    return e.position_l1_m < params.position_tolerance_m &&
           e.orientation_rad < params.orientation_tolerance_rad;
  };
  double fitness = 0.0;
  result.q = ga.ToJoints(ga.Run(within_tolerance, &fitness));
  result.error = ComputePoseError(X_BT, ForwardKinematics(model, result.q));
  if (result.error.position_l1_m < params.position_tolerance_m &&
      result.error.orientation_rad < params.orientation_tolerance_rad) {
    result.status = IkStatus::kSuccess;
  } else {
    std::ostringstream os;
    os << "not converged: the GA stopped after " << result.ga_generations << " generations at fitness "
       << fitness << " (" << Describe(result.error) << ")";
    result.reason = os.str();
  }
  return result;
}

IkResult NewtonIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q_seed,
                  const NewtonParams& params) {
  params.Validate();
  CheckTarget(X_BT);
  GRASPKIT_CHECK_ARG(q_seed.allFinite() && model.WithinLimits(q_seed, 1e-9), "seed joints [",
                     q_seed.transpose(), "] must be finite and within the joint limits of ", model.name());
  IkResult result;
  if (BeyondReach(model, X_BT, &result)) return result;
  result.q = q_seed;
  result.rounds = 1;
  if (RunNewton(model, X_BT, params, &result.q, &result.error, &result)) {
    result.status = IkStatus::kSuccess;
  } else {
    std::ostringstream os;
    os << "not converged: Newton from the seed did not reach " << params.position_tolerance_m * 1e3
       << " mm / " << RadToDeg(params.orientation_tolerance_rad) << " deg within " << params.max_iterations
       << " iterations (" << Describe(result.error) << ")";
    result.reason = os.str();
  }
  return result;
}

}  // namespace graspkit
