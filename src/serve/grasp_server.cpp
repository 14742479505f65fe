#include "graspkit/serve/grasp_server.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include <grpc/support/log.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "graspkit/core/checksum.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/text.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/v1/grasp_service.grpc.pb.h"
#include "status_code.h"

namespace graspkit::serve {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kServiceName = "graspkit.v1.GraspService";

double MsSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// A detector the pipeline of one call borrows from its worker (the pipeline owns its detector).
class BorrowedDetector final : public nets::GraspDetector {
 public:
  explicit BorrowedDetector(nets::GraspDetector& d) : d_(d) {}
  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, nets::DetectionTiming* t) override { return d_.DetectTimed(bgr, t); }
  nets::DetectionOutput DetectAll(const cv::Mat& bgr, nets::DetectionTiming* t) override { return d_.DetectAll(bgr, t); }
  bool HasSegmentation() const override { return d_.HasSegmentation(); }
  bool HasObjectBoxes() const override { return d_.HasObjectBoxes(); }
  std::string Describe() const override { return d_.Describe(); }
  const nets::ModelConfig& config() const override { return d_.config(); }

 private:
  nets::GraspDetector& d_;
};

// The one status a failed call gets: what the caller sent is INVALID_ARGUMENT, anything else INTERNAL.
grpc::Status StatusOf(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::invalid_argument& x) {
    return {grpc::INVALID_ARGUMENT, OneLine(x.what())};
  } catch (const DataError& x) {
    return {grpc::INVALID_ARGUMENT, OneLine(x.what())};
  } catch (const std::exception& x) {
    return {grpc::INTERNAL, OneLine(x.what())};
  }
}

}  // namespace

std::string FormatRequestLog(const RequestLog& l) {
  std::string s;
  Appendf(&s, "%s %s %.1f ms", l.method.c_str(), l.status.c_str(), l.latency_ms);
  if (l.method == "Detect") Appendf(&s, " (queue %.1f ms)", l.queue_ms);
  Appendf(&s, " peer %s", l.peer.c_str());
  if (!l.message.empty()) Appendf(&s, ": %s", OneLine(l.message).c_str());
  return s;
}

bool TokenMatches(std::string_view expected, std::string_view given) {
  unsigned diff = expected.size() == given.size() ? 0u : 1u;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    diff |= static_cast<unsigned char>(expected[i]) ^ g;
  }
  return diff == 0;
}

void SilenceGrpcLogs() {
  gpr_set_log_function([](gpr_log_func_args*) {});
}

std::string ServeLogLine(const std::string& text) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char now[32];
  std::strftime(now, sizeof now, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return "I " + std::string(now) + " graspkit serve: " + text;
}

std::string DescribeListening(const ServerParams& p, const GraspServer& server) {
  std::string s;
  Appendf(&s, "listening on %s, port %d (%s, %d worker(s), queue %d, %s, %s)", p.listen.c_str(),
          server.port(), server.model().file().c_str(), p.workers, p.max_queue,
          p.tls_cert_pem.empty() ? "plaintext" : "TLS", p.token.empty() ? "no token" : "token");
  return s;
}

std::string TokenFromFileText(const std::string& text, const std::string& what) {
  std::string token = text;
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  GRASPKIT_CHECK_ARG(!token.empty(), what, ": the token file is empty");
  GRASPKIT_CHECK_ARG(token.find_first_of("\r\n") == std::string::npos, what, ": the token must be one line");
  return token;
}

