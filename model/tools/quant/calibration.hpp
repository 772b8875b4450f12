#pragma once
// Post-training calibration: run the float model over calibration frames, histogram every channel of every
// activation the int8 graph stores, and turn the histograms into ranges (per channel, and per tensor from the
// merged channels) by one of three methods (docs/quantization.md compares them):
//   minmax      the observed minimum and maximum;
//   percentile  the p-th and (100 − p)-th percentiles (default p = 99.99), robust to rare outliers;
//   mse         the clipping range [α·min, α·max], α ∈ [0.2, 1], that minimises the expected squared uint8
//               quantization error (rounding + clipping) over the histogram.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "model/runtime/graph/bn_fold.hpp"
#include "model/runtime/graph/float_model.hpp"

namespace grconv::quant {

enum class CalibrationMethod { minmax, percentile, mse };
CalibrationMethod parse_calibration_method(const std::string& text);  // throws grconv::Error
const char* to_string(CalibrationMethod method);

struct CalibrationOptions {
  CalibrationMethod method = CalibrationMethod::mse;
  double percentile = 99.99;  // percentile method: in (50, 100]
};

// A histogram over [−range, range) whose range is a power of two that doubles (merging bin pairs exactly)
// whenever a value falls outside, so one pass over any number of frames suffices.
class Histogram {
 public:
  static constexpr int kBins = 2048;

  void add(const float* values, size_t n);
  void merge(const Histogram& other);  // exact: both ranges are powers of two
  uint64_t count() const { return count_; }
  double min() const { return min_; }
  double max() const { return max_; }
  double range() const { return range_; }
  const std::vector<uint64_t>& bins() const { return bins_; }
  double bin_width() const { return 2 * range_ / kBins; }

  // The value below which a fraction q ∈ [0, 1] of the samples lies (linear within a bin, clamped to
  // [min, max]).
  double quantile(double q) const;

  // Expected squared error of quantizing the samples to uint8 over [lo, hi] (lo ≤ 0 ≤ hi), per sample.
  double quantization_mse(double lo, double hi) const;

 private:
  void grow(double abs_max);

  std::vector<uint64_t> bins_;
  double range_ = 0;
  double min_ = 0, max_ = 0;
  uint64_t count_ = 0;
};

struct TensorRange {
  double lo = 0, hi = 0;
};

struct ChannelRanges {
  TensorRange tensor;                 // from all channels together
  std::vector<TensorRange> channels;  // one per channel
};

struct CalibrationResult {
  std::map<std::string, ChannelRanges> tensors;  // every int8 activation (names: int8_tensor_names), "input" too
};

class Calibrator {
 public:
  explicit Calibrator(const ModelWeights& weights);

  const Architecture& arch() const { return arch_; }

  // One calibration frame: [n, H, W] or [1, n, H, W], preprocessed exactly as for inference. Returns the
  // float network's outputs for the frame (so a held-out evaluation needs no second float pass).
  NetworkOutputs add_frame(const Tensor& input);
  int frames() const { return frames_; }

  CalibrationResult ranges(const CalibrationOptions& options) const;

  const std::vector<Histogram>& histograms(const std::string& tensor) const;  // per channel

 private:
  Architecture arch_;
  std::vector<FoldedLayer> layers_;
  std::map<std::string, std::vector<Histogram>> tensors_;
  int frames_ = 0;
};

// The range a method picks from one histogram (relu: the tensor is known to be ≥ 0, lo is 0).
TensorRange choose_range(const Histogram& h, const CalibrationOptions& options, bool relu);

// Every int8 activation of the float model for one input, by int8 tensor name ("input", "conv1", ...,
// "res3.mid", ..., "conv5"), each [C, H, W], and (when `outputs` is given) the four maps. For calibration and
// for layer-by-layer error reports.
std::map<std::string, Tensor> float_activations(const Architecture& arch, const std::vector<FoldedLayer>& layers,
                                                const Tensor& input, NetworkOutputs* outputs = nullptr);

}  // namespace grconv::quant
