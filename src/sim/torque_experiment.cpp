#include "graspkit/sim/torque_experiment.h"

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/grasp_source.h"

namespace graspkit::sim {

void TorqueExperimentParams::Validate() const {
  BuiltinObject(object);  // throws for an unknown name
  GRASPKIT_CHECK_ARG(!angle_errors_deg.empty(), "the torque experiment needs at least one angle error");
  for (double e : angle_errors_deg) {
    GRASPKIT_CHECK_ARG(std::isfinite(e) && std::abs(e) <= 90.0,
                       "angle error must be finite and within ±90°, got ", e);
  }
  GRASPKIT_CHECK_ARG(std::isfinite(yaw_rad) && std::isfinite(x_m) && std::isfinite(y_m),
                     "object placement must be finite");
  trial.Validate();
}

TorqueExperimentResult RunTorqueExperiment(const TorqueExperimentParams& params) {
  params.Validate();
  TorqueExperimentResult result;
  result.object = params.object;
  ObjectPlacement placement;
  placement.model = BuiltinObject(params.object);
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

}  // namespace graspkit::sim
