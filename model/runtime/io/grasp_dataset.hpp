#pragma once
// Cornell and Jacquard datasets as the reference evaluates them (docs/pipeline.md, rotation 0, zoom 1):
// file listing, one example = full-size frame + the window the network sees + ground truth in network-input
// pixels. Image-wise and object-wise splits live in dataset_split.hpp.
#include <optional>
#include <string>
#include <vector>

#include "model/runtime/io/grasp_files.hpp"
#include "model/runtime/preprocess/preprocess.hpp"

namespace grconv {

enum class DatasetKind { cornell, jacquard };
DatasetKind parse_dataset_kind(const std::string& text);  // "cornell" | "jacquard"; throws grconv::Error
const char* to_string(DatasetKind kind);

struct DatasetItem {
  std::string id;          // "pcd0190", "0_1d7830c5d0322518d95aa859a460a9ec"
  std::string object;      // object identity for object-wise splits (see dataset_split.hpp)
  std::string grasp_path;  // cpos.txt / _grasps.txt
  std::string depth_path;  // d.tiff, else the point cloud pcdNNNN.txt (Cornell); perfect_depth.tiff (Jacquard)
  std::string rgb_path;    // r.png / _RGB.png
};

struct Example {
  RgbdFrame frame;     // images as stored (Cornell 640×480, Jacquard 1024×1024)
  CropWindow crop;     // Cornell: 224 window centred on the mean GT corner (clamped); Jacquard: the full image
  GraspRectangles gt;  // in network-input pixels, after the reference's offset/scale and integer truncation
};

class GraspDataset {
 public:
  // Lists root/*/pcd*cpos.txt and root/pcd*cpos.txt (Cornell) or root/*/*_grasps.txt (Jacquard), sorted by path
  // as the reference's sorted glob. Throws grconv::Error when nothing is found.
  GraspDataset(DatasetKind kind, const std::string& root, int output_size = 224);

  DatasetKind kind() const { return kind_; }
  const std::string& root() const { return root_; }
  int output_size() const { return output_size_; }
  size_t size() const { return items_.size(); }
  const DatasetItem& item(size_t i) const { return items_.at(i); }
  const std::vector<DatasetItem>& items() const { return items_; }

  // The ground truth alone (network-input pixels); `problems` receives any malformed-line reports.
  GraspRectangles ground_truth(size_t i, std::vector<GraspFileProblem>* problems = nullptr) const;

  // Loads one example. A malformed grasp file (any problem), a file with no usable rectangle, a missing or
  // unreadable image → grconv::Error naming the file (and line): callers skip the image, not the run.
  // strict = false keeps the reference's leniency instead: bad rectangles are dropped, the rest used.
  Example load(size_t i, bool strict = true) const;

 private:
  DatasetKind kind_;
  std::string root_;
  int output_size_;
  std::vector<DatasetItem> items_;
};

}  // namespace grconv
