// graspkit detect-remote: detect's inputs, read and checked here as detect reads them, sent to a
// graspkit serve; its answer printed as detect prints (the same text and JSON, "server" added).
// A command of its own, not detect --server: detect's help is at its 15 options.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/core/file_io.h"

#ifdef GRASPKIT_HAS_SERVE
#include "graspkit/nets/inference_detector.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#include "graspkit/serve/grasp_client.h"
#include "graspkit/serve/grasp_server.h"

namespace graspkit::cli {

void RegisterDetectRemote(CLI::App& app) {
  auto* cmd = app.add_subcommand("detect-remote", "detect on a graspkit serve: the same inputs, the same output");
  struct Opts {
    PipelineInputFiles files;
    std::string rgb, server = "127.0.0.1:50051", token_file, ca, current, variant = "fused", objects = "mask";
    std::string depth, camera, hand_eye, background;
    bool json = false, accurate = false;
  };
  auto o = std::make_shared<Opts>();
  PipelineInputFiles& f = o->files;
  f.depth_scale_name = kDepthScaleFlag;  // as detect names it in its depth errors
  cmd->add_option("RGB", o->rgb, "Colour image")->required();
  cmd->add_option("--server", o->server, "host:port of graspkit serve (default 127.0.0.1:50051)");
  cmd->add_option("--token-file", o->token_file, "Send authorization: Bearer <the file's token>");
  cmd->add_option("--tls-ca", o->ca, "Use TLS, trusting this PEM certificate (the server's or its CA)");
  auto* depth = cmd->add_option("--depth", o->depth, "Depth image: float32 TIFF in metres, or 16-bit PNG");
  AddDepthScaleOption(cmd, f.depth_scale)->needs(depth);
  auto* camera = cmd->add_option("--camera", o->camera, "Camera intrinsics JSON");
  auto* hand_eye = cmd->add_option("--hand-eye", o->hand_eye, "Hand-eye JSON: the camera in the robot base");
  depth->needs(camera)->needs(hand_eye);
  camera->needs(depth);
  hand_eye->needs(depth);
  auto* robot = cmd->add_option("--robot", f.robot, "Plan the joints of this arm: ur5 or ur5e")->needs(depth);
  cmd->add_option("--tool-m", f.tool_m, "Flange to gripper centre, metres (default 0.15)")->check(FiniteRange(0.0, 0.5))->needs(robot);
  cmd->add_option("--current", o->current, "The arm's joints now, \"q1 ... q6\" in radians (default: home)")->needs(robot);
  cmd->add_option("--background", o->background, "Image of the empty scene: what matches it is ignored");
  cmd->add_option("--variant", o->variant, "Grasp per object: fused (default) or refined")->check(CLI::IsMember({"fused", "refined"}));
  cmd->add_flag("--accurate", o->accurate, "Four mirrored views and a zoomed second pass (detect --help)");
  cmd->add_option("--objects", o->objects, "Objects from the model's mask (default) or from depth")->check(CLI::IsMember({"mask", "depth"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    if (o->objects == "depth" && o->depth.empty()) throw UsageError("--objects depth needs --depth (with --camera and --hand-eye)");
    o->files.rgb = o->rgb;
    o->files.depth = o->depth;
    o->files.camera = o->camera;
    o->files.hand_eye = o->hand_eye;
    o->files.background = o->background;
    if (!o->current.empty()) {
      const std::vector<double> q = ParseNumbers(o->current, "--current", 6, "\"q1 ... q6\" (rad)");
      o->files.q_current = Eigen::Map<const JointVector>(q.data());
    }
    std::vector<std::string> warnings;
    const PipelineInput input = ReadPipelineInput(o->files, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "graspkit: warning: %s\n", w.c_str());
    serve::ClientParams c;
    c.address = o->server;
    if (!o->token_file.empty()) c.token = serve::TokenFromFileText(ReadFileToString(o->token_file), "--token-file " + o->token_file);
    if (!o->ca.empty()) c.tls_root_pem = ReadFileToString(o->ca);
    serve::DetectChoice choice;
    choice.variant = ParseGraspVariant(o->variant);
    choice.objects = ParseObjectSource(o->objects);
    choice.accurate = o->accurate;
    const v1::DetectResponse response = serve::GraspClient(c).Detect(serve::MakeDetectRequest(input, choice));
    const PipelineResult r = serve::ResultFromResponse(response);
    if (!o->json) {
      std::printf("%s, variant %s\n%s", response.model().description().c_str(), response.variant().c_str(),
                  FormatPipelineResult(r, choice.top).c_str());
      return;
    }
    const nets::InferenceOptions inference = o->accurate ? nets::AccurateInference() : nets::InferenceOptions{};
    nlohmann::json j = PipelineResultToJson(r, choice.top);
    j["image"] = o->rgb;
    j["model"] = response.model().file();
    j["variant"] = response.variant();
    j["inference"] = response.inference();
    j["accurate"] = response.accurate();
    j["tta"] = nets::ToString(inference.tta);
    j["zoom"] = {{"mode", nets::ToString(inference.zoom.mode)}};
    j["output"] = nullptr;
    j["server"] = o->server;
    PrintJson(j);
  });
}

}  // namespace graspkit::cli
#endif
