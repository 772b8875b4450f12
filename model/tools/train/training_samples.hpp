#pragma once
// One training example as the reference's GraspDatasetBase.__getitem__ builds it (docs/pipeline.md):
// rotation by a multiple of 90° about the ground truth's centre (Cornell) or the image centre (Jacquard),
// zoom into the centre by a factor in [0.5, 1], then the network input ([depth, r, g, b], as at inference)
// and the four target maps drawn from the transformed rectangles.
// Differences from the reference, for speed and simplicity: the zoom is applied as a smaller crop window that
// the preprocessor resizes to S, so depth is normalised over the zoomed window rather than before zooming; and
// the width target is clip(length, 0, width_norm) / width_norm with width_norm = 112 px whatever the crop
// size S (the reference uses S/2, i.e. 112 at S = 224), so a network trained on smaller crops predicts the
// same width scale that the decoder (× 150) expects at 224.
#include "model/runtime/io/grasp_dataset.hpp"
#include "model/tools/dataset/grasp_maps.hpp"
#include "model/runtime/preprocess/preprocess.hpp"

namespace grconv::train {

struct Augmentation {
  int quarter_turns = 0;  // rotation = quarter_turns · 90°, anticlockwise on screen
  double zoom = 1.0;      // (0, 1]: 1 = none
};

class SampleMaker {
 public:
  SampleMaker(const GraspDataset& dataset, InputMode mode, double width_norm = 112.0);

  // Writes example `index` into `input` ([n, S, S]), `targets` (S×S each) and `gt` (network pixels).
  // Throws grconv::Error when the example cannot be loaded (bad file): the caller skips it.
  void make(size_t index, const Augmentation& augmentation, Tensor& input, GraspTargets& targets, GraspRectangles& gt);

 private:
  const GraspDataset& dataset_;
  Preprocessor preprocessor_;
  double width_norm_;
  RgbdFrame rotated_;
  Tensor angle_, length_;
};

// Rotates a frame by quarter_turns · 90° anticlockwise about (centre_row, centre_col), keeping its size, with
// skimage's 'symmetric' border (OpenCV BORDER_REFLECT) for the area rotated in from outside.
void rotate_frame(const RgbdFrame& in, int quarter_turns, double centre_row, double centre_col, RgbdFrame& out);

}  // namespace grconv::train
