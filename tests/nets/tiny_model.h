#pragma once
// The smallest detector the nets suites build (ResNet-18 at 1/8 width, a 96×64 canvas, few
// proposals): quick to construct, to run and to train a step; with the stage-2 heads (defaults).
#include "graspkit/nets/model_config.h"

namespace graspkit::test {

inline nets::ModelConfig TinyConfig() {
  nets::ModelConfig c;
  c.backbone_width = 0.125;
  c.pyramid_channels = 16;
  c.attention_channels = 8;
  c.head_hidden = 32;
  c.input_width = 96;
  c.input_height = 64;
  c.rpn_pre_nms_test = 50;
  c.rpn_post_nms_test = 20;
  c.rpn_pre_nms_train = 100;
  c.rpn_post_nms_train = 50;
  c.head_batch_per_image = 32;
  return c;
}

}  // namespace graspkit::test
