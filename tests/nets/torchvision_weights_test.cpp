// torchvision ResNet weights into the backbone (train --backbone-weights): the state_dict reader,
// the name mapping, the loading and each refusal.
#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "error_of.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"
#include "graspkit/nets/train.h"
#include "nets/checkpoint.h"
#include "nets/grasp_rcnn.h"
#include "nets/resnet.h"
#include "nets/torch_state_dict.h"
#include "nets/torchvision_resnet.h"
#include "test_util.h"

namespace graspkit::nets {
namespace {

using Named = std::vector<std::pair<std::string, torch::Tensor>>;

// torchvision.models.resnet{18,34,50,101}().state_dict() names and shapes, written out from
// torchvision's own construction (not from graspkit's modules), with seeded random values.
Named TorchvisionResNet(int depth, std::uint64_t seed) {
  torch::manual_seed(seed);
  Named out;
  auto conv = [&](const std::string& name, int64_t o, int64_t i, int64_t k) {
    out.emplace_back(name + ".weight", torch::randn({o, i, k, k}));
  };
  auto bn = [&](const std::string& name, int64_t c) {
    out.emplace_back(name + ".weight", torch::randn({c}));
    out.emplace_back(name + ".bias", torch::randn({c}));
    out.emplace_back(name + ".running_mean", torch::randn({c}));
    out.emplace_back(name + ".running_var", torch::rand({c}) + 0.5);
    out.emplace_back(name + ".num_batches_tracked", torch::tensor(int64_t{1000}, torch::kInt64));
  };
  const bool bottleneck = depth >= 50;
  const int64_t expansion = bottleneck ? 4 : 1;
  const std::vector<int> blocks = depth == 18    ? std::vector<int>{2, 2, 2, 2}
                                  : depth == 101 ? std::vector<int>{3, 4, 23, 3}
                                                 : std::vector<int>{3, 4, 6, 3};
  conv("conv1", 64, 3, 7);
  bn("bn1", 64);
  int64_t in = 64;
  for (int l = 0; l < 4; ++l) {
    const int64_t planes = int64_t{64} << l;
    for (int b = 0; b < blocks[l]; ++b) {
      const std::string p = "layer" + std::to_string(l + 1) + "." + std::to_string(b);
      if (bottleneck) {
        conv(p + ".conv1", planes, in, 1);
        bn(p + ".bn1", planes);
        conv(p + ".conv2", planes, planes, 3);
        bn(p + ".bn2", planes);
        conv(p + ".conv3", planes * 4, planes, 1);
        bn(p + ".bn3", planes * 4);
      } else {
        conv(p + ".conv1", planes, in, 3);
        bn(p + ".bn1", planes);
        conv(p + ".conv2", planes, planes, 3);
        bn(p + ".bn2", planes);
      }
      const bool stride2 = b == 0 && l > 0;
      if (b == 0 && (stride2 || in != planes * expansion)) {
        conv(p + ".downsample.0", planes * expansion, in, 1);
        bn(p + ".downsample.1", planes * expansion);
      }
      in = planes * expansion;
    }
  }
  out.emplace_back("fc.weight", torch::randn({1000, in}));
  out.emplace_back("fc.bias", torch::randn({1000}));
  return out;
}

// Writes `tensors` as torch::pickle_save does (the zip that torch.save writes).
void Save(const Named& tensors, const std::filesystem::path& path) {
  c10::Dict<std::string, torch::Tensor> dict;
  for (const auto& [k, v] : tensors) dict.insert(k, v);
  const std::vector<char> bytes = torch::pickle_save(torch::IValue(dict));
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

torch::Tensor Get(const Named& tensors, const std::string& name) {
  for (const auto& [k, v] : tensors) {
    if (k == name) return v;
  }
  ADD_FAILURE() << "no " << name;
  return {};
}

ModelConfig ImageNetModel(int depth) {
  ModelConfig m = CpuModelConfig();
  m.backbone_depth = depth;
  m.backbone_width = 1.0;
  return m;
}

TrainConfig WithBackbone(const std::filesystem::path& path) {
  TrainConfig t;
  t.backbone_weights = path.string();
  return t;
}

TEST(TorchvisionWeights, NamesMapToTorchvisions) {
  EXPECT_EQ(TorchvisionResNetName("stem_conv.weight"), "conv1.weight");
  EXPECT_EQ(TorchvisionResNetName("stem_bn.weight"), "bn1.weight");
  EXPECT_EQ(TorchvisionResNetName("stem_bn.running_var"), "bn1.running_var");
  EXPECT_EQ(TorchvisionResNetName("stem_bn.num_batches_tracked"), "bn1.num_batches_tracked");
  EXPECT_EQ(TorchvisionResNetName("layer1.0.conv1.weight"), "layer1.0.conv1.weight");
  EXPECT_EQ(TorchvisionResNetName("layer2.0.downsample.0.weight"), "layer2.0.downsample.0.weight");
  EXPECT_EQ(TorchvisionResNetName("layer4.1.bn2.running_mean"), "layer4.1.bn2.running_mean");
  EXPECT_THROW(TorchvisionResNetName("fc.weight"), std::invalid_argument);
  EXPECT_THROW(TorchvisionResNetName("stem_bn.momentum"), std::invalid_argument);
  EXPECT_THROW(TorchvisionResNetName("pyramid.lateral.0.weight"), std::invalid_argument);

  // Every tensor of every depth's backbone maps onto a torchvision tensor of the same shape.
  for (int depth : {18, 34, 50}) {  // 101 differs from 50 in layer3's block count only
    const Named tv = TorchvisionResNet(depth, 1);
    ResNet r(ResNetOptions{depth, 1.0, 0});
    std::size_t n = 0;
    for (const auto& p : r->named_parameters()) {
      EXPECT_EQ(Get(tv, TorchvisionResNetName(p.key())).sizes(), p.value().sizes())
          << depth << " " << p.key();
      ++n;
    }
    for (const auto& b : r->named_buffers()) {
      EXPECT_EQ(Get(tv, TorchvisionResNetName(b.key())).sizes(), b.value().sizes())
          << depth << " " << b.key();
      ++n;
    }
    EXPECT_EQ(n + 2, tv.size()) << depth;  // all but fc.weight and fc.bias
  }
}

// The file torch.save(model.state_dict(), F) writes: the top-level object is a
// collections.OrderedDict with a _metadata attribute (BUILD), which torch::pickle_load of
// LibTorch < 2.6 cannot read. The data.pkl bytes below come from Python's own pickle module
// (protocol 2) with torch's persistent_id for storages, as torch/serialization.py _save does:
// conv1.weight = [1..6] (2×3×1×1), bn1.weight = a view of the same storage at offset 4, and
// bn1.num_batches_tracked = 7 (a 0-d int64 tensor).
TEST(TorchvisionWeights, ReadsAPythonStateDict) {
  const std::string hex =
      "800263636f6c6c656374696f6e730a4f726465726564446963740a71002952710128580c000000636f6e76312e7765696768"
      "74710263746f7263682e5f7574696c730a5f72656275696c645f74656e736f725f76320a71032828580700000073746f7261"
      "6765710463746f7263680a466c6f617453746f726167650a71055801000000307106580300000063707571074b0674710851"
      "4b00284b024b034b014b01747109284b034b014b014b0174710a8968002952710b74710c52710d580a000000626e312e7765"
      "69676874710e6803282868046805680668074b0674710f514b044b028571104b018571118968002952711274711352711458"
      "17000000626e312e6e756d5f626174636865735f747261636b6564711568032828680463746f7263680a4c6f6e6753746f72"
      "6167650a7116580100000031711768074b01747118514b0029298968002952711974711a52711b757d711c58090000005f6d"
      "65746164617461711d68002952711e285800000000711f7d7120580700000076657273696f6e71214b01735803000000626e"
      "3171227d712368214b02737573622e";
  std::string pickle;
  for (std::size_t k = 0; k < hex.size(); k += 2)
    pickle.push_back(static_cast<char>(std::stoi(hex.substr(k, 2), nullptr, 16)));
  test::TempDir dir;
  const std::string path = (dir.path() / "py_state_dict.pt").string();
  {
    caffe2::serialize::PyTorchStreamWriter zip(path);
    zip.writeRecord("data.pkl", pickle.data(), pickle.size());
    zip.writeRecord("byteorder", "little", 6);
    const float w[6] = {1, 2, 3, 4, 5, 6};
    const int64_t steps = 7;
    zip.writeRecord("data/0", w, sizeof w);
    zip.writeRecord("data/1", &steps, sizeof steps);
    zip.writeEndOfFile();
  }
  const std::vector<NamedTensor> d = ReadTorchStateDict(path, path);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].first, "conv1.weight");
  EXPECT_TRUE(torch::equal(d[0].second, torch::arange(1, 7, torch::kFloat32).view({2, 3, 1, 1})));
  EXPECT_EQ(d[1].first, "bn1.weight");
  EXPECT_TRUE(torch::equal(d[1].second, torch::tensor({5.f, 6.f})));
  EXPECT_EQ(d[2].first, "bn1.num_batches_tracked");
  EXPECT_EQ(d[2].second.dim(), 0);
  EXPECT_EQ(d[2].second.scalar_type(), torch::kInt64);
  EXPECT_EQ(d[2].second.item<int64_t>(), 7);

