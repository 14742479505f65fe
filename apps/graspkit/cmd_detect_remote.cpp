// graspkit detect-remote: detect's inputs, read and checked here as detect reads them, sent to a
// graspkit serve; its answer printed as detect prints (the same text and JSON, "server" added).
// A command of its own, not detect --server: detect's help is at its 15 options.
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/core/file_io.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#include "graspkit/serve/grasp_client.h"
#include "graspkit/serve/grasp_server.h"

namespace graspkit::cli {

void RegisterDetectRemote(CLI::App& app) {
  auto* cmd = app.add_subcommand("detect-remote", "detect on a graspkit serve: the same inputs, the same output");
  struct Opts {
    InputFlags input;            // RGB, --depth, ..., --background
    serve::ClientParams client;  // --server
    std::string token_file, ca, variant = "fused", objects = "mask";
    bool json = false, accurate = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("RGB", o->input.files.rgb, "Colour image")->required();
  cmd->add_option("--server", o->client.address, "host:port of graspkit serve (default 127.0.0.1:50051)");
  cmd->add_option("--token-file", o->token_file, "Send authorization: Bearer <the file's token>");
  cmd->add_option("--tls-ca", o->ca, "Use TLS, trusting this PEM certificate (the server's or its CA)");
  o->input.Add(cmd);
  cmd->add_option("--variant", o->variant, "Grasp per object: fused (default) or refined")->check(CLI::IsMember({"fused", "refined"}));
  cmd->add_flag("--accurate", o->accurate, "Four mirrored views and a zoomed second pass (detect --help)");
  cmd->add_option("--objects", o->objects, "Objects from the model's mask (default) or from depth")->check(CLI::IsMember({"mask", "depth"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    if (o->objects == "depth" && o->input.files.depth.empty())
      throw UsageError("--objects depth needs --depth (with --camera and --hand-eye)");
    const PipelineInput input = o->input.Read();
    serve::ClientParams& c = o->client;
    if (!o->token_file.empty())
      c.token = serve::TokenFromFileText(ReadFileToString(o->token_file), "--token-file " + o->token_file);
    if (!o->ca.empty()) c.tls_root_pem = ReadFileToString(o->ca);
    serve::DetectChoice choice;
    choice.variant = ParseGraspVariant(o->variant);
    choice.objects = ParseObjectSource(o->objects);
    choice.accurate = o->accurate;
    const v1::DetectResponse response = serve::GraspClient(c).Detect(serve::MakeDetectRequest(input, choice));
    const serve::DetectReport report =
        serve::ReportDetectResponse(response, choice, o->input.files.rgb.string(), c.address);
    PrintReport(o->json, report.json, report.text);
  });
}

}  // namespace graspkit::cli
