#pragma once
// What the service tests share: a detector double that can hold its worker, an in-process server
// on an ephemeral loopback port, the synthetic scene as a request, and PNG bytes made by hand.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <opencv2/imgcodecs.hpp>

#include "graspkit/core/checksum.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/serve/grasp_server.h"
#include "graspkit/serve/request_convert.h"
#include "graspkit/v1/grasp_service.grpc.pb.h"
#include "graspkit/vision/synthetic_scene.h"

namespace graspkit::test {

// Holds each detection until opened; counts what it ran.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = true;
  int entered = 0, ran = 0;
  void Close() { std::lock_guard<std::mutex> l(m); open = false; }
  void Open() {
    { std::lock_guard<std::mutex> l(m); open = true; }
    cv.notify_all();
  }
  void WaitEntered(int n) {
    std::unique_lock<std::mutex> l(m);
    cv.wait(l, [&] { return entered >= n; });
  }
};

// Two grasps at fixed places: the scene's grasp and one beside it.
class FakeDetector final : public nets::GraspDetector {
 public:
  explicit FakeDetector(std::shared_ptr<Gate> gate) : gate_(std::move(gate)) {}
  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, nets::DetectionTiming* t) override {
    std::unique_lock<std::mutex> l(gate_->m);
    ++gate_->entered;
    gate_->cv.notify_all();
    gate_->cv.wait(l, [&] { return gate_->open; });
    ++gate_->ran;
    if (t) *t = {1.0, 2.0};
    const Grasp g = MakeSyntheticScene().grasp;
    Grasp other = g;
    other.x = bgr.cols * 0.25;
    other.score = 0.5;
    Grasp best = g;
    best.score = 0.9;
    return {best, other};
  }
  std::string Describe() const override { return "fake detector"; }
  const nets::ModelConfig& config() const override { return config_; }

 private:
  std::shared_ptr<Gate> gate_;
  nets::ModelConfig config_;
};

inline serve::ServerParams FakeParams(const std::shared_ptr<Gate>& gate) {
  serve::ServerParams p;
  p.listen = "127.0.0.1:0";
  p.make_detector = [gate](bool) { return std::make_unique<FakeDetector>(gate); };
  p.threads = 1;
  return p;
}

// The built-in scene with depth, camera, X_BC and a UR5, as PipelineInput.
inline PipelineInput SceneInput() {
  const SyntheticScene s = MakeSyntheticScene();
  PipelineInput in;
  in.bgr = s.rgb;
  in.depth = s.depth;
  in.camera = s.camera;
  in.X_BC = s.X_BC;
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
  X_FT.translation().z() = 0.15;
  in.robot = RobotModel::Ur5().WithTool(X_FT);
  return in;
}

inline std::unique_ptr<v1::GraspService::Stub> Connect(int port) {
  return v1::GraspService::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
}

inline void BigEndian(std::string* s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s->push_back(static_cast<char>((v >> shift) & 0xFF));
}

// A PNG chunk with its length and CRC.
inline std::string Chunk(const std::string& type, const std::string& data) {
  std::string c;
  BigEndian(&c, static_cast<std::uint32_t>(data.size()));
  const std::string body = type + data;
  c += body;
  BigEndian(&c, Crc32(body.data(), body.size()));
  return c;
}

// A well-formed PNG whose header claims width × height 8-bit RGB pixels and whose one IDAT holds
// a few bytes: a decompression bomb's shape, never decoded.
inline std::string PngClaiming(std::uint32_t width, std::uint32_t height, int bit_depth = 8, int colour_type = 2) {
  std::string ihdr;
  BigEndian(&ihdr, width);
  BigEndian(&ihdr, height);
  ihdr += static_cast<char>(bit_depth);
  ihdr += static_cast<char>(colour_type);
  ihdr += std::string(3, '\0');
  return std::string("\x89PNG\r\n\x1a\n", 8) + Chunk("IHDR", ihdr) + Chunk("IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8)) +
         Chunk("IEND", "");
}

inline std::string EncodePng(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace graspkit::test
