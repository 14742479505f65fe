#pragma once
/// @file
/// Typed parameters of the grasp detector (SPEC §3), with strict JSON serialisation: a
/// checkpoint carries them, so it knows its own architecture. Strict means a missing key, a key
/// of the wrong type and an unknown key are errors that name the key. The training's parameters
/// are in train_config.h.
///
/// This header does not include LibTorch: the command line and other layers use it freely.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace graspkit::nets {

/// The feature pyramid on top of the backbone (SPEC §3, paper §2.2).
enum class PyramidKind {
  kFpn,   ///< FPN: lateral 1×1 convolutions and the top-down path (Lin et al. 2017).
  kAfpn,  ///< AFPN: FPN + a bottom-up path (PANet) + the cosine non-local attention block A.
};

/// "fpn" | "afpn" → kind. @throws std::invalid_argument naming the value.
PyramidKind ParsePyramidKind(const std::string& name);
std::string ToString(PyramidKind kind);

/// The architecture and the inference/sampling parameters of the Faster R-CNN grasp detector.
/// Pixel quantities are on the network's input canvas (`input_width` × `input_height`), not on
/// the original image: images are letterboxed into the canvas (see letterbox.h).
struct ModelConfig {
  // --- architecture (changes the weights' shapes) ---
  int backbone_depth = 18;        ///< ResNet depth. @pre one of 18, 34, 50, 101 (the paper: 101).
  double backbone_width = 0.5;    ///< Channel multiplier on ResNet's 64/128/256/512. @pre in (0, 4].
  PyramidKind pyramid = PyramidKind::kAfpn;
  int pyramid_channels = 64;      ///< Channels of every pyramid level. @pre in [8, 4096].
  int attention_channels = 32;    ///< Embedding channels of the non-local block (AFPN). @pre ≥ 1.
  int input_width = 320;          ///< Canvas width, px. @pre a multiple of 16 in [64, 4096].
  int input_height = 240;         ///< Canvas height, px. @pre a multiple of 16 in [64, 4096].
  int angle_bins = 18;            ///< Angle classes over 180° (Chu et al. 2018: 18 bins of 10°). @pre ≥ 2.
  /// Anchor size sqrt(w·h) on each level P2..P5 (strides 4, 8, 16, 32), canvas px. @pre 4 values > 0.
  std::vector<double> anchor_sizes{16.0, 32.0, 64.0, 128.0};
  /// Anchor aspect ratios h/w (jaw over opening). @pre non-empty, each > 0.
  std::vector<double> anchor_ratios{0.5, 1.0, 2.0};
  int head_hidden = 256;          ///< Width of the grasp head's two fully connected layers. @pre in [8, 16384].
  int roi_size = 7;               ///< RoIAlign output side, bins. @pre ≥ 1.
  int roi_sampling_ratio = 1;     ///< RoIAlign samples per bin side (our RoIs span few cells). @pre ≥ 1.
  /// A box of this sqrt(area) (canvas px) is pooled from P4; ×2 one level up (FPN eq 1). @pre > 0.
  double roi_canonical_size = 64.0;
  /// The head pools a square of side roi_context × max(w, h) around each box's centre (0: the box
  /// itself, as Chu et al.). A grasp box is the unrotated rectangle, so for a steep grasp the box
  /// alone cuts away the very structure that tells the angle. @pre 0 or ≥ 1.
  double roi_context = 1.25;
  // --- stage 2 (SPEC §3-§4; architecture). Checkpoints written before stage 2 lack these keys and
  // load with both at 0: stage 1 alone.
  /// Channels of the segmentation branch (ASPP on P3, paper §2.3): per-pixel object vs
  /// background. 0: no branch. @pre 0 or in [4, 1024].
  int segmentation_channels = 32;
  /// Channels of the R-CenterNet head on P2 (paper §2.4): object-centre heatmap, size, offset and
  /// angle of a rotated box per object. 0: no head. @pre 0 or in [4, 1024].
  int center_channels = 32;
  /// The R-CenterNet head's input: 0 = P2 of the shared pyramid (its loss trains the shared
  /// features too); C > 0 = a small backbone of its own with C channels at stride 4, on the
  /// normalised image (stage2_heads.h, CenterBackbone). Absent in older checkpoints: 0.
  /// @pre 0 or in [8, 1024]; > 0 needs center_channels > 0.
  int center_backbone_channels = 0;
  std::vector<double> pixel_mean{0.485, 0.456, 0.406};  ///< RGB mean of [0,1] pixels. @pre 3 values.
  std::vector<double> pixel_std{0.229, 0.224, 0.225};   ///< RGB std. @pre 3 values > 0.

