#include "graspkit/serve/grasp_client.h"

#include <chrono>
#include <cmath>

#include <grpcpp/grpcpp.h>

#include "graspkit/v1/grasp_service.grpc.pb.h"

namespace graspkit::serve {
namespace {

std::string CodeName(grpc::StatusCode code) {
  static const char* const kNames[] = {"OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED",
                                       "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION", "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL",
                                       "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  const int i = static_cast<int>(code);
  return i >= 0 && i < 17 ? kNames[i] : "code " + std::to_string(i);
}

}  // namespace

struct GraspClient::Impl {
  ClientParams params;
  std::unique_ptr<v1::GraspService::Stub> stub;

  void Prepare(grpc::ClientContext* ctx) const {
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::duration_cast<std::chrono::system_clock::duration>(
                          std::chrono::duration<double>(params.timeout_s)));
    if (!params.token.empty()) ctx->AddMetadata("authorization", "Bearer " + params.token);
  }
  void Check(const grpc::Status& s) const {
    if (s.ok()) return;
    throw ServiceError(s.error_code(), CodeName(s.error_code()),
                       OneLine(params.address + ": " + CodeName(s.error_code()) + ": " + s.error_message()));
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
  grpc::ClientContext ctx;
  impl_->Prepare(&ctx);
  v1::DetectResponse response;
  impl_->Check(impl_->stub->Detect(&ctx, request, &response));
  return response;
}

v1::PlanGraspResponse GraspClient::PlanGrasp(const v1::PlanGraspRequest& request) {
  grpc::ClientContext ctx;
  impl_->Prepare(&ctx);
  v1::PlanGraspResponse response;
  impl_->Check(impl_->stub->PlanGrasp(&ctx, request, &response));
  return response;
}

v1::ModelInfoResponse GraspClient::ModelInfo() {
  grpc::ClientContext ctx;
  impl_->Prepare(&ctx);
  v1::ModelInfoResponse response;
  impl_->Check(impl_->stub->ModelInfo(&ctx, v1::ModelInfoRequest{}, &response));
  return response;
}

}  // namespace graspkit::serve
