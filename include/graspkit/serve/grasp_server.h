#pragma once
/// @file
/// `graspkit serve`: the pipeline behind the gRPC service of proto/graspkit/v1/grasp_service.proto,
/// with the standard grpc.health.v1 health service beside it.
///
/// Each worker owns its detector and takes calls from one bounded queue: a call that finds the
/// queue full is answered RESOURCE_EXHAUSTED at once; a call cancelled or past its deadline while
/// it waits is dropped unrun. Bad requests are INVALID_ARGUMENT before any pixel is decoded
/// (request_convert.h). With a token, every GraspService call needs `authorization: Bearer
/// <token>` (compared in constant time; the token is never logged); the health service answers
/// without it, so that an orchestrator's probe needs no secret. No LibTorch and no gRPC header here.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "graspkit/nets/grasp_detector.h"
#include "graspkit/serve/request_convert.h"

namespace graspkit::serve {

/// One answered call, as the server reports it (ServerParams::on_request).
struct RequestLog {
  std::string method;       ///< "Detect", "PlanGrasp", "ModelInfo".
  std::string status;       ///< The gRPC status code's name: "OK", "INVALID_ARGUMENT", ...
  std::string message;      ///< The status message (empty when OK).
  double latency_ms = 0.0;  ///< Arrival to answer.
  double queue_ms = 0.0;    ///< Waiting for a worker (Detect).
  std::string peer;         ///< "ipv4:127.0.0.1:40502".
};

/// One line: "Detect OK 41.3 ms (queue 0.2 ms) peer ipv4:127.0.0.1:40502", the message after a
/// colon when not OK.
std::string FormatRequestLog(const RequestLog& log);

/// Whether `given` equals `expected`, in a time that depends only on expected's length.
bool TokenMatches(std::string_view expected, std::string_view given);

/// How the server runs.
struct ServerParams {
  /// host:port to listen on; port 0 picks a free one (GraspServer::port()). Loopback by default.
  std::string listen = "127.0.0.1:50051";
  /// The checkpoint each worker loads (nets::ResolveModelPath's result). Ignored with make_detector.
  std::filesystem::path model;
  /// A detector of the caller's instead of the model (tests): called once per worker, and again
  /// for a worker's first `accurate` call (with `accurate` true).
  std::function<std::unique_ptr<nets::GraspDetector>(bool accurate)> make_detector;
  int workers = 1;             ///< Detectors, each on its own thread. @pre in [1, 64].
  /// LibTorch intra-op threads (process-wide); 0: the cores over the workers, at least 1.
  int threads = 0;
  int max_queue = 16;          ///< Calls waiting for a worker beyond those running. @pre in [1, 100000].
  std::string token;           ///< Empty: no authentication. @pre no line break.
  /// TLS from PEM text: both or neither. Neither: plaintext.
  std::string tls_cert_pem, tls_key_pem;
  std::int64_t max_message_bytes = 64ll << 20;  ///< Larger requests: RESOURCE_EXHAUSTED. @pre in [1 KiB, 2 GiB).
  RequestLimits limits;        ///< Largest images.
  double grace_s = 10.0;       ///< Shutdown: how long calls in flight may take to finish. @pre ≥ 0.
  /// Called once per answered call, from the thread that answers (keep it short, thread-safe).
  std::function<void(const RequestLog&)> on_request;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The running server: listening once constructed, until Shutdown (or destruction).
class GraspServer {
 public:
  /// Loads a detector per worker, then binds and starts.
  /// @throws DataError when the model is missing or corrupt, or when `listen` cannot be bound
  ///   (naming it); std::invalid_argument for bad params or PEM that does not parse.
  explicit GraspServer(ServerParams params);
  ~GraspServer();
  GraspServer(const GraspServer&) = delete;
  GraspServer& operator=(const GraspServer&) = delete;

  /// The port bound (the one picked for port 0).
  int port() const;
  /// The detector's description, the checkpoint's file name and CRC-32.
  const v1::ModelIdentity& model() const;
  /// Stops accepting calls, lets those in flight finish within grace_s (then cancels them),
  /// drops what is still queued, stops the workers. Idempotent; blocks until done.
  void Shutdown();

  struct Impl;  // grasp_server.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspkit::serve

namespace graspkit::serve {

/// Drops gRPC's own log lines (gpr_log), which would otherwise reach stderr beside the command
/// line's one-line errors; the server reports each call itself (ServerParams::on_request).
void SilenceGrpcLogs();

/// One line of `graspkit serve`'s log (stderr), without its newline:
/// "I 2026-12-25T06:40:12Z graspkit serve: TEXT", the time now in UTC.
std::string ServeLogLine(const std::string& text);

/// What a started server logs first: "listening on LISTEN, port N (MODEL FILE, W worker(s), queue
/// Q, plaintext|TLS, no token|token)".
std::string DescribeListening(const ServerParams& params, const GraspServer& server);

/// A token file's text without its trailing white space.
/// @throws std::invalid_argument naming `what` when nothing is left or a line break remains.
std::string TokenFromFileText(const std::string& text, const std::string& what);

}  // namespace graspkit::serve
