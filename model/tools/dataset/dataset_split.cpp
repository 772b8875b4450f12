#include "model/tools/dataset/dataset_split.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "model/base/error.hpp"
#include "model/runtime/io/grasp_dataset.hpp"

namespace grconv {

SplitKind parse_split_kind(const std::string& text) {
  if (text == "all") return SplitKind::all;
  if (text == "image") return SplitKind::image;
  if (text == "object") return SplitKind::object;
  throw Error("split '" + text + "': expected all, image or object");
}

const char* to_string(SplitKind kind) {
  switch (kind) {
    case SplitKind::all: return "all";
    case SplitKind::image: return "image";
    case SplitKind::object: return "object";
  }
  return "?";
}

std::vector<size_t> numpy_legacy_shuffled_range(size_t n, uint32_t seed) {
  std::vector<size_t> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = i;
  std::mt19937 gen(seed);  // numpy's mt19937_seed is MT's init_genrand, as std::mt19937's
  for (size_t i = n; i-- > 1;) {
    // random_interval(max = i): the smallest all-ones mask ≥ i, redraw until ≤ i.
    uint64_t mask = i;
    mask |= mask >> 1, mask |= mask >> 2, mask |= mask >> 4, mask |= mask >> 8, mask |= mask >> 16, mask |= mask >> 32;
    uint64_t value;
    do value = uint64_t(gen()) & mask;
    while (value > i);
    std::swap(x[i], x[size_t(value)]);
  }
  return x;
}

namespace {

// Splits an ordered list of units into (train, test) positions.
void split_units(size_t n, const SplitOptions& o, std::vector<size_t>& train, std::vector<size_t>& test) {
  if (o.folds > 1) {
    if (o.fold < 0 || o.fold >= o.folds) throw Error("split: fold must be in 0.." + std::to_string(o.folds - 1));
    const size_t b = n * size_t(o.fold) / size_t(o.folds), e = n * size_t(o.fold + 1) / size_t(o.folds);
    for (size_t i = 0; i < n; ++i) (i >= b && i < e ? test : train).push_back(i);
    return;
  }
  if (!(o.train_fraction >= 0 && o.train_fraction <= 1)) throw Error("split: train fraction must be in [0, 1]");
  const size_t cut = size_t(std::floor(o.train_fraction * double(n)));
  for (size_t i = 0; i < n; ++i) (i < cut ? train : test).push_back(i);
}

}  // namespace

DatasetSplit make_split(const GraspDataset& dataset, const SplitOptions& options) {
  DatasetSplit split;
  const size_t n = dataset.size();
  if (options.kind == SplitKind::all) {
    for (size_t i = 0; i < n; ++i) split.test.push_back(i);
    return split;
  }
  if (options.kind == SplitKind::image) {
    const auto order = numpy_legacy_shuffled_range(n, options.seed);
    std::vector<size_t> tr, te;
    split_units(n, options, tr, te);
    for (size_t p : tr) split.train.push_back(order[p]);
    for (size_t p : te) split.test.push_back(order[p]);
    return split;
  }
  // Object-wise: shuffle the distinct objects, split them, then list each side's images in dataset order.
  std::vector<std::string> objects;
  std::map<std::string, size_t> object_index;
  for (size_t i = 0; i < n; ++i)
    if (object_index.emplace(dataset.item(i).object, objects.size()).second) objects.push_back(dataset.item(i).object);
  const auto order = numpy_legacy_shuffled_range(objects.size(), options.seed);
  std::vector<size_t> tr, te;
  split_units(objects.size(), options, tr, te);
  std::vector<int> side(objects.size(), 0);  // 0 train, 1 test
  for (size_t p : te) side[order[p]] = 1;
  for (size_t i = 0; i < n; ++i) (side[object_index[dataset.item(i).object]] ? split.test : split.train).push_back(i);
  return split;
}

}  // namespace grconv
