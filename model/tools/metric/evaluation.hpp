#pragma once
// Dataset evaluation with the rectangle metric, as the reference's evaluate.py (rotation 0, zoom 1, one sample per
// image): preprocess → network → decode → match against the ground truth. A bad image is recorded as skipped
// with its reason; the run goes on.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "model/runtime/io/grasp_dataset.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/network.hpp"

namespace grconv {

struct EvalOptions {
  DecodeMode decode = DecodeMode::parity;
  int grasps = 1;                   // detections per image (evaluate.py --n-grasps)
  double iou_threshold = 0.25;      // strict >
  bool strict_ground_truth = true;  // skip images whose grasp file has any malformed line (false: reference leniency)
  float width_scale = 0;            // px per raw width unit; 0 = the decode mode's (DecodeOptions::width_scale)
};

struct ImageResult {
  size_t index = 0;
  std::string id, grasp_file;
  bool skipped = false;
  std::string skip_reason;
  bool success = false;
  double best_iou = 0;
  int n_gt = 0;
  CropWindow crop;
  std::vector<Grasp> detections;  // best first
};

struct EvalSummary {
  int n = 0;  // evaluated images (skipped ones excluded)
  int correct = 0;
  int skipped = 0;
  double success_rate = 0;
  std::vector<ImageResult> images;  // in evaluation order, skipped ones included
};

// What a progress callback may look at for the image just evaluated (null when it was skipped).
struct EvalImageContext {
  const Example* example = nullptr;
  const GraspDecoder* decoder = nullptr;  // smoothed maps of this image
};
using EvalProgress =
    std::function<void(size_t done, size_t total, const ImageResult& last, const EvalImageContext& context)>;

EvalSummary evaluate_dataset(Network& network, const GraspDataset& dataset, const std::vector<size_t>& indices,
                             const EvalOptions& options, const EvalProgress& progress = {});

}  // namespace grconv