  // A truncated pickle is a clear data error, not a crash.
  const std::string cut = (dir.path() / "cut.pt").string();
  {
    caffe2::serialize::PyTorchStreamWriter zip(cut);
    zip.writeRecord("data.pkl", pickle.data(), pickle.size() / 2);
    zip.writeEndOfFile();
  }
  EXPECT_NE(test::ErrorOf<DataError>([&] { ReadTorchStateDict(cut, cut); }).find("corrupt"),
            std::string::npos);
}

TEST(TorchvisionWeights, LoadsResNet18IntoTheBackboneAsItIs) {
  test::TempDir dir;
  const Named tv = TorchvisionResNet(18, 7);
  const std::filesystem::path file = dir.path() / "r18.pt";
  Save(tv, file);
  // torch::pickle_save writes the zip format of torch.save.
  std::ifstream in(file, std::ios::binary);
  char magic[2] = {};
  in.read(magic, 2);
  EXPECT_EQ(std::string(magic, 2), "PK");

  const ModelConfig m = ImageNetModel(18);
  ResNet backbone(ResNetOptions{18, 1.0, 0});
  const BackboneWeightsReport r = LoadTorchvisionResNet(m, *backbone, file.string());
  EXPECT_EQ(r.tensors_loaded, 120);
  EXPECT_EQ(r.unused, (std::vector<std::string>{"fc.weight", "fc.bias"}));
  const auto params = backbone->named_parameters();
  const auto buffers = backbone->named_buffers();
  // The stem as it is: both take RGB, so input channel 0 is R in the file and in graspkit.
  EXPECT_TRUE(torch::equal(params["stem_conv.weight"], Get(tv, "conv1.weight")));
  EXPECT_TRUE(torch::equal(params["stem_bn.bias"], Get(tv, "bn1.bias")));
  EXPECT_TRUE(torch::equal(params["layer3.0.downsample.0.weight"], Get(tv, "layer3.0.downsample.0.weight")));
  EXPECT_TRUE(torch::equal(buffers["layer2.1.bn2.running_var"], Get(tv, "layer2.1.bn2.running_var")));
  EXPECT_EQ(buffers["layer4.1.bn1.num_batches_tracked"].item<int64_t>(), 1000);
  EXPECT_EQ(CheckBackboneWeights(m, WithBackbone(file)).tensors_loaded, 120);
  EXPECT_EQ(CheckBackboneWeights(m, TrainConfig{}).tensors_loaded, 0);  // none given: nothing to check
}

TEST(TorchvisionWeights, RefusesWithOneLineErrors) {
  test::TempDir dir;
  const ModelConfig m = ImageNetModel(18);
  Named tv = TorchvisionResNet(18, 3);
  auto error = [&](const ModelConfig& model, const std::filesystem::path& f) {
    return test::ErrorOf<DataError>([&] { CheckBackboneWeights(model, WithBackbone(f)); });
  };
  auto expect_in = [](const std::string& message, const std::string& part) {
    EXPECT_NE(message.find(part), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  };

  const std::filesystem::path absent = dir.path() / "absent.pt";
  expect_in(error(m, absent), "backbone weights " + absent.string() + ": no such file");
  const std::filesystem::path junk = dir.path() / "junk.pt";
  std::ofstream(junk) << "not a zip at all";
  expect_in(error(m, junk), "not a file torch.save writes");

  const std::filesystem::path tensor = dir.path() / "tensor.pt";
  {
    const std::vector<char> bytes = torch::pickle_save(torch::IValue(torch::ones({2})));
    std::ofstream(tensor, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  expect_in(error(m, tensor),
            "expected a dict of str → tensor (what torch.save(model.state_dict(), F) writes), got a tensor");
  const std::filesystem::path ints = dir.path() / "ints.pt";
  {
    c10::Dict<std::string, int64_t> d;
    d.insert("conv1.weight", 3);
    const std::vector<char> bytes = torch::pickle_save(torch::IValue(d));
    std::ofstream(ints, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  expect_in(error(m, ints), "conv1.weight is an int");

  Named missing;
  for (const auto& kv : tv) {
    if (kv.first != "layer2.0.conv1.weight") missing.push_back(kv);
  }
  const std::filesystem::path f_missing = dir.path() / "missing.pt";
  Save(missing, f_missing);
  EXPECT_EQ(error(m, f_missing),
            "backbone weights " + f_missing.string() + ": no tensor layer2.0.conv1.weight");

  Named reshaped = tv;
  for (auto& kv : reshaped) {
    if (kv.first == "layer1.0.conv1.weight") kv.second = torch::zeros({64, 64, 1, 1});
  }
  const std::filesystem::path f_shape = dir.path() / "shape.pt";
  Save(reshaped, f_shape);
  const std::string shape = error(m, f_shape);
  expect_in(shape, "layer1.0.conv1.weight has shape [64, 64, 1, 1]");
  expect_in(shape, "[64, 64, 3, 3]");

  // A ResNet-34 file on a ResNet-18: the extra blocks are named.
  const std::filesystem::path f_r34 = dir.path() / "r34.pt";
  Save(TorchvisionResNet(34, 4), f_r34);
  const std::string deeper = error(m, f_r34);
  expect_in(deeper, "another depth?");
  expect_in(deeper, "layer1.2.conv1.weight");
  EXPECT_NO_THROW(CheckBackboneWeights(ImageNetModel(34), WithBackbone(f_r34)));

  const std::filesystem::path f_ok = dir.path() / "r18.pt";
  Save(tv, f_ok);
  ModelConfig half = m;
  half.backbone_width = 0.5;
  expect_in(error(half, f_ok), "backbone_width 1");
  ModelConfig bgr_mean = m;
  bgr_mean.pixel_mean = {0.406, 0.456, 0.485};
  expect_in(error(bgr_mean, f_ok), "ImageNet's RGB normalisation");

  TrainConfig both = WithBackbone(f_ok);
  both.init_weights = "other.pt";
  EXPECT_NE(test::ErrorOf<std::invalid_argument>([&] { both.Validate(); }).find("give one"),
            std::string::npos);
}

TEST(TorchvisionWeights, IsAnOptionalKeyOfTheTrainConfig) {
  TrainConfig t;
  t.backbone_weights = "r18.pt";
  EXPECT_EQ(TrainConfigFromJson(ToJson(t)).backbone_weights, "r18.pt");
  nlohmann::json j = ToJson(TrainConfig{});
  j.erase("backbone_weights");
  EXPECT_EQ(TrainConfigFromJson(j).backbone_weights, "");  // older checkpoints
}

// A training run starts from the file's backbone (the pyramid and heads random).
TEST(TorchvisionWeights, TrainingStartsFromTheBackboneWeights) {
  test::TempDir dir;
  const Named tv = TorchvisionResNet(18, 5);
  const std::filesystem::path file = dir.path() / "r18.pt";
  Save(tv, file);
  ModelConfig m = ImageNetModel(18);
  m.pyramid_channels = 16;
  m.attention_channels = 8;
  m.head_hidden = 16;
  m.segmentation_channels = 0;
  m.center_channels = 0;
  m.input_width = 64;
  m.input_height = 64;
  TrainConfig t = WithBackbone(file);
  t.epochs = 1;
  t.batch_size = 2;
  t.lr = 1e-12;  // practically no update
  t.warmup_iters = 0;
  t.weight_decay = 0;
  t.threads = 2;
  t.checkpoint_every_iters = 0;
  t.augment.enabled = false;
  std::vector<LabeledImage> images(2);
  for (int i = 0; i < 2; ++i) {
    images[i].name = test::SampleName(100 + i);
    images[i].id = 100 + i;
    images[i].bgr = cv::Mat(64, 64, CV_8UC3, cv::Scalar(100 + 50 * i, 120, 140));
    images[i].grasps.push_back(Grasp{32, 32, 20, 10, 0.3 * i});
  }
  const TrainRun run{dir.path() / "run.pt", false};
  ASSERT_TRUE(TrainDetector(m, t, images, {}, run).finished);
  LoadedCheckpoint c = LoadCheckpoint(run.checkpoint);
  const auto params = c.model->backbone()->named_parameters();
  EXPECT_TRUE(torch::allclose(params["stem_conv.weight"], Get(tv, "conv1.weight"), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(params["layer4.1.conv2.weight"], Get(tv, "layer4.1.conv2.weight"), 1e-5, 1e-6));
  EXPECT_EQ(c.state->config.backbone_weights, file.string());
}

}  // namespace
}  // namespace graspkit::nets