void ServerParams::Validate() const {
  GRASPKIT_CHECK_ARG(!listen.empty(), "listen: an address host:port is required");
  GRASPKIT_CHECK_ARG(workers >= 1 && workers <= 64, "workers must be in [1, 64], got ", workers);
  GRASPKIT_CHECK_ARG(threads >= 0 && threads <= 256, "threads must be in [0, 256], got ", threads);
  GRASPKIT_CHECK_ARG(max_queue >= 1 && max_queue <= 100000, "max_queue must be in [1, 100000], got ", max_queue);
  GRASPKIT_CHECK_ARG(token.find_first_of("\r\n") == std::string::npos, "the token holds a line break");
  GRASPKIT_CHECK_ARG(tls_cert_pem.empty() == tls_key_pem.empty(), "TLS needs both the certificate and the key");
  GRASPKIT_CHECK_ARG(max_message_bytes >= 1024 && max_message_bytes < (2ll << 30),
                     "max_message_bytes must be in [1 KiB, 2 GiB), got ", max_message_bytes);
  GRASPKIT_CHECK_ARG(limits.max_side_px >= 1 && limits.max_pixels >= 1, "the image limits must be >= 1");
  GRASPKIT_CHECK_ARG(std::isfinite(grace_s) && grace_s >= 0, "grace_s must be finite and >= 0, got ", grace_s);
}

// One Detect call: answered by a worker, or at once when refused.
class DetectCallReactor final : public grpc::ServerUnaryReactor {
 public:
  DetectCallReactor(GraspServer::Impl* server, grpc::CallbackServerContext* ctx, const v1::DetectRequest* request,
                    v1::DetectResponse* response)
      : server_(server), request_(request), response_(response), deadline_(ctx->deadline()), peer_(ctx->peer()) {}
  void OnCancel() override { cancelled_ = true; }
  void OnDone() override { delete this; }
  void Answer(const grpc::Status& status);

  GraspServer::Impl* server_;
  const v1::DetectRequest* request_;
  v1::DetectResponse* response_;
  const std::chrono::system_clock::time_point deadline_;
  const std::string peer_;
  const Clock::time_point arrival_ = Clock::now();
  double queue_ms_ = 0.0;
  std::atomic<bool> cancelled_{false};
};

struct GraspServer::Impl final : v1::GraspService::CallbackService {
  ServerParams params;
  v1::ModelIdentity identity;
  nets::ModelConfig config;
  bool has_segmentation = false, has_boxes = false;
  std::vector<std::unique_ptr<nets::GraspDetector>> plain, accurate;  // one per worker
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  std::vector<std::thread> workers;
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<DetectCallReactor*> queue;
  bool closing = false, shut_down = false;
  std::mutex shutdown_mutex;
  const PipelineParams plan_params{};  // PlanGrasp's: the pipeline's defaults

  std::unique_ptr<nets::GraspDetector> MakeDetector(bool accurate_inference) {
    if (params.make_detector) return params.make_detector(accurate_inference);
    nets::DetectorOptions d;
    d.threads = params.threads;
    nets::InferenceOptions inference;
    inference.detector = d;
    if (accurate_inference) inference = nets::AccurateInference(d);
    return nets::CreateInferenceDetector(params.model, inference);
  }

  void Log(const char* method, const grpc::Status& status, Clock::time_point arrival, double queue_ms,
           const std::string& peer) {
    if (!params.on_request) return;
    RequestLog l;
    l.method = method;
    l.status = StatusCodeName(status.error_code());
    l.message = status.error_message();
    l.latency_ms = MsSince(arrival);
    l.queue_ms = queue_ms;
    l.peer = peer;
    params.on_request(l);
  }

  // Empty when the call may go on, else why not.
  grpc::Status Authenticate(const grpc::CallbackServerContext* ctx) const {
    if (params.token.empty()) return grpc::Status::OK;
    const auto& md = ctx->client_metadata();
    const auto it = md.find("authorization");
    static constexpr std::string_view kBearer = "Bearer ";
    if (it != md.end()) {
      const std::string_view value(it->second.data(), it->second.size());
      if (value.substr(0, kBearer.size()) == kBearer && TokenMatches(params.token, value.substr(kBearer.size()))) {
        return grpc::Status::OK;
      }
    }
    return {grpc::UNAUTHENTICATED, "this server needs the metadata authorization: Bearer <token>"};
  }

