// graspkit serve in process, on an ephemeral loopback port, with a detector double: answers,
// refusals (auth, size, malformed, bomb), the queue, deadlines, cancellation, health, TLS.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <future>
#include <thread>

#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/serve/grasp_client.h"
#include "serve/serve_test_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

using serve::GraspServer;

grpc::Status Detect(v1::GraspService::Stub& stub, const v1::DetectRequest& r, v1::DetectResponse* out = nullptr,
                    const std::string& token = "", double timeout_s = 30) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)));
  if (!token.empty()) ctx.AddMetadata("authorization", token);
  v1::DetectResponse response;
  const grpc::Status s = stub.Detect(&ctx, r, &response);
  if (out) *out = response;
  return s;
}

v1::DetectRequest SceneRequest() { return serve::MakeDetectRequest(SceneInput(), {}); }

void ExpectRefused(const grpc::Status& s, grpc::StatusCode code, const std::string& needle) {
  EXPECT_EQ(s.error_code(), code) << s.error_message();
  EXPECT_NE(s.error_message().find(needle), std::string::npos) << "expected \"" << needle << "\" in: " << s.error_message();
  EXPECT_EQ(s.error_message().find('\n'), std::string::npos) << s.error_message();
}

TEST(GraspServer, DetectAnswersAsTheLocalPipeline) {
  auto gate = std::make_shared<Gate>();
  GraspServer server(FakeParams(gate));
  auto stub = Connect(server.port());
  v1::DetectResponse response;
  ASSERT_TRUE(Detect(*stub, SceneRequest(), &response).ok());
  GraspPipeline local(std::make_unique<FakeDetector>(gate), PipelineParams{});
  const PipelineResult expected = local.Run(SceneInput());
  const PipelineResult got = serve::ResultFromResponse(response);
  ASSERT_EQ(got.objects.size(), expected.objects.size());
  for (size_t i = 0; i < got.objects.size(); ++i) {
    const ObjectGrasp &a = got.objects[i], &b = expected.objects[i];
    EXPECT_EQ(a.status, b.status) << a.reason;
    ASSERT_TRUE(a.grasp && b.grasp && a.plan && b.plan && a.pose && b.pose);
    EXPECT_NEAR(a.grasp->x, b.grasp->x, 1e-9);
    EXPECT_NEAR(a.theta_deg, b.theta_deg, 1e-9);
    EXPECT_TRUE(a.pose->X_BG.isApprox(b.pose->X_BG, 1e-9));
    EXPECT_TRUE((a.plan->q_grasp - b.plan->q_grasp).cwiseAbs().maxCoeff() < 1e-9);
  }
  EXPECT_EQ(got.ranked.size(), 2u);
  EXPECT_EQ(response.model().description(), "fake detector");
  EXPECT_EQ(response.variant(), "fused");
  // The colour image as PNG bytes gives the same answer as raw RGB.
  v1::DetectRequest png = SceneRequest();
  png.mutable_rgb()->set_encoded(EncodePng(SceneInput().bgr));
  v1::DetectResponse again;
  ASSERT_TRUE(Detect(*stub, png, &again).ok());
  EXPECT_EQ(again.objects(0).grasp().x_px(), response.objects(0).grasp().x_px());
}

// detect-remote's report: detect's text and JSON, the model, variant and inference as the server
// describes them, and the server's address.
TEST(GraspClient, ReportsADetectAnswerAsDetectDoes) {
  auto gate = std::make_shared<Gate>();
  GraspServer server(FakeParams(gate));
  serve::ClientParams c;
  c.address = "127.0.0.1:" + std::to_string(server.port());
  serve::DetectChoice choice;
  choice.top = 1;
  const v1::DetectResponse response =
      serve::GraspClient(c).Detect(serve::MakeDetectRequest(SceneInput(), choice));
  const serve::DetectReport r = serve::ReportDetectResponse(response, choice, "scene.png", c.address);
  EXPECT_EQ(r.json.at("server"), c.address);
  EXPECT_EQ(r.json.at("image"), "scene.png");
  EXPECT_EQ(r.json.at("model"), response.model().file());
  EXPECT_EQ(r.json.at("variant"), "fused");
  EXPECT_EQ(r.json.at("accurate"), false);
  EXPECT_EQ(r.text.rfind("fake detector, variant fused\n", 0), 0u) << r.text;
}

