#include "graspkit/sim/torque_experiment.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/text.h"
#include "graspkit/sim/grasp_source.h"

namespace graspkit::sim {

void TorqueExperimentParams::Validate() const {
  CellObject(scene, object);  // throws for an unknown name
  GRASPKIT_CHECK_ARG(!angle_errors_deg.empty(), "the torque experiment needs at least one angle error");
  for (double e : angle_errors_deg) {
    GRASPKIT_CHECK_ARG(std::isfinite(e) && std::abs(e) <= 90.0,
                       "angle error must be finite and within ±90°, got ", e);
  }
  GRASPKIT_CHECK_ARG(std::isfinite(yaw_rad) && std::isfinite(x_m) && std::isfinite(y_m),
                     "object placement must be finite");
  trial.Validate();
}

std::string TorqueExperimentResult::NoGripMessage() const {
  const TorqueRun* failed = first_failure();
  if (any_gripped() || failed == nullptr) return {};
  std::string t;
  Appendf(&t, "no run gripped the %s (angle error %g deg: %s%s%s)", object.c_str(), failed->angle_error_deg,
          ToString(failed->outcome), failed->message.empty() ? "" : ": ", failed->message.c_str());
  return t;
}

TorqueExperimentResult RunTorqueExperiment(const TorqueExperimentParams& params) {
  params.Validate();
  TorqueExperimentResult result;
  result.object = params.object;
  result.skipped = params.scene.object_set.skipped;
  ObjectPlacement placement;
  placement.model = CellObject(params.scene, params.object);
  placement.fixed = true;
  placement.yaw_rad = params.yaw_rad;
  // Put the centre of mass over the sensor axis (or where asked): the jaws' forces then pass
  // through it and only their twist shows in Mz. The object's frame goes where the centre of
  // mass should be, a probe scene measures how far the compiled centre of mass lies from there,
  // and the frame is shifted by that much. Measured by MuJoCo, so it also holds for the
  // high-fidelity meshes; the offset does not depend on the placement, so one shift is exact.
  placement.x_m = params.x_m;
  placement.y_m = params.y_m;
  SceneParams sp = params.scene;
  sp.objects = {placement};
  {
    const Scene probe(sp);
    const Eigen::Vector2d error = probe.ObjectCom(0).head<2>() - probe.params().platform.p_BP.head<2>() -
                                  Eigen::Vector2d(params.x_m, params.y_m);
    placement.x_m -= error.x();
    placement.y_m -= error.y();
    sp.objects = {placement};
  }
  GraspTrialParams tp = params.trial;
  tp.lift = false;

  for (double error_deg : params.angle_errors_deg) {
    Scene scene(sp);
    OracleParams op;
    op.angle_offset_rad = DegToRad(error_deg);
    const GraspCandidate c = OracleGrasp(scene, 0, op);
    const GripperPose pose = GraspToBaseAtDepth(c.grasp, *c.depth_m, scene.camera(), scene.X_BC());
    // An unreachable grasp is an outcome of this cell, not a bad argument: it is recorded in
    // the run (no motion, so no samples and zero torques).
    GraspTrialResult r = RunGraspTrial(scene, 0, pose, tp);
    TorqueRun run;
    run.angle_error_deg = error_deg;
    const TorqueStats s = ZTorqueStats(r.log, r.close_start_s);
    run.peak_abs_mz_nm = s.peak_abs_mz_nm;
    run.mean_abs_mz_nm = s.mean_abs_mz_nm;
    run.close_start_s = r.close_start_s;
    run.outcome = r.outcome;
    run.message = r.message;
    run.sim_time_s = r.end_s;
    run.wall_time_s = r.wall_time_s;
    run.log = std::move(r.log);
    result.runs.push_back(std::move(run));
  }
  return result;
}

std::string FormatTorqueReport(const TorqueExperimentResult& r, const std::string& cell) {
  std::string out;
  Appendf(&out, "graspkit sim torque: %s fixed on the platform, %s\n", r.object.c_str(), cell.c_str());
  Appendf(&out, "%-18s %-16s %-16s %s\n", "angle error (deg)", "peak |Mz| (N m)", "mean |Mz| (N m)", "grip");
  for (const TorqueRun& run : r.runs) {
    Appendf(&out, "%-18g %-16.4f %-16.4f %s%s%s\n", run.angle_error_deg, run.peak_abs_mz_nm,
            run.mean_abs_mz_nm, ToString(run.outcome), run.message.empty() ? "" : ": ", run.message.c_str());
  }
  Appendf(&out, "(|Mz| from the start of closing to the end of a 1 s hold)\n");
  return out;
}

std::string TorqueCsv(const TorqueExperimentResult& r) {
  std::ostringstream os;
  os << "angle_error_deg,t_s,t_from_close_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n";
  char line[256];
  for (const TorqueRun& run : r.runs) {
    for (const WrenchSample& w : run.log) {
      const auto& f = w.wrench.force_N;
      const auto& m = w.wrench.torque_Nm;
      std::snprintf(line, sizeof line, "%g,%.4f,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", run.angle_error_deg,
                    w.t, w.t - run.close_start_s, f.x(), f.y(), f.z(), m.x(), m.y(), m.z());
      os << line;
    }
  }
  return os.str();
}

TorquePlot TorquePlotScript(const TorqueExperimentResult& r, const std::string& data_name,
                            const std::string& png_name) {
  // One data block (two blank lines apart) a run that moved; gnuplot skips leading blank lines,
  // so a run without samples (unreachable) gets no block and no curve rather than an empty one.
  std::ostringstream data, curves;
  int blocks = 0;
  for (const TorqueRun& run : r.runs) {
    if (run.log.empty()) continue;
    for (size_t i = 0; i < run.log.size(); i += 5) {  // every 10 ms is plenty for a plot
      const double t = run.log[i].t - run.close_start_s;
      if (t >= -0.3) data << t << " " << run.log[i].wrench.torque_Nm.z() << "\n";
    }
    data << "\n\n";
    char title[64];
    std::snprintf(title, sizeof title, "angle error %g deg", run.angle_error_deg);
    curves << (blocks ? ", " : "") << "'" << data_name << "' index " << blocks
           << " using 1:2 with lines lw 2 title '" << title << "'";
    ++blocks;
  }
  GRASPKIT_CHECK_DATA(blocks > 0, "--plot: no run moved the arm (all unreachable), nothing to plot");
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,520 font ',11'\nset output '" << png_name << "'\n"
     << "set title \"Platform Z torque while grasping the " << r.object << " (fixed)\"\n"
     << "set xlabel 'time from the start of closing (s)'\nset ylabel 'M_z (N m)'\nset grid\n"
     << "set key top right\nplot " << curves.str() << "\n";
  return {data.str(), gp.str()};
}

}  // namespace graspkit::sim
