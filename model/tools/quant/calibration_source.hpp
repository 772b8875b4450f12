#pragma once
// Where calibration (and comparison) frames come from: a folder of network inputs (.npy [n,H,W] / [1,n,H,W]
// float32, or .npz with member 'x'), or a Cornell / Jacquard dataset folder whose frames are preprocessed
// exactly as for inference (model/runtime/preprocess, the dataset's crop).
#include <memory>
#include <string>
#include <vector>

#include "model/base/tensor.hpp"
#include "model/runtime/graph/architecture.hpp"

namespace grconv {
class GraspDataset;
}

namespace grconv::quant {

enum class FrameSourceKind { npy, cornell, jacquard };
const char* to_string(FrameSourceKind kind);

class FrameSource {
 public:
  // kind_hint: "auto" (npy files in the folder, else Cornell, else Jacquard), "npy", "cornell", "jacquard".
  // max_frames > 0 keeps that many, evenly spaced over the sorted list. Throws grconv::Error when the folder
  // holds nothing usable.
  FrameSource(const std::string& dir, const Architecture& arch, const std::string& kind_hint = "auto",
              int max_frames = 0);
  ~FrameSource();

  FrameSourceKind kind() const { return kind_; }
  const std::string& dir() const { return dir_; }
  size_t size() const { return names_.size(); }
  const std::string& name(size_t i) const { return names_.at(i); }  // file name or dataset id

  // The network input [n, S, S] of frame i (throws grconv::Error naming the file on a bad frame).
  Tensor load(size_t i) const;

 private:
  FrameSourceKind kind_ = FrameSourceKind::npy;
  std::string dir_;
  Architecture arch_;
  std::vector<std::string> names_, paths_;  // paths_: npy files
  std::vector<size_t> dataset_index_;
  std::unique_ptr<GraspDataset> dataset_;
};

}  // namespace grconv::quant