TEST(GraspServer, LogLinesNameTheTimeAndTheServer) {
  const std::string line = serve::ServeLogLine("stopped");
  ASSERT_EQ(line.size(), std::string("I 2026-12-25T06:40:12Z graspkit serve: stopped").size()) << line;
  EXPECT_EQ(line.substr(0, 2), "I ");
  EXPECT_EQ(line.substr(21), "Z graspkit serve: stopped") << line;
  auto gate = std::make_shared<Gate>();
  serve::ServerParams p = FakeParams(gate);
  p.token = "secret";
  GraspServer server(p);
  const std::string listening = serve::DescribeListening(p, server);
  EXPECT_EQ(listening.rfind("listening on 127.0.0.1:0, port " + std::to_string(server.port()) + " (", 0), 0u)
      << listening;
  EXPECT_NE(listening.find(", 1 worker(s), queue 16, plaintext, token)"), std::string::npos) << listening;
  EXPECT_EQ(listening.find("secret"), std::string::npos) << listening;
}

TEST(GraspServer, PlanGraspAndModelInfo) {
  GraspServer server(FakeParams(std::make_shared<Gate>()));
  auto stub = Connect(server.port());
  const v1::DetectRequest scene = SceneRequest();
  v1::PlanGraspRequest plan;
  const Grasp g = MakeSyntheticScene().grasp;
  plan.mutable_grasp()->set_x_px(g.x);
  plan.mutable_grasp()->set_y_px(g.y);
  plan.mutable_grasp()->set_w_px(g.w);
  plan.mutable_grasp()->set_h_px(g.h);
  plan.mutable_grasp()->set_theta_rad(g.theta);
  *plan.mutable_depth() = scene.depth();
  *plan.mutable_camera() = scene.camera();
  *plan.mutable_x_bc() = scene.x_bc();
  *plan.mutable_arm() = scene.arm();
  grpc::ClientContext ctx;
  v1::PlanGraspResponse planned;
  ASSERT_TRUE(stub->PlanGrasp(&ctx, plan, &planned).ok());
  EXPECT_EQ(planned.object().status(), v1::OBJECT_STATUS_OK) << planned.object().reason();
  EXPECT_EQ(planned.object().plan().grasp_joints_rad_size(), 6);
  plan.mutable_grasp()->set_w_px(0);
  grpc::ClientContext ctx2;
  ExpectRefused(stub->PlanGrasp(&ctx2, plan, &planned), grpc::INVALID_ARGUMENT, "grasp.w_px");
  grpc::ClientContext ctx3;
  v1::ModelInfoResponse info;
  ASSERT_TRUE(stub->ModelInfo(&ctx3, {}, &info).ok());
  EXPECT_EQ(info.model().description(), "fake detector");
  EXPECT_EQ(info.workers(), 1u);
}

