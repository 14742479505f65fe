#pragma once
/// @file
/// One object's result as `graspkit detect` prints it. As JSON (`--json`, for programs that
/// pass results on): {"label", "status", "reason", "grasp": {"x","y","w","h","theta_deg","score"} | null,
/// "score", "position_base_m": [3] | null, "rpy_base_deg": [3] | null, "opening_m" | null,
/// "pre_grasp_joints_rad": [6] | null, "joints_rad": [6] | null}. Positions in metres in the base
/// frame B, angles in degrees (rpy about B's axes), joints in radians; null where the pipeline
/// stopped before that part (the status says why).

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit {

nlohmann::json ObjectGraspToJson(const ObjectGrasp& object);

/// As text: "object L: status (reason)", then the base-frame pose and the joints (degrees) when
/// the pipeline got that far.
std::string FormatObjectGrasp(const ObjectGrasp& object);

}  // namespace graspkit
