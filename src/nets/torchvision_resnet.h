#pragma once
/// @file
/// torchvision's ResNet weights (a Python `state_dict`, e.g. ImageNet's) into graspkit's ResNet
/// backbone (resnet.h), for `graspkit train --backbone-weights`.

#include <string>

#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train.h"
#include "nets/resnet.h"

namespace graspkit::nets {

/// The torchvision name of one of graspkit's ResNet tensors (a name of ResNetImpl's
/// named_parameters() or named_buffers()): "stem_conv.weight" → "conv1.weight", "stem_bn.<x>" →
/// "bn1.<x>"; the blocks already carry torchvision's names ("layer2.0.downsample.1.running_var").
/// @throws std::invalid_argument for a name no ResNet backbone of graspkit's has.
std::string TorchvisionResNetName(const std::string& graspkit_name);

/// Copies the torchvision ResNet state_dict at `path` (torchvision_resnet18/34/50/101 names) into
/// `backbone`: every parameter and buffer, batch-norm statistics included. Both take RGB input
/// (BgrImageToTensor converts), so the first convolution is copied as it is. `fc.*` (the
/// classifier) is not loaded and is reported unused.
/// @pre `backbone` has no classifier (ResNetOptions::num_classes = 0).
/// @throws DataError "backbone weights <path>: ..." when the backbone's width is not 1, when
///   `model`'s pixel_mean/pixel_std are not ImageNet's, when the file is missing or unreadable
///   (ReadTorchStateDict), when a tensor the backbone needs is absent ("no tensor
///   layer2.0.conv1.weight"), has another shape (naming both), or when the file has tensors
///   besides those and fc.* (the first few named).
BackboneWeightsReport LoadTorchvisionResNet(const ModelConfig& model, ResNetImpl& backbone,
                                            const std::string& path);

}  // namespace graspkit::nets