TEST(GraspServer, TokenIsRequiredAndComparedWhole) {
  EXPECT_TRUE(serve::TokenMatches("s3cret", "s3cret"));
  EXPECT_FALSE(serve::TokenMatches("s3cret", "s3cre"));
  EXPECT_FALSE(serve::TokenMatches("s3cret", "s3cret!"));
  EXPECT_FALSE(serve::TokenMatches("s3cret", ""));
  auto gate = std::make_shared<Gate>();
  serve::ServerParams p = FakeParams(gate);
  p.token = "s3cret";
  std::vector<serve::RequestLog> logs;
  std::mutex m;
  p.on_request = [&](const serve::RequestLog& l) { std::lock_guard<std::mutex> lock(m); logs.push_back(l); };
  GraspServer server(p);
  auto stub = Connect(server.port());
  ExpectRefused(Detect(*stub, SceneRequest()), grpc::UNAUTHENTICATED, "Bearer");
  ExpectRefused(Detect(*stub, SceneRequest(), nullptr, "Bearer wrong"), grpc::UNAUTHENTICATED, "Bearer");
  ExpectRefused(Detect(*stub, SceneRequest(), nullptr, "s3cret"), grpc::UNAUTHENTICATED, "Bearer");
  EXPECT_TRUE(Detect(*stub, SceneRequest(), nullptr, "Bearer s3cret").ok());
  EXPECT_EQ(gate->ran, 1);  // the refused calls never reached a worker
  server.Shutdown();
  ASSERT_EQ(logs.size(), 4u);
  for (const serve::RequestLog& l : logs) {
    const std::string line = serve::FormatRequestLog(l);
    EXPECT_EQ(line.find("s3cret"), std::string::npos) << line;
    EXPECT_NE(line.find("peer ipv4:127.0.0.1"), std::string::npos) << line;
    EXPECT_EQ(line.rfind("Detect ", 0), 0u) << line;
  }
  EXPECT_EQ(logs.back().status, "OK");
  EXPECT_EQ(logs.front().status, "UNAUTHENTICATED");
}

TEST(GraspServer, OversizedMessagesAreResourceExhausted) {
  serve::ServerParams p = FakeParams(std::make_shared<Gate>());
  p.max_message_bytes = 64 << 10;
  GraspServer server(p);
  auto stub = Connect(server.port());
  EXPECT_EQ(Detect(*stub, SceneRequest()).error_code(), grpc::RESOURCE_EXHAUSTED);
  v1::DetectRequest small;
  small.mutable_rgb()->set_encoded(EncodePng(cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_TRUE(Detect(*stub, small).ok());  // and the server goes on
}

TEST(GraspServer, EveryBadFieldIsInvalidArgumentNamingIt) {
  auto gate = std::make_shared<Gate>();
  GraspServer server(FakeParams(gate));
  auto stub = Connect(server.port());
  const auto refused = [&](const std::function<void(v1::DetectRequest&)>& spoil, const std::string& field) {
    v1::DetectRequest r = SceneRequest();
    spoil(r);
    ExpectRefused(Detect(*stub, r), grpc::INVALID_ARGUMENT, field);
  };
  refused([](v1::DetectRequest& r) { r.clear_rgb(); }, "rgb: required");
  refused([](v1::DetectRequest& r) { r.mutable_rgb()->mutable_raw_rgb8()->mutable_data()->resize(1000); },
          "rgb.raw_rgb8.data: 1000 bytes, expected 640x480x3 = 921600");
  refused([](v1::DetectRequest& r) { r.mutable_rgb()->set_encoded("GIF89a not an image"); }, "rgb.encoded: neither PNG nor JPEG");
  refused([](v1::DetectRequest& r) { r.mutable_camera()->set_fx(std::nan("")); }, "camera.fx: not finite");
  refused([](v1::DetectRequest& r) { r.mutable_x_bc()->mutable_position_m()->set_y(INFINITY); }, "X_BC.position_m");
  refused([](v1::DetectRequest& r) { r.mutable_x_bc()->mutable_orientation()->set_w(3); }, "X_BC.orientation: not a unit quaternion");
  refused([](v1::DetectRequest& r) { r.mutable_arm()->set_current_joints_rad(2, NAN); }, "arm.current_joints_rad[2]");
  refused([](v1::DetectRequest& r) { r.mutable_arm()->set_robot(v1::ROBOT_UNSPECIFIED); }, "arm.robot");
  refused([](v1::DetectRequest& r) { r.mutable_arm()->set_tool_m(2); }, "arm.tool_m");
  refused([](v1::DetectRequest& r) { r.clear_camera(); }, "camera: depth, camera and X_BC go together");
  refused([](v1::DetectRequest& r) { r.mutable_options()->set_variant(static_cast<v1::Variant>(42)); }, "options.variant");
  refused([](v1::DetectRequest& r) { r.mutable_options()->set_top(5000); }, "options.top");
  refused(
      [](v1::DetectRequest& r) {  // RGB and depth of different sizes, caught on the raw header fields
        v1::RawDepth32f* d = r.mutable_depth()->mutable_raw_float32();
        d->set_width(320);
        d->set_height(240);
        d->mutable_data()->resize(320 * 240 * 4);
        r.mutable_camera()->set_width(320);
        r.mutable_camera()->set_height(240);
      },
      "depth: the depth is 320x240, the colour image 640x480");
  refused(
      [](v1::DetectRequest& r) {  // a colour PNG sent as depth
        r.mutable_depth()->mutable_png16()->set_png(EncodePng(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0))));
        r.mutable_depth()->mutable_png16()->set_scale_m(0.001);
      },
      "depth.png16.png: expected a single-channel 16-bit PNG");
  refused(
      [](v1::DetectRequest& r) {
        r.mutable_depth()->mutable_png16()->set_png(EncodePng(cv::Mat(480, 640, CV_16UC1, cv::Scalar(700))));
      },
      "depth.png16.scale_m");
  EXPECT_EQ(gate->ran, 0);  // none reached the detector
  v1::DetectRequest ok = SceneRequest();
  ok.mutable_depth()->mutable_png16()->set_png(EncodePng(cv::Mat(480, 640, CV_16UC1, cv::Scalar(700))));
  ok.mutable_depth()->mutable_png16()->set_scale_m(0.001);
  EXPECT_TRUE(Detect(*stub, ok).ok());
}