  grpc::ServerUnaryReactor* Detect(grpc::CallbackServerContext* ctx, const v1::DetectRequest* request,
                                   v1::DetectResponse* response) override {
    auto* call = new DetectCallReactor(this, ctx, request, response);
    grpc::Status refused = Authenticate(ctx);
    if (refused.ok()) {
      try {
        CheckDetectRequest(*request, params.limits);  // before the queue: a bad request costs no worker
      } catch (...) {
        refused = StatusOf(std::current_exception());
      }
    }
    if (refused.ok()) {
      std::lock_guard<std::mutex> lock(mutex);
      if (closing) {
        refused = {grpc::UNAVAILABLE, "the server is shutting down"};
      } else if (static_cast<int>(queue.size()) >= params.max_queue) {
        refused = {grpc::RESOURCE_EXHAUSTED, internal::Concat("the queue is full (", queue.size(), " calls wait for ",
                                                              params.workers, " worker(s)); retry later")};
      } else {
        queue.push_back(call);
        wake.notify_one();
        return call;
      }
    }
    call->Answer(refused);
    return call;
  }

  grpc::ServerUnaryReactor* PlanGrasp(grpc::CallbackServerContext* ctx, const v1::PlanGraspRequest* request,
                                      v1::PlanGraspResponse* response) override {
    const Clock::time_point arrival = Clock::now();
    grpc::Status status = Authenticate(ctx);
    if (status.ok()) {
      try {  // no detector: answered on gRPC's thread, decoding one depth image at most
        const PlanCall call = DecodePlanGraspRequest(*request, params.limits);
        ObjectGraspToProto(PlanImageGrasp(call.grasp, call.input, plan_params), response->mutable_object());
      } catch (...) {
        status = StatusOf(std::current_exception());
      }
    }
    return Reply(ctx, "PlanGrasp", status, arrival);
  }

  grpc::ServerUnaryReactor* ModelInfo(grpc::CallbackServerContext* ctx, const v1::ModelInfoRequest*,
                                      v1::ModelInfoResponse* response) override {
    const Clock::time_point arrival = Clock::now();
    const grpc::Status status = Authenticate(ctx);
    if (status.ok()) {
      *response->mutable_model() = identity;
      response->set_angle_bins(config.angle_bins);
      response->set_has_segmentation(has_segmentation);
      response->set_has_object_boxes(has_boxes);
      response->set_workers(params.workers);
      response->set_max_queue(params.max_queue);
#ifdef GRASPKIT_VERSION
      response->set_server_version(GRASPKIT_VERSION);
#endif
    }
    return Reply(ctx, "ModelInfo", status, arrival);
  }

  grpc::ServerUnaryReactor* Reply(grpc::CallbackServerContext* ctx, const char* method, const grpc::Status& status,
                                  Clock::time_point arrival) {
    Log(method, status, arrival, 0.0, ctx->peer());
    grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
    reactor->Finish(status);
    return reactor;
  }

  void Work(int index) {
    for (;;) {
      DetectCallReactor* call = nullptr;
      {
        std::unique_lock<std::mutex> lock(mutex);
        wake.wait(lock, [&] { return closing || !queue.empty(); });
        if (queue.empty()) return;
        call = queue.front();
        queue.pop_front();
      }
      call->queue_ms_ = MsSince(call->arrival_);
      // An expired call is cancelled too (by gRPC): the deadline is asked first, to log which.
      if (std::chrono::system_clock::now() >= call->deadline_) {
        call->Answer({grpc::DEADLINE_EXCEEDED, "the deadline passed while queued: dropped unrun"});
        continue;
      }
      if (call->cancelled_) {
        call->Answer({grpc::CANCELLED, "cancelled while queued: dropped unrun"});
        continue;
      }
      call->Answer(Run(index, *call->request_, call->response_));
    }
  }

