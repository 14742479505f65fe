#pragma once
/// @file
/// `graspkit demo`'s simulated run, for a C++ user: a packed table of built-in objects in the
/// simulated cell, the whole pipeline on the overhead camera's frame (stage 1, the objects, stage
/// 2, base-frame poses, IK), the best grasp executed and lifted (one ClutterStep), and the
/// pictures: the scene, the grasps drawn on it, the platform's Z torque over the execution
/// (gnuplot), and the label images the checks below are made on. Part of graspkit::benchmarks
/// with the nets layer; no printing.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/benchmarks/clutter.h"
#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit::sim {

/// The pipeline the demo runs without being told otherwise: the defaults with the objects from the
/// depth (ObjectSource::kDepth).
PipelineParams DefaultDemoPipelineParams();

/// What the simulated demo runs.
struct SimulatedDemoParams {
  SceneParams scene;        ///< The cell; its objects are replaced by the demo's table.
  int objects = 4;          ///< Objects on the table, drawn from ClutterObjectNames. @pre in [1, those that fit].
  std::uint32_t seed = 1;   ///< The table's objects and layout (ClutterLayout's round 0).
  /// The pipeline: model, detector options, variant. Its plan is fitted to the scene
  /// (PipelineParamsForScene). The objects come from the depth (ObjectSource::kDepth): on the
  /// simulated frames they measure better than the branch's mask (docs/simulation.md).
  PipelineParams pipeline = DefaultDemoPipelineParams();
  /// The pictures are written here: scene.png, grasps.png, scene_labels.png (the rendered
  /// segmentation: 0 background, k + 1 scene object k, 255 the robot), objects.png (the pipeline's
  /// objects, 16-bit: 0 background, ObjectGrasp::label) and, after an execution, torque.png.
  /// @pre an existing folder (the caller prepares it).
  std::filesystem::path out_dir;

  /// @throws std::invalid_argument naming the bad field (as ClutterParams::Validate).
  void Validate() const;
};

/// One of the pipeline's objects, checked against the simulator's truth.
struct DemoObject {
  ObjectGrasp grasp;
  /// The scene object most of its pixels render (its own), or none (background).
  std::optional<std::string> own;
  /// The scene object under its grasp centre, or none.
  std::optional<std::string> under_grasp;
  /// The grasp centre lies on its own scene object.
  bool grasp_on_own = false;
  /// The other scene objects its object box covers: more than 5 % of their rendered pixels.
  std::vector<std::string> box_covers;
};

/// What the simulated demo did.
struct SimulatedDemoResult {
  std::filesystem::path model;         ///< The checkpoint run.
  std::string detector;                ///< GraspPipeline::Describe().
  std::string cell;                    ///< DescribeCell of the scene.
  std::vector<std::string> scene_objects;
  std::string object_source;           ///< PipelineResult::object_source.
  std::vector<DemoObject> objects;     ///< The pipeline's objects, in its order.
  double pipeline_ms = 0, detection_ms = 0;
  ClutterStepResult step;              ///< The frame, the proposal and the execution.
  std::string executed_object;         ///< The scene object the best grasp was on; empty: none run.
  int executed = -1;                   ///< Index in `objects` of the grasp run, −1: none.
  std::vector<std::string> lifted;     ///< Scene objects that came up.
  double peak_abs_mz_nm = 0;           ///< From the start of closing.
  std::vector<std::filesystem::path> files;        ///< The pictures: scene, grasps, torque.
  std::vector<std::filesystem::path> label_files;  ///< scene_labels.png, objects.png.
  std::string plot_skipped;            ///< Why torque.png is missing (no gnuplot), empty otherwise.
};

/// Builds the table, runs the pipeline and the best grasp, writes the pictures.
/// @throws std::invalid_argument as SimulatedDemoParams::Validate; DataError for a model that does
///   not load, a renderer that does not start, or an output that cannot be written.
SimulatedDemoResult RunSimulatedDemo(const SimulatedDemoParams& params);

/// The gnuplot script and data of Mz over the execution, the start of closing marked: the script
/// reads `data_name` and writes `png_name`.
std::pair<std::string, std::string> ExecutionTorquePlot(const GraspTrialResult& trial, const std::string& object,
                                                        const std::string& data_name, const std::string& png_name);

/// {"model", "scene_objects", "object_source", "objects": [ObjectGraspToJson + "scene_object",
///  "own_object", "grasp_on_own", "box_covers"], "executed": null or {"object", "lifted",
///  "lifted_objects", "outcome", "peak_abs_mz_nm", "joints_rad"}, "failure", "planning_ms",
///  "files", "label_files", "plot_skipped"}.
nlohmann::json SimulatedDemoJson(const SimulatedDemoResult& result);

/// The demo's report as `graspkit demo` prints it.
std::string FormatSimulatedDemo(const SimulatedDemoResult& result, std::uint32_t seed);

/// "theta1 A deg -> theta2 B deg -> C deg (fused)": how an object's angle was chosen.
std::string AngleText(const ObjectGrasp& object);

}  // namespace graspkit::sim