TEST(GraspServer, ADecompressionBombIsRefusedFromItsHeader) {
  auto gate = std::make_shared<Gate>();
  GraspServer server(FakeParams(gate));
  auto stub = Connect(server.port());
  v1::DetectRequest r;
  r.mutable_rgb()->set_encoded(PngClaiming(100000, 100000));
  ExpectRefused(Detect(*stub, r), grpc::INVALID_ARGUMENT, "rgb.encoded: the image claims 100000x100000 pixels");
  // The same through the conversion alone: it throws before any allocation of the pixels.
  EXPECT_THROW(serve::DecodeDetectRequest(r), std::invalid_argument);
  r.mutable_rgb()->set_encoded(PngClaiming(64, 48).substr(0, 30));
  ExpectRefused(Detect(*stub, r), grpc::INVALID_ARGUMENT, "rgb.encoded");
  std::string bad_crc = PngClaiming(64, 48);
  bad_crc[20] ^= 1;
  r.mutable_rgb()->set_encoded(bad_crc);
  ExpectRefused(Detect(*stub, r), grpc::INVALID_ARGUMENT, "IHDR has a bad CRC");
  r.mutable_rgb()->set_encoded(PngClaiming(64, 48));  // a valid header over pixels that do not inflate
  ExpectRefused(Detect(*stub, r), grpc::INVALID_ARGUMENT, "rgb.encoded: the pixels do not decode");
  EXPECT_EQ(gate->ran, 0);
}