  // --- region proposal network (no effect on the weights) ---
  double rpn_fg_iou = 0.7;         ///< Anchor positive at IoU ≥ this (or best for a ground truth).
  double rpn_bg_iou = 0.3;         ///< Anchor negative at IoU < this.
  int rpn_batch_per_image = 256;   ///< Anchors sampled per image for the RPN loss.
  double rpn_positive_fraction = 0.5;
  int rpn_pre_nms_train = 1000;    ///< Top anchors kept per level before NMS (training).
  int rpn_post_nms_train = 500;    ///< Proposals kept per image after NMS (training).
  int rpn_pre_nms_test = 500;
  int rpn_post_nms_test = 100;
  double rpn_nms_iou = 0.7;
  double min_box_size = 1.0;       ///< Proposals narrower than this (canvas px) are dropped.

  // --- grasp head (no effect on the weights) ---
  double head_fg_iou = 0.5;        ///< Proposal positive at IoU ≥ this with a ground-truth box.
  int head_batch_per_image = 128;  ///< Proposals sampled per image for the head loss.
  double head_positive_fraction = 0.5;  ///< 0.5 learnt the angles faster than 0.25 (docs/detector.md).
  double head_nms_iou = 0.3;       ///< Per-angle-class NMS of the final grasps.
  double head_score_threshold = 0.01;
  int detections_per_image = 50;

  // --- stage-2 inference (no effect on the weights; absent in older checkpoints: these defaults)
  double segmentation_threshold = 0.5;  ///< A pixel is object above this probability. @pre in (0, 1).
  int center_max_objects = 16;          ///< Boxes kept per image (heatmap peaks). @pre ≥ 1.
  double center_score_threshold = 0.3;  ///< Heatmap peaks below this are no object. @pre in (0, 1).

  /// Checks every field. @throws std::invalid_argument naming the first bad field and value.
  void Validate() const;
};

/// The two configurations named in SPEC §3/§5: the CPU one chosen by measurement (docs/detector.md)
/// and the paper's (ResNet-101, 256 pyramid channels, full 640×480 frames, AFPN).
ModelConfig CpuModelConfig();
ModelConfig PaperModelConfig();
/// "cpu" | "paper" → config. @throws std::invalid_argument naming the value.
ModelConfig ModelPreset(const std::string& name);

/// The architecture changes a user may ask for on top of a preset or a configuration file (what
/// `graspkit train --backbone/--width/...` sets). An empty field leaves the base's value; a given
/// one replaces it and is validated (a zero is rejected, not ignored).
struct ModelOverrides {
  std::optional<int> backbone_depth;     ///< 18, 34, 50 or 101.
  std::optional<double> backbone_width;  ///< Channel multiplier (1 = the paper's).
  std::optional<std::string> pyramid;    ///< "fpn" | "afpn".
  /// Pyramid channels; the attention gets half of them (at least 1).
  std::optional<int> pyramid_channels;
  std::optional<int> head_hidden;        ///< Grasp head width.
  std::optional<std::string> input;      ///< Network canvas "WIDTHxHEIGHT", pixels.
  std::optional<int> segmentation_channels;  ///< 0 removes the segmentation branch.
  std::optional<int> center_channels;        ///< 0 removes the R-CenterNet head.
  std::optional<int> center_backbone_channels;  ///< > 0: the R-CenterNet head's own backbone.
};

/// `base` with `overrides` applied, validated.
/// @throws std::invalid_argument naming a malformed canvas size ("--input expects WIDTHxHEIGHT
///   ...") or the first field ModelConfig::Validate rejects.
ModelConfig ApplyModelOverrides(ModelConfig base, const ModelOverrides& overrides);

/// Strict JSON. `FromJson` functions throw DataError naming the missing / unknown / bad key,
/// prefixed with `what`, and validate the result.
nlohmann::json ToJson(const ModelConfig& c);
ModelConfig ModelConfigFromJson(const nlohmann::json& j, const std::string& what = "model config");

/// Removes the optional keys (those older files may lack) whose value is what their absence means,
/// from a model / train configuration's JSON: two records of the same configuration written before
/// and after a key was added then compare equal (the fold protocol, nets/cross_validate.h).
void EraseAbsentDefaultsOfModel(nlohmann::json& model_json);

/// The keys whose values differ between two model configurations that change the weights'
/// shapes (architecture fields only), "key: a vs b" each; empty when they are compatible.
std::vector<std::string> ArchitectureDifferences(const ModelConfig& a, const ModelConfig& b);

/// Angle bin of a grasp angle θ (radians, any value: wrapped with period π): bins of width
/// π/bins starting at −π/2, i.e. bin k covers [−π/2 + kπ/bins, −π/2 + (k+1)π/bins).
int AngleToBin(double theta_rad, int bins);
/// Centre angle of bin k, radians, in (−π/2, π/2).
double BinToAngle(int bin, int bins);

}  // namespace graspkit::nets
