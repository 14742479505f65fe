// graspkit ik: UR joint angles for a tool pose (SPEC §6, paper §3.3). The solving lives in
// graspkit::core (kinematics/ik_solve.h), the reports in graspkit_bench (bench/ik_bench.h); this
// file parses flags, calls them and prints. `bench ik` is cmd_bench_ik.cpp.
#include <stdexcept>

#include "commands.h"
#include "graspkit/core/kinematics/ik_solve.h"
#include "ik_bench.h"

namespace graspkit::cli {
namespace {

struct IkOptions {
  std::string robot = "ur5", pose, solver = "ga-newton", current;
  std::uint64_t seed = 1;
  bool degrees = false, json = false;
};

void RunIk(const IkOptions& o) {
  const RobotModel model = RobotModel::FromName(o.robot);
  const Eigen::Isometry3d X_BT = ParseToolPose(o.pose, "--pose", o.degrees);
  IkRequest request;
  request.solver = ParseIkSolver(o.solver);
  request.ga_newton.seed = o.seed;
  if (!o.current.empty()) {
    const std::vector<double> v = ParseNumbers(o.current, "--current", 6, "\"q1 ... q6\" (rad)");
    request.q_current = Eigen::Map<const JointVector>(v.data());
    if (!model.WithinLimits(request.q_current)) {
      throw UsageError("--current joints lie outside the " + model.name() + " joint limits: \"" + o.current +
                       "\"");
    }
  }
  const IkSolveResult s = SolveIk(model, X_BT, request);
  PrintReport(o.json, bench::IkSolveJson(model.name(), X_BT, s), bench::FormatIkSolveReport(model.name(), s));
  if (s.success()) return;
  throw std::runtime_error(
      "no IK solution for --pose \"" + o.pose +
      "\": " + (s.ik.reason.empty() ? "the answer misses the 0.001 mm / 0.1 deg tolerance" : s.ik.reason));
}

}  // namespace

void RegisterKinematics(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "ik",
      "Joint angles that put the tool at a pose: closed form, the paper's GA-Newton (section 3.3) or Newton");
  auto o = std::make_shared<IkOptions>();
  cmd->add_option("--robot", o->robot, "Arm: ur5 (the paper's) or ur5e")->capture_default_str();
  cmd->add_option(
         "--pose", o->pose,
         "\"x y z roll pitch yaw\": tool position in the base frame (m) and fixed-axis X-Y-Z angles, "
         "R = Rz(yaw) Ry(pitch) Rx(roll), in radians (degrees with --degrees)")
      ->required();
  cmd->add_flag("--degrees", o->degrees, "Read roll, pitch, yaw in degrees");
  cmd->add_option("--solver", o->solver, "analytic, ga-newton (the paper's) or newton")
      ->check(CLI::IsMember({"analytic", "ga-newton", "newton"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed of the GA")->check(Seed())->capture_default_str();
  cmd->add_option("--current", o->current,
                  "\"q1 ... q6\" (rad): the current joints; the analytic branch nearest them, Newton's start "
                  "(default all 0)");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] { RunIk(*o); });
}

}  // namespace graspkit::cli