TEST(GraspServer, AFullQueueAnswersResourceExhaustedAtOnce) {
  auto gate = std::make_shared<Gate>();
  serve::ServerParams p = FakeParams(gate);
  p.max_queue = 1;
  GraspServer server(p);
  auto stub = Connect(server.port());
  gate->Close();
  auto first = std::async(std::launch::async, [&] { return Detect(*stub, SceneRequest()); });
  gate->WaitEntered(1);  // the worker holds the first call
  auto second = std::async(std::launch::async, [&] { return Detect(*stub, SceneRequest()); });
  auto third = std::async(std::launch::async, [&] { return Detect(*stub, SceneRequest()); });
  // One of the two waits in the queue, the other finds it full: answered while the worker is held.
  std::vector<std::future<grpc::Status>*> waiting = {&second, &third};
  grpc::Status refused;
  int refused_count = 0;
  while (refused_count == 0) {
    for (auto* f : waiting) {
      if (f->valid() && f->wait_for(std::chrono::milliseconds(10)) == std::future_status::ready) {
        refused = f->get();
        ++refused_count;
      }
    }
  }
  EXPECT_EQ(refused.error_code(), grpc::RESOURCE_EXHAUSTED) << refused.error_message();
  EXPECT_NE(refused.error_message().find("queue is full"), std::string::npos);
  gate->Open();
  EXPECT_TRUE(first.get().ok());
  for (auto* f : waiting) {
    if (f->valid()) EXPECT_TRUE(f->get().ok());
  }
  EXPECT_EQ(gate->ran, 2);
}

TEST(GraspServer, ExpiredAndCancelledCallsAreDroppedUnrun) {
  auto gate = std::make_shared<Gate>();
  serve::ServerParams p = FakeParams(gate);
  std::mutex m;
  std::condition_variable logged;
  std::vector<serve::RequestLog> logs;
  p.on_request = [&](const serve::RequestLog& l) {
    std::lock_guard<std::mutex> lock(m);
    logs.push_back(l);
    logged.notify_all();
  };
  GraspServer server(p);
  auto stub = Connect(server.port());
  gate->Close();
  auto first = std::async(std::launch::async, [&] { return Detect(*stub, SceneRequest()); });
  gate->WaitEntered(1);
  // Queued behind the held call: its deadline passes while it waits.
  EXPECT_EQ(Detect(*stub, SceneRequest(), nullptr, "", 0.2).error_code(), grpc::DEADLINE_EXCEEDED);
  // Queued too, then the caller goes away.
  grpc::ClientContext ctx;
  v1::DetectResponse ignored;
  std::promise<grpc::Status> cancelled;
  const v1::DetectRequest request = SceneRequest();
  stub->async()->Detect(&ctx, &request, &ignored,
                        [&](grpc::Status s) { cancelled.set_value(s); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // let it reach the queue (not asserted on)
  ctx.TryCancel();
  EXPECT_EQ(cancelled.get_future().get().error_code(), grpc::CANCELLED);
  gate->Open();
  EXPECT_TRUE(first.get().ok());
  EXPECT_TRUE(Detect(*stub, SceneRequest()).ok());
  EXPECT_EQ(gate->ran, 2);  // the expired and the cancelled call never ran
  std::unique_lock<std::mutex> lock(m);
  logged.wait(lock, [&] { return logs.size() >= 4; });
  int deadline = 0, cancel = 0;
  for (const auto& l : logs) {
    deadline += l.status == "DEADLINE_EXCEEDED";
    cancel += l.status == "CANCELLED";
  }
  EXPECT_EQ(deadline, 1);
  EXPECT_EQ(cancel, 1);
}

TEST(GraspServer, AClientThatLeavesMidCallLeavesTheServerServing) {
  auto gate = std::make_shared<Gate>();
  serve::ServerParams p = FakeParams(gate);
  std::mutex m;
  std::vector<std::string> statuses;
  p.on_request = [&](const serve::RequestLog& l) {
    std::lock_guard<std::mutex> lock(m);
    statuses.push_back(l.status + ": " + l.message);
  };
  GraspServer server(p);
  auto stub = Connect(server.port());
  gate->Close();
  grpc::ClientContext ctx;
  v1::DetectResponse ignored;
  std::promise<grpc::Status> left;
  const v1::DetectRequest request = SceneRequest();
  stub->async()->Detect(&ctx, &request, &ignored, [&](grpc::Status s) { left.set_value(s); });
  gate->WaitEntered(1);  // running on the worker
  ctx.TryCancel();
  EXPECT_EQ(left.get_future().get().error_code(), grpc::CANCELLED);
  gate->Open();
  EXPECT_TRUE(Detect(*stub, SceneRequest()).ok());
  server.Shutdown();
  ASSERT_EQ(statuses.size(), 2u);
  // The worker finished the call; it is logged as cancelled once gRPC has told the server (which
  // may come after the answer).
  EXPECT_TRUE(statuses[0] == "CANCELLED: the caller left before the answer" || statuses[0] == "OK: ") << statuses[0];
  EXPECT_EQ(statuses[1], "OK: ");
}

std::string HealthStatus(int port, const std::string& service) {
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials());
  grpc::GenericStub stub(channel);
  std::string request = "\x0a" + std::string(1, static_cast<char>(service.size())) + service;  // HealthCheckRequest.service
  grpc::Slice slice(request);
  grpc::ByteBuffer in(&slice, 1), out;
  grpc::ClientContext ctx;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&ctx, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &in, &out,
                 [&](grpc::Status s) { done.set_value(s); });
  const grpc::Status s = done.get_future().get();
  if (!s.ok()) return "error " + std::to_string(s.error_code());
  std::vector<grpc::Slice> slices;
  out.Dump(&slices);
  std::string bytes;
  for (const auto& sl : slices) bytes.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
  return bytes == std::string("\x08\x01", 2) ? "SERVING" : "status bytes " + std::to_string(bytes.size());
}

