#pragma once
// Train/test splits, reproducible from a seed (docs/pipeline.md).
//  image-wise: the reference's --ds-shuffle split: indices 0..N−1 shuffled with numpy's legacy
//    RandomState(seed).shuffle (MT19937, Fisher-Yates from the end, masked rejection), test = the tail after
//    floor(train_fraction·N). With folds > 1, test = fold `fold` of `folds` contiguous chunks of that order.
//  object-wise: the same on the list of distinct objects (DatasetItem::object, first-appearance order); an
//    object's images all land on one side. Cornell object ids come from a z.txt next to the files
//    ("<image number> <object id> ..." per line); without it each Cornell folder counts as one object and a
//    flat folder falls back to contiguous runs of 5 images (documented in docs/pipeline.md). Jacquard objects are
//    the scene folders.
//  all: every image in the test set (what `grconv eval` uses by default).
#include <cstdint>
#include <string>
#include <vector>

namespace grconv {

class GraspDataset;

enum class SplitKind { all, image, object };
SplitKind parse_split_kind(const std::string& text);  // "all" | "image" | "object"
const char* to_string(SplitKind kind);

struct SplitOptions {
  SplitKind kind = SplitKind::all;
  double train_fraction = 0.9;  // used when folds <= 1
  int folds = 1;
  int fold = 0;         // 0-based, < folds
  uint32_t seed = 123;  // the reference's --random-seed
};

struct DatasetSplit {
  std::vector<size_t> train, test;  // dataset indices; test keeps the shuffled order (as the reference's sampler list)
};

DatasetSplit make_split(const GraspDataset& dataset, const SplitOptions& options);

// numpy.random.RandomState(seed).shuffle(list(range(n))) exactly.
std::vector<size_t> numpy_legacy_shuffled_range(size_t n, uint32_t seed);

}  // namespace grconv