  grpc::Status Run(int index, const v1::DetectRequest& request, v1::DetectResponse* response) {
    try {
      const Clock::time_point start = Clock::now();
      const DetectCall call = DecodeDetectRequest(request, params.limits);
      const double decode_ms = MsSince(start);
      std::unique_ptr<nets::GraspDetector>& detector = call.choice.accurate ? accurate[index] : plain[index];
      if (!detector) detector = MakeDetector(true);  // the accurate one, on its first call
      PipelineParams p;
      p.variant = call.choice.variant;
      p.objects = call.choice.objects;
      GraspPipeline pipeline(std::make_unique<BorrowedDetector>(*detector), p);
      const PipelineResult result = pipeline.Run(call.input);
      FillDetectResponse(result, call.choice.top, response);
      response->mutable_timings()->set_decode_ms(decode_ms);
      *response->mutable_model() = identity;
      response->mutable_model()->set_description(detector->Describe());
      response->set_variant(ToString(p.variant));
      nets::InferenceOptions inference;
      if (call.choice.accurate) inference = nets::AccurateInference();
      response->set_inference(nets::ScoredVariantName(ToString(p.variant), inference));
      response->set_accurate(call.choice.accurate);
      for (const std::string& w : call.warnings) response->add_warnings(w);
      return grpc::Status::OK;
    } catch (...) {
      response->Clear();
      return StatusOf(std::current_exception());
    }
  }
};

void DetectCallReactor::Answer(const grpc::Status& status) {
  grpc::Status s = status;
  if (s.ok()) {
    response_->mutable_timings()->set_queue_ms(queue_ms_);
    response_->mutable_timings()->set_server_ms(MsSince(arrival_));
  }
  if (s.ok() && cancelled_) s = {grpc::CANCELLED, "the caller left before the answer"};
  server_->Log("Detect", s, arrival_, queue_ms_, peer_);
  Finish(status);
}

GraspServer::GraspServer(ServerParams params) : impl_(std::make_unique<Impl>()) {
  params.Validate();
  Impl& m = *impl_;
  if (params.threads == 0) {
    params.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / params.workers);
  }
  m.params = std::move(params);
  const ServerParams& p = m.params;
  for (int i = 0; i < p.workers; ++i) m.plain.push_back(m.MakeDetector(false));  // throws for a bad model
  m.accurate.resize(p.workers);
  m.config = m.plain[0]->config();
  m.has_segmentation = m.plain[0]->HasSegmentation();
  m.has_boxes = m.plain[0]->HasObjectBoxes();
  m.identity.set_description(m.plain[0]->Describe());
  if (!p.make_detector) {
    const std::string bytes = ReadFileToString(p.model);
    m.identity.set_file(p.model.filename().string());
    m.identity.set_crc32(Crc32(bytes.data(), bytes.size()));
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!p.tls_cert_pem.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({p.tls_key_pem, p.tls_cert_pem});
    credentials = grpc::SslServerCredentials(ssl);
  }
  builder.AddListeningPort(p.listen, credentials, &m.port);
  builder.SetMaxReceiveMessageSize(static_cast<int>(p.max_message_bytes));
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);  // a port in use is an error, not a second server
  builder.RegisterService(&m);
  m.server = builder.BuildAndStart();
  GRASPKIT_CHECK_DATA(m.server != nullptr && m.port > 0, "cannot listen on ", p.listen,
                      p.tls_cert_pem.empty() ? " (address in use or not an address?)"
                                             : " (address in use, or the TLS certificate and key do not parse?)");
  m.server->GetHealthCheckService()->SetServingStatus(kServiceName, true);
  for (int i = 0; i < p.workers; ++i) m.workers.emplace_back([&m, i] { m.Work(i); });
}

GraspServer::~GraspServer() { Shutdown(); }

int GraspServer::port() const { return impl_->port; }
const v1::ModelIdentity& GraspServer::model() const { return impl_->identity; }

void GraspServer::Shutdown() {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> once(m.shutdown_mutex);
  if (m.shut_down) return;
  m.shut_down = true;
  if (m.server) {
    m.server->GetHealthCheckService()->SetServingStatus(false);
    const auto grace = std::chrono::duration_cast<std::chrono::system_clock::duration>(
        std::chrono::duration<double>(m.params.grace_s));
    // Returns when every call is answered: the workers keep draining the queue meanwhile.
    m.server->Shutdown(std::chrono::system_clock::now() + grace);
  }
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.closing = true;
  }
  m.wake.notify_all();
  for (std::thread& t : m.workers) t.join();
  if (m.server) m.server->Wait();
}

}  // namespace graspkit::serve
