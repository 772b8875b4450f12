#include "model/tools/quant/calibration.hpp"

#include <algorithm>
#include <cmath>

#include "model/base/error.hpp"
#include "model/runtime/graph/float_model.hpp"
#include "model/runtime/quant/quantized_model.hpp"

namespace grconv::quant {

CalibrationMethod parse_calibration_method(const std::string& text) {
  if (text == "minmax") return CalibrationMethod::minmax;
  if (text == "percentile") return CalibrationMethod::percentile;
  if (text == "mse") return CalibrationMethod::mse;
  throw Error("unknown calibration method '" + text + "' (minmax, percentile, mse)");
}

const char* to_string(CalibrationMethod method) {
  switch (method) {
    case CalibrationMethod::minmax: return "minmax";
    case CalibrationMethod::percentile: return "percentile";
    case CalibrationMethod::mse: return "mse";
  }
  return "?";
}

// ---- Histogram ----

void Histogram::grow(double abs_max) {
  if (bins_.empty()) {
    bins_.assign(kBins, 0);
    range_ = std::ldexp(1.0, -20);
  }
  while (abs_max >= range_) {
    // Old bin i covers [−R + i·w, −R + (i+1)·w); in the doubled range it falls into bin N/4 + i/2.
    std::vector<uint64_t> merged(kBins, 0);
    for (int i = 0; i < kBins; ++i) merged[size_t(kBins / 4 + i / 2)] += bins_[size_t(i)];
    bins_.swap(merged);
    range_ *= 2;
  }
}

void Histogram::add(const float* values, size_t n) {
  if (n == 0) return;
  float lo = values[0], hi = values[0];
  for (size_t i = 0; i < n; ++i) {
    // Per value: min/max skip a NaN in the middle, which would then be cast to a bin index (undefined).
    if (!std::isfinite(values[i])) throw Error("calibration: activation is not finite");
    lo = std::min(lo, values[i]);
    hi = std::max(hi, values[i]);
  }
  if (count_ == 0) {
    min_ = lo, max_ = hi;
  } else {
    min_ = std::min(min_, double(lo)), max_ = std::max(max_, double(hi));
  }
  grow(std::max(std::fabs(double(lo)), std::fabs(double(hi))));
  const double inv_width = kBins / (2 * range_);
  for (size_t i = 0; i < n; ++i) {
    const int b = int((double(values[i]) + range_) * inv_width);
    ++bins_[size_t(std::clamp(b, 0, kBins - 1))];
  }
  count_ += n;
}

void Histogram::merge(const Histogram& other) {
  if (other.count_ == 0) return;
  if (count_ == 0) {
    *this = other;
    return;
  }
  grow(other.range_ / 2);  // now range_ ≥ other.range_
  // Other's bin i covers [−r + i·w', ...); with range_ = f·r it falls into bin (N·(f − 1)/2 + i) / f, in 64 bits
  // (ranges 2^22 apart overflow int). Beyond f = 2^40 the bin no longer depends on f (N/2 − 1 or N/2).
  const double ratio = range_ / other.range_;
  const int64_t factor = ratio < 0x1p40 ? int64_t(std::llround(ratio)) : int64_t(1) << 40;
  for (int i = 0; i < kBins; ++i)
    bins_[size_t((int64_t(kBins / 2) * (factor - 1) + i) / factor)] += other.bins_[size_t(i)];
  min_ = std::min(min_, other.min_), max_ = std::max(max_, other.max_);
  count_ += other.count_;
}

double Histogram::quantile(double q) const {
  if (count_ == 0) return 0;
  if (q <= 0) return min_;
  if (q >= 1) return max_;
  const double target = q * double(count_);
  double cumulative = 0;
  const double w = bin_width();
  for (int i = 0; i < kBins; ++i) {
    const double c = double(bins_[size_t(i)]);
    if (cumulative + c >= target && c > 0) {
      const double v = -range_ + w * (i + (target - cumulative) / c);
      return std::clamp(v, min_, max_);
    }
    cumulative += c;
  }
  return max_;
}

double Histogram::quantization_mse(double lo, double hi) const {
  if (count_ == 0) return 0;
  const double scale = std::max(hi - lo, 1e-12) / 255.0;
  const double zero = std::clamp(std::round(-lo / scale), 0.0, 255.0);
  const double w = bin_width();
  double err = 0;
  for (int i = 0; i < kBins; ++i) {
    const uint64_t c = bins_[size_t(i)];
    if (c == 0) continue;
    const double v = -range_ + w * (i + 0.5);
    const double q = std::clamp(std::round(v / scale) + zero, 0.0, 255.0);
    const double e = v - scale * (q - zero);
    err += double(c) * e * e;
  }
  return err / double(count_);
}

// ---- Ranges ----

TensorRange choose_range(const Histogram& h, const CalibrationOptions& options, bool relu) {
  TensorRange r{std::min(h.min(), 0.0), std::max(h.max(), 0.0)};
  if (relu) r.lo = 0;
  switch (options.method) {
    case CalibrationMethod::minmax: break;
    case CalibrationMethod::percentile: {
      if (!(options.percentile > 50 && options.percentile <= 100))
        throw Error("calibration: percentile " + std::to_string(options.percentile) + " is not in (50, 100]");
      const double p = options.percentile / 100.0;
      r.hi = std::max(h.quantile(p), 0.0);
      if (!relu) r.lo = std::min(h.quantile(1 - p), 0.0);
      break;
    }
    case CalibrationMethod::mse: {
      const TensorRange full = r;
      double best = h.quantization_mse(full.lo, full.hi);
      for (int k = 1; k <= 160; ++k) {
        const double alpha = 1.0 - k / 200.0;
        const double e = h.quantization_mse(alpha * full.lo, alpha * full.hi);
        if (e < best) best = e, r = {alpha * full.lo, alpha * full.hi};
      }
      break;
    }
  }
  if (r.hi - r.lo < 1e-8) r.hi = r.lo + 1e-8;  // a constant (dead) tensor still needs a positive scale
  return r;
}

// ---- Float forward over the int8 graph's tensors ----

std::map<std::string, Tensor> float_activations(const Architecture& arch, const std::vector<FoldedLayer>& layers,
                                                const Tensor& input, NetworkOutputs* outputs) {
  const auto [h, w] = validate_network_input(input, arch);
  std::map<std::string, Tensor> t;
  Tensor x = input;
  x.shape = {arch.input_channels, h, w};
  t["input"] = std::move(x);
  const auto graph = int8_graph(arch);
  for (size_t li = 0; li < graph.size(); ++li) {
    const auto& g = graph[li];
    if (g.kind == QLayerKind::heads) {  // conv6 (folded layer li) then the heads, in float
      if (!outputs) break;
      const Tensor conv6 = run_float_layer(layers.at(li), t.at(g.input));
      Tensor* maps[4] = {&outputs->pos, &outputs->cos, &outputs->sin, &outputs->width};
      for (size_t head = 0; head < 4; ++head) {
        *maps[head] = run_float_layer(layers.at(li + 1 + head), conv6);
        maps[head]->shape = {maps[head]->dim(1), maps[head]->dim(2)};
      }
      break;
    }
    Tensor y = run_float_layer(layers.at(li), t.at(g.input));
    if (!g.residual.empty()) {
      const Tensor& r = t.at(g.residual);
      for (size_t i = 0; i < y.data.size(); ++i) y.data[i] += r.data[i];
    }
    t[g.output] = std::move(y);
  }
  return t;
}

Calibrator::Calibrator(const ModelWeights& weights) : arch_(weights.arch), layers_(fold_model(weights)) {
  for (const auto& name : int8_tensor_names(arch_)) tensors_[name].resize(size_t(int8_tensor_channels(arch_, name)));
}

NetworkOutputs Calibrator::add_frame(const Tensor& input) {
  NetworkOutputs out;
  const auto acts = float_activations(arch_, layers_, input, &out);
  for (auto& [name, hists] : tensors_) {
    const Tensor& a = acts.at(name);
    const size_t plane = size_t(a.dim(1) * a.dim(2));
    for (size_t c = 0; c < hists.size(); ++c) hists[c].add(a.ptr() + c * plane, plane);
  }
  ++frames_;
  return out;
}

const std::vector<Histogram>& Calibrator::histograms(const std::string& tensor) const {
  auto it = tensors_.find(tensor);
  if (it == tensors_.end()) throw Error("calibration: no tensor '" + tensor + "'");
  return it->second;
}

CalibrationResult Calibrator::ranges(const CalibrationOptions& options) const {
  if (frames_ == 0) throw Error("calibration: no frames were added");
  CalibrationResult r;
  for (const auto& [name, hists] : tensors_) {
    const bool relu = int8_tensor_is_relu(arch_, name);
    ChannelRanges& cr = r.tensors[name];
    Histogram all;
    for (const auto& h : hists) {
      cr.channels.push_back(choose_range(h, options, relu));
      all.merge(h);
    }
    cr.tensor = choose_range(all, options, relu);
  }
  return r;
}

}  // namespace grconv::quant
