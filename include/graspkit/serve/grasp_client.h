#pragma once
/// @file
/// A C++ client of `graspkit serve` (what `graspkit detect-remote` and `graspkit-lab bench
/// serve` use). No gRPC header here.

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "graspkit/serve/request_convert.h"
#include "graspkit/v1/grasp_service.pb.h"

namespace graspkit::serve {

/// A call the server (or the channel) answered with another status than OK. A DataError, so
/// that the command line exits 1 with its one line.
class ServiceError : public DataError {
 public:
  ServiceError(int code, std::string code_name, const std::string& message)
      : DataError(message), code_(code), code_name_(std::move(code_name)) {}
  int code() const { return code_; }                     ///< grpc::StatusCode.
  const std::string& code_name() const { return code_name_; }  ///< "INVALID_ARGUMENT", ...

 private:
  int code_;
  std::string code_name_;
};

/// Where and how to call.
struct ClientParams {
  std::string address = "127.0.0.1:50051";  ///< host:port.
  std::string token;                        ///< Sent as `authorization: Bearer <token>` when not empty.
  /// TLS: the PEM of the certificate authority (or the server's self-signed certificate) to trust.
  /// Empty: plaintext.
  std::string tls_root_pem;
  double timeout_s = 60.0;                  ///< Each call's deadline. @pre > 0.
};

/// One channel to a server; calls may come from several threads at once.
class GraspClient {
 public:
  /// @throws std::invalid_argument for a bad timeout or an empty address.
  explicit GraspClient(const ClientParams& params);
  ~GraspClient();

  /// @throws ServiceError "<address>: <CODE>: <message>".
  v1::DetectResponse Detect(const v1::DetectRequest& request);
  v1::PlanGraspResponse PlanGrasp(const v1::PlanGraspRequest& request);
  v1::ModelInfoResponse ModelInfo();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A Detect answer reported as `graspkit detect` reports its own run (pipeline/detect_run.h
/// DetectRunJson, FormatDetectRun): `choice` as the run's parameters; in the JSON the model's
/// file, variant and inference as the server describes them, and "server": `address`.
struct DetectReport {
  nlohmann::json json;
  std::string text;
};
/// @throws std::invalid_argument as ResultFromResponse.
DetectReport ReportDetectResponse(const v1::DetectResponse& response, const DetectChoice& choice,
                                  const std::string& image, const std::string& address);

}  // namespace graspkit::serve