TEST(GraspServer, AnswersTheStandardHealthCheck) {
  serve::ServerParams p = FakeParams(std::make_shared<Gate>());
  p.token = "t";  // the health service needs none
  GraspServer server(p);
  EXPECT_EQ(HealthStatus(server.port(), ""), "SERVING");
  EXPECT_EQ(HealthStatus(server.port(), "graspkit.v1.GraspService"), "SERVING");
}

TEST(GraspServer, ServesTlsWithASelfSignedCertificate) {
  TempDir dir;
  const std::string key = (dir.path() / "key.pem").string(), cert = (dir.path() / "cert.pem").string();
  const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost -addext "
                          "subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout '" + key + "' -out '" + cert +
                          "' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "openssl could not make a certificate";
  serve::ServerParams p = FakeParams(std::make_shared<Gate>());
  p.tls_cert_pem = ReadFileToString(cert);
  p.tls_key_pem = ReadFileToString(key);
  GraspServer server(p);
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = p.tls_cert_pem;
  auto tls = v1::GraspService::NewStub(
      grpc::CreateChannel("localhost:" + std::to_string(server.port()), grpc::SslCredentials(ssl)));
  v1::DetectRequest small;
  small.mutable_rgb()->set_encoded(EncodePng(cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_TRUE(Detect(*tls, small).ok());
  EXPECT_EQ(Detect(*Connect(server.port()), small, nullptr, "", 5).error_code(), grpc::UNAVAILABLE);  // plaintext
  serve::ServerParams bad = FakeParams(std::make_shared<Gate>());
  bad.tls_cert_pem = "not a certificate";
  bad.tls_key_pem = "not a key";
  EXPECT_THROW(GraspServer{bad}, DataError);
}

TEST(GraspServer, BadParamsAndAnAddressInUse) {
  serve::ServerParams p = FakeParams(std::make_shared<Gate>());
  p.workers = 0;
  EXPECT_THROW(GraspServer{p}, std::invalid_argument);
  GraspServer server(FakeParams(std::make_shared<Gate>()));
  serve::ServerParams clash = FakeParams(std::make_shared<Gate>());
  clash.listen = "127.0.0.1:" + std::to_string(server.port());
  try {
    GraspServer second(clash);
    ADD_FAILURE() << "bound a port in use";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on " + clash.listen), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspkit::test
