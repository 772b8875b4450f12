#include "model/tools/quant/quantizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/int8/fixed_point.hpp"
#include "kernels/int8/int8_ops.hpp"
#include "model/base/error.hpp"

namespace grconv::quant {
namespace k8 = kernels::int8;
namespace {

// A folded float layer's weight as [out][k][k][in]. PyTorch keeps Conv2d as [out][in][k][k] and
// ConvTranspose2d as [in][out][k][k]; `flip` turns a stride-1 transposed kernel into the equivalent plain
// convolution kernel (spatially reversed).
std::vector<float> to_ohwi(const FoldedLayer& l, bool flip) {
  const int in = l.spec.in_channels, out = l.spec.out_channels, k = l.spec.kernel;
  const bool transposed = l.spec.op == LayerOp::conv_transpose;
  std::vector<float> w(size_t(out) * k * k * in);
  for (int o = 0; o < out; ++o)
    for (int i = 0; i < in; ++i)
      for (int ky = 0; ky < k; ++ky)
        for (int kx = 0; kx < k; ++kx) {
          const int sy = flip ? k - 1 - ky : ky, sx = flip ? k - 1 - kx : kx;
          const size_t src = transposed ? ((size_t(i) * out + o) * k + sy) * k + sx
                                        : ((size_t(o) * in + i) * k + sy) * k + sx;
          w[((size_t(o) * k + ky) * k + kx) * in + i] = l.weight.data[src];
        }
  return w;
}

// heads ∘ conv6 as one convolution (all in double): with conv6 as a plain convolution C6[c][i][ky][kx]
// (flipped transposed kernel, padding 4) and head h's kernel H[h][c][a][b] (2×2, no padding),
//   K[h][dy][dx][i] = Σ_c Σ_{a+ky=dy, b+kx=dx} H[h][c][a][b] · C6[c][i][ky][kx],
//   bias[h] = b_h + Σ_c Σ_{a,b} H[h][c][a][b] · b6[c].
// The heads read conv6 only at its valid outputs, so zero-padding conv5 by 4 reproduces conv6's padding.
void compose_conv6_heads(const FoldedLayer& conv6, const std::vector<const FoldedLayer*>& heads, std::vector<float>& w,
                         std::vector<float>& bias) {
  const int c6 = conv6.spec.out_channels, in = conv6.spec.in_channels, k6 = conv6.spec.kernel;
  const std::vector<float> c6w = to_ohwi(conv6, conv6.spec.op == LayerOp::conv_transpose);  // [c][ky][kx][i]
  const int kh = heads.at(0)->spec.kernel, k = k6 + kh - 1;
  w.assign(heads.size() * size_t(k) * k * in, 0.0f);
  bias.assign(heads.size(), 0.0f);
  std::vector<double> acc(size_t(k) * k * in);
  for (size_t h = 0; h < heads.size(); ++h) {
    const FoldedLayer& head = *heads[h];  // PyTorch [1][c][a][b]
    std::fill(acc.begin(), acc.end(), 0.0);
    double b = head.bias.data.at(0);
    for (int c = 0; c < c6; ++c)
      for (int a = 0; a < kh; ++a)
        for (int bb = 0; bb < kh; ++bb) {
          const double hw = head.weight.data[(size_t(c) * kh + a) * kh + bb];
          b += hw * conv6.bias.data[size_t(c)];
          for (int ky = 0; ky < k6; ++ky)
            for (int kx = 0; kx < k6; ++kx)
              for (int i = 0; i < in; ++i)
                acc[((size_t(a + ky) * k) + bb + kx) * in + i] += hw * c6w[((size_t(c) * k6 + ky) * k6 + kx) * in + i];
        }
    for (size_t j = 0; j < acc.size(); ++j) w[h * acc.size() + j] = float(acc[j]);
    bias[h] = float(b);
  }
}

k8::QuantizedMultiplier encode(double m, const std::string& where) {
  k8::QuantizedMultiplier q;
  if (!k8::quantize_multiplier(m, q))
    throw Error("quantize: " + where + ": multiplier " + std::to_string(m) + " cannot be represented");
  return q;
}

// Symmetric per-output-channel int8 weights, int32 bias, and the requantization for one layer. `w` already
// has the input's per-channel scales folded in, so the accumulator of channel o is worth weight_scale[o].
void quantize_layer(QuantizedLayer& l, const std::vector<float>& w, const std::vector<float>& bias,
                    const std::vector<double>* out_scale, const std::vector<double>* residual_scale) {
  const int out = l.out_channels;
  const size_t per_out = size_t(l.kernel) * l.kernel * l.in_channels;
  const double fine = l.residual.empty() ? 1.0 : double(1 << k8::kResidualFineBits);
  l.weights.assign(w.size(), 0);
  l.bias.assign(size_t(out), 0);
  l.weight_scale.assign(size_t(out), 0);
  for (int o = 0; o < out; ++o) {
    double amax = 0;
    for (size_t j = 0; j < per_out; ++j) amax = std::max(amax, std::fabs(double(w[o * per_out + j])));
    // An all-zero channel gets the scale that makes its multiplier 1 (its accumulator is the bias alone).
    const float sw = float(amax > 0 ? amax / 127.0 : (out_scale ? (*out_scale)[size_t(o)] : 1.0));
    l.weight_scale[size_t(o)] = sw;
    for (size_t j = 0; j < per_out; ++j) {
      const double q = std::nearbyint(double(w[o * per_out + j]) / double(sw));
      l.weights[o * per_out + j] = int8_t(std::clamp(q, -127.0, 127.0));
    }
    const double b = std::nearbyint(double(bias[size_t(o)]) / double(sw));
    if (std::fabs(b) > double(1 << 30))
      throw Error("quantize: " + l.name + " channel " + std::to_string(o) + ": bias does not fit the accumulator");
    l.bias[size_t(o)] = int32_t(b);
  }
  if (l.kind == QLayerKind::heads) {
    l.output_scale = l.weight_scale;
    return;
  }
  l.multiplier.assign(size_t(out), 0);
  l.shift.assign(size_t(out), 0);
  for (int o = 0; o < out; ++o) {
    const auto q = encode(double(l.weight_scale[size_t(o)]) / (*out_scale)[size_t(o)] * fine, l.name);
    l.multiplier[size_t(o)] = q.multiplier;
    l.shift[size_t(o)] = q.shift;
  }
  if (!l.residual.empty()) {
    const auto q = encode((*residual_scale)[0] / (*out_scale)[0] * fine, l.name + " residual");
    l.residual_multiplier = q.multiplier;
    l.residual_shift = q.shift;
  }
}

// The common per-channel shape of the residual stream's scales: each channel's largest share of its
// tensor's range over the stream's tensors.
std::vector<double> stream_profile(const std::vector<std::string>& stream, const CalibrationResult& ranges) {
  std::vector<double> k;
  for (const auto& name : stream) {
    const auto& ch = ranges.tensors.at(name).channels;
    if (k.empty()) k.assign(ch.size(), 0.0);
    if (ch.size() != k.size()) throw Error("quantize: residual stream tensors differ in channel count");
    double tensor_max = 0;
    for (const auto& r : ch) tensor_max = std::max({tensor_max, -r.lo, r.hi});
    if (tensor_max <= 0) continue;
    for (size_t c = 0; c < ch.size(); ++c) k[c] = std::max(k[c], std::max(-ch[c].lo, ch[c].hi) / tensor_max);
  }
  for (double& v : k) v = std::max(v, 1e-3);
  return k;
}

}  // namespace

TensorQuant tensor_quant_from_ranges(const std::vector<TensorRange>& channels, bool relu,
                                     const std::vector<double>* profile) {
  const size_t n = channels.size();
  if (n == 0) throw Error("quantize: tensor without channels");
  if (profile && profile->size() != n) throw Error("quantize: scale profile size");
  std::vector<double> lo(n), hi(n);
  for (size_t c = 0; c < n; ++c) {
    if (!std::isfinite(channels[c].lo) || !std::isfinite(channels[c].hi)) throw Error("quantize: range is not finite");
    lo[c] = relu ? 0.0 : std::min(channels[c].lo, 0.0);
    hi[c] = std::max(channels[c].hi, 0.0);
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Per-channel scales for zero point z (∞ where z cannot cover the channel's sign).
  auto scales_for = [&](int z) {
    std::vector<double> s(n);
    for (size_t c = 0; c < n; ++c) {
      const double below = lo[c] < 0 ? (z > 0 ? -lo[c] / z : kInf) : 0.0;
      const double above = hi[c] > 0 ? (z < 255 ? hi[c] / (255 - z) : kInf) : 0.0;
      s[c] = std::max(below, above);
    }
    if (profile) {
      double alpha = 0;
      for (size_t c = 0; c < n; ++c) alpha = std::max(alpha, s[c] / (*profile)[c]);
      if (!(alpha > 0)) alpha = 1e-8;
      for (size_t c = 0; c < n; ++c) s[c] = alpha * (*profile)[c];
    }
    double top = 0;
    for (double v : s) top = std::max(top, v);
    // A dead channel (range 0) still needs a scale; keep it within 10^4 of the tensor's largest.
    for (double& v : s) v = std::max({v, top * 1e-4, 1e-10});
    return s;
  };
  auto cost = [&](const std::vector<double>& s) {
    double sum = 0;
    for (double v : s) sum += std::log(v);  // finer scales are better: minimise the geometric mean
    return sum;
  };
  TensorQuant q;
  q.zero_point = 0;
  q.scale = scales_for(0);
  if (!relu) {
    double best = cost(q.scale);
    for (int z = 1; z <= 255; ++z) {
      auto s = scales_for(z);
      const double c = cost(s);
      if (c < best) best = c, q.zero_point = z, q.scale = std::move(s);
    }
  }
  for (double v : q.scale)
    if (!std::isfinite(v)) throw Error("quantize: no zero point covers the calibrated range");
  return q;
}

QuantizedModel quantize_model(const ModelWeights& weights, const CalibrationResult& ranges, nlohmann::json provenance,
                              const QuantizeOptions& options) {
  const auto folded = fold_model(weights);
  QuantizedModel m;
  m.arch = weights.arch;
  m.provenance = std::move(provenance);
  m.provenance["activation_scales"] = options.per_channel_activations ? "per channel" : "per tensor";
  m.layers = int8_graph(m.arch);

  const auto stream = residual_stream_tensors(m.arch);
  for (const auto& name : int8_tensor_names(m.arch)) {
    auto it = ranges.tensors.find(name);
    if (it == ranges.tensors.end()) throw Error("quantize: calibration has no range for tensor '" + name + "'");
    const size_t channels = size_t(int8_tensor_channels(m.arch, name));
    if (it->second.channels.size() != channels)
      throw Error("quantize: calibration of '" + name + "' has the wrong channel count");
    const bool relu = int8_tensor_is_relu(m.arch, name);
    if (!options.per_channel_activations) {
      m.tensors[name] = tensor_quant_from_ranges(std::vector<TensorRange>(channels, it->second.tensor), relu);
      continue;
    }
    const bool in_stream = std::find(stream.begin(), stream.end(), name) != stream.end();
    const std::vector<double> profile = in_stream ? stream_profile(stream, ranges) : std::vector<double>{};
    m.tensors[name] = tensor_quant_from_ranges(it->second.channels, relu, in_stream ? &profile : nullptr);
  }

  for (size_t li = 0; li < m.layers.size(); ++li) {
    QuantizedLayer& l = m.layers[li];
    std::vector<float> w, b;
    if (l.kind == QLayerKind::heads) {
      // Folded layer li is conv6, li + 1 .. li + 4 the heads.
      std::vector<const FoldedLayer*> heads;
      for (size_t h = 0; h < size_t(m.arch.heads); ++h) heads.push_back(&folded.at(li + 1 + h));
      compose_conv6_heads(folded.at(li), heads, w, b);
    } else {
      const FoldedLayer& f = folded.at(li);
      const bool flip = f.spec.op == LayerOp::conv_transpose && l.kind == QLayerKind::conv;  // conv6
      w = to_ohwi(f, flip);
      b = f.bias.data;
    }
    // Fold the input's per-channel scales into the weights: Σ w·x = Σ (w·s[i])·(q − z).
    const auto& s_in = m.tensors.at(l.input).scale;
    const size_t taps = w.size() / size_t(l.in_channels);
    for (size_t t = 0; t < taps; ++t)
      for (int i = 0; i < l.in_channels; ++i) w[t * size_t(l.in_channels) + size_t(i)] *= float(s_in[size_t(i)]);
    const std::vector<double>* s_out = l.output.empty() ? nullptr : &m.tensors.at(l.output).scale;
    const std::vector<double>* s_res = l.residual.empty() ? nullptr : &m.tensors.at(l.residual).scale;
    quantize_layer(l, w, b, s_out, s_res);
  }
  validate_quantized_model(m);
  return m;
}

}  // namespace grconv::quant
