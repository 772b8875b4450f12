#pragma once
// Training maps from ground-truth rectangles (GraspRectangles.draw, docs/pipeline.md) and the network targets
// built from them (§4.2). Each rectangle paints the middle third of its closing axis (compact polygon, around its
// truncated integer centre); later rectangles overwrite earlier ones (file order).
#include "model/base/tensor.hpp"
#include "model/runtime/decode/grasp_rectangle.hpp"

namespace grconv {

// pos = 1 inside, angle = rectangle angle (rad), width = rectangle length (px); 0 elsewhere. Each output is
// reshaped to [height, width] if needed (no allocation when it already has that shape).
void draw_grasp_maps(const GraspRectangles& rects, int height, int width, Tensor& pos, Tensor& angle, Tensor& length);

// The four training targets of GraspDatasetBase.__getitem__ for an S×S output: pos, cos(2·angle), sin(2·angle),
// clip(length, 0, S/2) / (S/2) (computed in double as the reference, stored float32). Outside every rectangle
// angle = 0, so cos = 1 and sin = 0.
struct GraspTargets {
  Tensor pos, cos, sin, width;
};
void grasp_training_targets(const GraspRectangles& rects, int size, GraspTargets& out);

}  // namespace grconv
