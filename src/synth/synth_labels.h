#pragma once
// Private to graspkit_synth: a scene's labels read off its rendered segmentation (the object's
// rotated box and the antipodal grasps across its mask), and the Cornell grasp text. The scene
// drawing, the simulated verification and the writing of a sample are in synth.cpp.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "graspkit/synth/synth.h"

namespace graspkit::sim::synth_labels {

// The segmentation of a rendered frame, read by pixel.
class LabelImage {
 public:
  explicit LabelImage(const RenderedFrame& f) : f_(f) {}
  // The label at the pixel nearest to p; 0 outside the image.
  int At(const Eigen::Vector2d& p) const {
    const long u = std::lround(p.x()), v = std::lround(p.y());
    if (u < 0 || v < 0 || u >= f_.width || v >= f_.height) return 0;
    return f_.segmentation[static_cast<size_t>(v) * f_.width + u];
  }
  const RenderedFrame& frame() const { return f_; }

 private:
  const RenderedFrame& f_;
};

// One object's labels: its box, and its grasps with the local width across the mask, metres.
struct ObjectLabels {
  SynthObject object;
  std::vector<std::pair<Grasp, double>> grasps;  // with the local width, metres
};

// The box, and up to M antipodal grasps across the object's mask: centres on runs across its
// principal axis at evenly spread positions, each turned to the narrowest local section.
ObjectLabels LabelObject(const SynthParams& p, const SceneParams& cell, double max_opening_m,
                         const LabelImage& L, int k, const std::string& name);

// Cornell's grasp text (cpos.txt / cneg.txt): four corner lines per grasp, at 0.01 px.
std::string LabelText(const std::vector<Grasp>& grasps);

}  // namespace graspkit::sim::synth_labels
