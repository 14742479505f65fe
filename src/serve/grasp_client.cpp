#include "graspkit/serve/grasp_client.h"

#include <chrono>
#include <cmath>

#include <grpcpp/grpcpp.h>

#include "graspkit/nets/inference_detector.h"
#include "graspkit/pipeline/detect_run.h"
#include "graspkit/v1/grasp_service.grpc.pb.h"
#include "status_code.h"

namespace graspkit::serve {

std::string StatusCodeName(int code) {
  static const char* const kNames[] = {"OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED",
                                       "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION", "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL",
                                       "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  return code >= 0 && code < 17 ? kNames[code] : "code " + std::to_string(code);
}

struct GraspClient::Impl {
  ClientParams params;
  std::unique_ptr<v1::GraspService::Stub> stub;

  // One unary call with the deadline and the token; a status other than OK is a ServiceError.
  template <class Response, class Request, class Method>
  Response Call(Method method, const Request& request) const {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() +
                     std::chrono::duration_cast<std::chrono::system_clock::duration>(
                         std::chrono::duration<double>(params.timeout_s)));
    if (!params.token.empty()) ctx.AddMetadata("authorization", "Bearer " + params.token);
    Response response;
    const grpc::Status s = (stub.get()->*method)(&ctx, request, &response);
    if (!s.ok()) {
      const std::string name = StatusCodeName(s.error_code());
      throw ServiceError(s.error_code(), name, OneLine(params.address + ": " + name + ": " + s.error_message()));
    }
    return response;
  }
};

GraspClient::GraspClient(const ClientParams& params) : impl_(std::make_unique<Impl>()) {
  GRASPKIT_CHECK_ARG(!params.address.empty(), "the server's address is empty");
  GRASPKIT_CHECK_ARG(std::isfinite(params.timeout_s) && params.timeout_s > 0, "the timeout must be > 0 s, got ",
                     params.timeout_s);
  impl_->params = params;
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!params.tls_root_pem.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = params.tls_root_pem;
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  impl_->stub = v1::GraspService::NewStub(grpc::CreateCustomChannel(params.address, credentials, args));
}

GraspClient::~GraspClient() = default;

v1::DetectResponse GraspClient::Detect(const v1::DetectRequest& request) {
  return impl_->Call<v1::DetectResponse>(&v1::GraspService::Stub::Detect, request);
}

v1::PlanGraspResponse GraspClient::PlanGrasp(const v1::PlanGraspRequest& request) {
  return impl_->Call<v1::PlanGraspResponse>(&v1::GraspService::Stub::PlanGrasp, request);
}

v1::ModelInfoResponse GraspClient::ModelInfo() {
  return impl_->Call<v1::ModelInfoResponse>(&v1::GraspService::Stub::ModelInfo, v1::ModelInfoRequest{});
}

DetectReport ReportDetectResponse(const v1::DetectResponse& response, const DetectChoice& choice,
                                  const std::string& image, const std::string& address) {
  DetectRunParams run;  // what was asked for; the model as the server describes it
  run.pipeline.variant = choice.variant;
  run.pipeline.objects = choice.objects;
  if (choice.accurate) run.inference = nets::AccurateInference();
  run.accurate = choice.accurate;
  run.top = choice.top;
  const DetectRunResult r{ResultFromResponse(response), response.model().description()};
  DetectReport report{DetectRunJson(r, run, image), FormatDetectRun(r, run)};
  // What the server ran, in its own words: its checkpoint's file name, variant and inference.
  report.json["model"] = response.model().file();
  report.json["variant"] = response.variant();
  report.json["inference"] = response.inference();
  report.json["accurate"] = response.accurate();
  report.json["server"] = address;
  return report;
}

}  // namespace graspkit::serve
