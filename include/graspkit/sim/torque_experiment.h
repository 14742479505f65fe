#pragma once
/// @file
/// The paper's torque experiment (§3.3, Fig 14): the object is fixed on the platform, the arm
/// grasps it with the oracle's angle plus a chosen angle error, and the platform's six-axis
/// sensor records the Z torque. An angle error makes the jaws meet the object off its
/// principal axis and twist it: the "harmful" Mz that the stage-2 angle correction reduces.

#include <string>
#include <vector>

#include "graspkit/sim/grasp_trial.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// Settings of the torque experiment. The statistics of a run cover the samples from the
/// start of closing to the end of the hold.
struct TorqueExperimentParams {
  std::string object = "screwdriver";               ///< A built-in object (objects.h).
  std::vector<double> angle_errors_deg{0.0, 10.0};  ///< One run each. @pre finite, not empty.
  double yaw_rad = 0.3;                             ///< The object's yaw on the platform. @pre finite.
  /// Where the object's centre of mass sits on the platform (P frame), metres; (0, 0) puts it
  /// over the sensor.
  double x_m = 0.0, y_m = 0.0;
  SceneParams scene;       ///< The cell; its `objects` are replaced by the one fixed object.
  GraspTrialParams trial;  ///< `lift` is forced off: the arm keeps gripping.

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// One run of the experiment.
struct TorqueRun {
  double angle_error_deg = 0.0;
  double peak_abs_mz_nm = 0.0;  ///< max |Mz| from the start of closing to the end.
  double mean_abs_mz_nm = 0.0;  ///< mean |Mz| over the same window.
  double close_start_s = 0.0;
  /// kSuccess: the fingers stopped on the object; kMissed: they closed on nothing;
  /// kUnreachable: no motion was made (see `message`).
  TrialOutcome outcome = TrialOutcome::kMissed;
  std::string message;  ///< Why the run failed (empty on success).
  double sim_time_s = 0.0, wall_time_s = 0.0;
  std::vector<WrenchSample> log;  ///< Every physics step from the start of the motion.
};

/// All runs of one object.
struct TorqueExperimentResult {
  std::string object;
  std::vector<TorqueRun> runs;
  std::vector<SkippedObject> skipped;  ///< The object set's folders left out (the params' scene).
  /// Whether some run gripped the object (without one there is no torque to compare).
  bool any_gripped() const {
    for (const TorqueRun& r : runs) {
      if (r.outcome == TrialOutcome::kSuccess) return true;
    }
    return false;
  }
  /// The first run that did not grip, or null.
  const TorqueRun* first_failure() const {
    for (const TorqueRun& r : runs) {
      if (r.outcome != TrialOutcome::kSuccess) return &r;
    }
    return nullptr;
  }
  /// Empty when some run gripped; else why none did: "no run gripped the banana (angle error 10
  /// deg: missed: ...)" — without a grip there is no torque to compare.
  std::string NoGripMessage() const;
};

/// Runs the experiment: one fresh scene a run, so the runs differ only in the angle error.
/// A grasp out of the arm's reach is a run with outcome kUnreachable (its message names the
/// pose, its log is empty and its torques zero); the other runs go on.
/// @throws std::invalid_argument for bad parameters or an unknown object.
/// @throws DataError as Scene (the cell's start pose out of reach, a MuJoCo error) and
///   OracleGrasp (the object outside the camera's view).
TorqueExperimentResult RunTorqueExperiment(const TorqueExperimentParams& params);

/// The text report of `graspkit sim torque`: peak and mean |Mz| and the grip outcome per angle
/// error; `cell` names the work cell (DescribeCell).
std::string FormatTorqueReport(const TorqueExperimentResult& result, const std::string& cell);

/// The sensor log of every run as CSV, one row a physics step: angle_error_deg, t_s,
/// t_from_close_s, fx_n, fy_n, fz_n, mx_nm, my_nm, mz_nm.
std::string TorqueCsv(const TorqueExperimentResult& result);

/// A gnuplot job for Mz over time, one curve an angle error (the Fig 14 analogue): the data file
/// `data_name` (one block a run that moved, every 10 ms) and a script that reads it and writes
/// `png_name` in its working folder.
struct TorquePlot {
  std::string data, script;
};
/// @throws DataError when no run moved the arm (all unreachable): nothing to plot.
TorquePlot TorquePlotScript(const TorqueExperimentResult& result, const std::string& data_name,
                            const std::string& png_name);

}  // namespace graspkit::sim
