// graspkit detect-remote: detect's inputs, read and checked here as detect reads them, sent to a
// graspkit serve; its answer printed as detect prints (the same text and JSON, "server" added).
// A command of its own, not detect --server: detect's help is at its 15 options.
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/core/file_io.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/pipeline/detect_run.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#include "graspkit/serve/grasp_client.h"
#include "graspkit/serve/grasp_server.h"

namespace graspkit::cli {

void RegisterDetectRemote(CLI::App& app) {
  auto* cmd = app.add_subcommand("detect-remote", "detect on a graspkit serve: the same inputs, the same output");
  struct Opts {
    PipelineInputFiles files;  // the input's flags, as ReadPipelineInput takes them
    std::string server = "127.0.0.1:50051", token_file, ca, current, variant = "fused", objects = "mask";
    bool json = false, accurate = false;
  };
  auto o = std::make_shared<Opts>();
  PipelineInputFiles& f = o->files;
  f.depth_scale_name = kDepthScaleFlag;
  cmd->add_option("RGB", f.rgb, "Colour image")->required();
  cmd->add_option("--server", o->server, "host:port of graspkit serve (default 127.0.0.1:50051)");
  cmd->add_option("--token-file", o->token_file, "Send authorization: Bearer <the file's token>");
  cmd->add_option("--tls-ca", o->ca, "Use TLS, trusting this PEM certificate (the server's or its CA)");
  auto* depth = cmd->add_option("--depth", f.depth, "Depth image: float32 TIFF in metres, or 16-bit PNG");
  AddDepthScaleOption(cmd, f.depth_scale)->needs(depth);
  auto* camera = cmd->add_option("--camera", f.camera, "Camera intrinsics JSON");
  auto* hand_eye = cmd->add_option("--hand-eye", f.hand_eye, "Hand-eye JSON: the camera in the robot base");
  depth->needs(camera)->needs(hand_eye);
  camera->needs(depth);
  hand_eye->needs(depth);
  auto* robot = cmd->add_option("--robot", f.robot, "Plan the joints of this arm: ur5 or ur5e")->needs(depth);
  cmd->add_option("--tool-m", f.tool_m, "Flange to gripper centre, metres (default 0.15)")->check(FiniteRange(0.0, 0.5))->needs(robot);
  cmd->add_option("--current", o->current, "The arm's joints now, \"q1 ... q6\" in radians (default: home)")->needs(robot);
  cmd->add_option("--background", f.background, "Image of the empty scene: what matches it is ignored");
  cmd->add_option("--variant", o->variant, "Grasp per object: fused (default) or refined")->check(CLI::IsMember({"fused", "refined"}));
  cmd->add_flag("--accurate", o->accurate, "Four mirrored views and a zoomed second pass (detect --help)");
  cmd->add_option("--objects", o->objects, "Objects from the model's mask (default) or from depth")->check(CLI::IsMember({"mask", "depth"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    PipelineInputFiles& f = o->files;
    if (o->objects == "depth" && f.depth.empty()) throw UsageError("--objects depth needs --depth (with --camera and --hand-eye)");
    if (!o->current.empty()) {
      const std::vector<double> q = ParseNumbers(o->current, "--current", 6, "\"q1 ... q6\" (rad)");
      f.q_current = Eigen::Map<const JointVector>(q.data());
    }
    std::vector<std::string> warnings;
    const PipelineInput input = ReadPipelineInput(f, &warnings);
    PrintWarnings(warnings);
    serve::ClientParams c;
    c.address = o->server;
    if (!o->token_file.empty()) c.token = serve::TokenFromFileText(ReadFileToString(o->token_file), "--token-file " + o->token_file);
    if (!o->ca.empty()) c.tls_root_pem = ReadFileToString(o->ca);
    serve::DetectChoice choice;
    choice.variant = ParseGraspVariant(o->variant);
    choice.objects = ParseObjectSource(o->objects);
    choice.accurate = o->accurate;
    const v1::DetectResponse response = serve::GraspClient(c).Detect(serve::MakeDetectRequest(input, choice));
    // Printed by detect's own report: what was asked for as the run's parameters, the model as
    // the server describes it.
    DetectRunParams run;
    run.pipeline.variant = choice.variant;
    run.pipeline.objects = choice.objects;
    if (o->accurate) run.inference = nets::AccurateInference();
    run.accurate = o->accurate;
    run.top = choice.top;
    const DetectRunResult r{serve::ResultFromResponse(response), response.model().description()};
    nlohmann::json j = DetectRunJson(r, run, f.rgb.string());
    // What the server ran, in its own words: its checkpoint's file name, variant and inference.
    j["model"] = response.model().file();
    j["variant"] = response.variant();
    j["inference"] = response.inference();
    j["accurate"] = response.accurate();
    j["server"] = o->server;
    PrintReport(o->json, j, FormatDetectRun(r, run));
  });
}

}  // namespace graspkit::cli
