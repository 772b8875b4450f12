#include "model/runtime/quant/int8_executor.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <new>

#include "model/base/error.hpp"
#include "model/runtime/quant/arena.hpp"

namespace grconv::quant {
namespace k8 = kernels::int8;

// 64-byte aligned, zero-initialised bytes.
struct Int8Executor::Buffer {
  uint8_t* data = nullptr;
  size_t size = 0;
  explicit Buffer(size_t n) : size(n) {
    data = static_cast<uint8_t*>(::operator new(std::max<size_t>(n, 64), std::align_val_t(64)));
    std::memset(data, 0, std::max<size_t>(n, 64));
  }
  ~Buffer() { ::operator delete(data, std::align_val_t(64)); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
};

struct Int8Executor::Step {
  QLayerKind kind = QLayerKind::conv;
  std::string name;
  k8::ConvGeometry g;
  const void* packed = nullptr;
  int in = -1, out = -1, residual = -1;  // tensor indices
  k8::OutputStage stage;
  k8::ConvRunFn run = nullptr;
  k8::HeadsRunFn heads = nullptr;
  int rows = 0;
};

namespace {

size_t align64(size_t n) { return (n + 63) / 64 * 64; }

k8::ConvGeometry geometry(const QuantizedLayer& l, int in_h, int in_w) {
  k8::ConvGeometry g;
  g.in_h = in_h, g.in_w = in_w, g.in_c = l.in_channels, g.out_c = l.out_channels;
  g.kernel = l.kernel, g.stride = l.stride, g.pad_top = g.pad_left = l.padding;
  if (l.kind == QLayerKind::conv_transpose) {
    g.out_h = (in_h - 1) * l.stride - 2 * l.padding + l.kernel + l.output_padding;
    g.out_w = (in_w - 1) * l.stride - 2 * l.padding + l.kernel + l.output_padding;
  } else {
    g.out_h = (in_h + 2 * l.padding - l.kernel) / l.stride + 1;
    g.out_w = (in_w + 2 * l.padding - l.kernel) / l.stride + 1;
  }
  return g;
}

bool sized_map(const Tensor& t, int h, int w) {
  return t.shape.size() == 2 && t.shape[0] == h && t.shape[1] == w && t.data.size() == size_t(h) * size_t(w);
}

}  // namespace

Int8Executor::Int8Executor(QuantizedModel model, const k8::Int8Kernels& kernels, ExecutorOptions options)
    : model_(std::move(model)), kernels_(kernels), options_(options) {
  validate_quantized_model(model_);
  if (options_.threads < 1 || options_.threads > 256) throw Error("int8 executor: threads must be in [1, 256]");
  if (!kernels_.conv.run || !kernels_.conv_transpose.run || !kernels_.heads.run || !kernels_.quantize_input)
    throw Error("int8 executor: incomplete kernel table");
  pool_ = std::make_unique<kernels::ThreadPool>(options_.threads);
  tensor_names_ = int8_tensor_names(model_.arch);
  for (double s : model_.tensors.at("input").scale) input_inv_scale_.push_back(float(1.0 / s));
  plan(options_.height, options_.width);
}

Int8Executor::~Int8Executor() = default;

std::string Int8Executor::description() const {
  return std::string("int8 ") + kernels::isa_name(kernels_.isa) + " x" + std::to_string(options_.threads) + " (" +
         kernels_.conv.name + ", " + kernels_.conv_transpose.name + ", " + kernels_.heads.name + ")";
}

void Int8Executor::plan(int height, int width) {
  if (height < 8 || width < 8 || height % 4 || width % 4 || height > 4096 || width > 4096)
    throw Error("int8 executor: frame size " + std::to_string(height) + "x" + std::to_string(width) +
                " (must be multiples of 4, 8..4096)");
  const size_t nt = tensor_names_.size();
  auto index_of = [&](const std::string& name) {
    for (size_t i = 0; i < nt; ++i)
      if (tensor_names_[i] == name) return int(i);
    return -1;
  };

  // Shapes, consumers' halos and lifetimes. Step 0 quantizes the input; step i + 1 runs layer i.
  std::vector<int> th(nt, 0), tw(nt, 0), tc(nt, 0), halo(nt, 0), first(nt, 0), last(nt, 0);
  th[0] = height, tw[0] = width, tc[0] = model_.arch.input_channels;
  steps_.clear();
  for (size_t li = 0; li < model_.layers.size(); ++li) {
    const QuantizedLayer& l = model_.layers[li];
    Step s;
    s.kind = l.kind;
    s.name = l.name;
    s.in = index_of(l.input);
    s.out = l.output.empty() ? -1 : index_of(l.output);
    s.residual = l.residual.empty() ? -1 : index_of(l.residual);
    s.g = geometry(l, th[size_t(s.in)], tw[size_t(s.in)]);
    const bool transposed = l.kind == QLayerKind::conv_transpose;
    if (const char* problem = k8::check_geometry(s.g, transposed); *problem)
      throw Error("int8 executor: layer " + l.name + ": " + problem);
    halo[size_t(s.in)] = std::max(halo[size_t(s.in)], k8::input_halo(s.g, transposed));
    const int step = int(li) + 1;
    last[size_t(s.in)] = std::max(last[size_t(s.in)], step);
    if (s.residual >= 0) last[size_t(s.residual)] = std::max(last[size_t(s.residual)], step);
    if (s.out >= 0) {
      th[size_t(s.out)] = s.g.out_h, tw[size_t(s.out)] = s.g.out_w, tc[size_t(s.out)] = s.g.out_c;
      first[size_t(s.out)] = step;
    }
    s.rows = s.g.out_h;
    steps_.push_back(std::move(s));
  }
  if (steps_.back().g.out_h != height || steps_.back().g.out_w != width)
    throw Error("int8 executor: the graph does not map the input size onto itself");

  // One arena for all activations.
  std::vector<ArenaRequest> requests(nt);
  std::vector<int64_t> row_stride(nt);
  for (size_t t = 0; t < nt; ++t) {
    const int ps = k8::channel_stride(tc[t]);
    row_stride[t] = int64_t(tw[t] + 2 * halo[t]) * ps;
    const size_t bytes = align64(2 * k8::kActivationGuardBytes + size_t(row_stride[t]) * size_t(th[t] + 2 * halo[t]));
    requests[t] = {bytes, options_.keep_intermediates ? 0 : first[t],
                   options_.keep_intermediates ? int(model_.layers.size()) : std::max(last[t], first[t])};
  }
  const ArenaPlan arena = plan_arena(requests);
  arena_ = std::make_unique<Buffer>(arena.total_bytes);
  arena_bytes_ = arena.total_bytes;
  views_.assign(nt, {});
  tensor_offsets_.assign(nt, 0);
  tensor_bytes_.assign(nt, 0);
  for (size_t t = 0; t < nt; ++t) {
    k8::ActivationView& v = views_[t];
    v.h = th[t], v.w = tw[t], v.c = tc[t];
    v.pixel_stride = k8::channel_stride(tc[t]);
    v.row_stride = row_stride[t];
    v.halo = halo[t];
    v.zero_point = model_.tensors.at(tensor_names_[t]).zero_point;
    tensor_offsets_[t] = int64_t(arena.offsets[t]);
    tensor_bytes_[t] = int64_t(requests[t].bytes);
    v.data = arena_->data + arena.offsets[t] + k8::kActivationGuardBytes + int64_t(halo[t]) * row_stride[t] +
             int64_t(halo[t]) * v.pixel_stride;
  }

  // Pack every layer for this ISA; output stages.
  packed_.clear();
  scratch_per_thread_ = 0;
  for (size_t li = 0; li < steps_.size(); ++li) {
    Step& s = steps_[li];
    const QuantizedLayer& l = model_.layers[li];
    k8::ConvParams p;
    p.weights = l.weights.data();
    p.bias = l.bias.data();
    p.multiplier = l.multiplier.empty() ? nullptr : l.multiplier.data();
    p.shift = l.shift.empty() ? nullptr : l.shift.data();
    p.output_scale = l.output_scale.empty() ? nullptr : l.output_scale.data();
    p.input_zero_point = views_[size_t(s.in)].zero_point;
    size_t scratch = 0;
    if (s.kind == QLayerKind::heads) {
      packed_.push_back(std::make_unique<Buffer>(kernels_.heads.packed_size(s.g)));
      kernels_.heads.pack(s.g, p, packed_.back()->data);
      scratch = kernels_.heads.scratch_size(s.g);
      s.heads = kernels_.heads.run;
    } else {
      const k8::ConvOp& op = s.kind == QLayerKind::conv ? kernels_.conv : kernels_.conv_transpose;
      packed_.push_back(std::make_unique<Buffer>(op.packed_size(s.g)));
      op.pack(s.g, p, packed_.back()->data);
      scratch = op.scratch_size(s.g);
      s.run = op.run;
      const int32_t zp = views_[size_t(s.out)].zero_point;
      s.stage.zero_point = zp;
      s.stage.clamp_min = l.relu ? zp : 0;
      s.stage.clamp_max = 255;
      if (s.residual >= 0) {
        s.stage.residual = &views_[size_t(s.residual)];
        s.stage.residual_multiplier = l.residual_multiplier;
        s.stage.residual_shift = l.residual_shift;
      }
    }
    s.packed = packed_.back()->data;
    scratch_per_thread_ = std::max(scratch_per_thread_, align64(scratch));
  }
  scratch_ = std::make_unique<Buffer>(scratch_per_thread_ * size_t(options_.threads));
  planned_h_ = height, planned_w_ = width;
}

namespace {

// A tensor whose pixels have padding channels (the input with 1 or 3 channels) needs the zero point in its
// interior too, before a kernel writes the real channels; any other tensor only in its halo.
bool needs_full_fill(const k8::ActivationView& v) { return v.pixel_stride != v.c; }

// The zero point into the halo beside rows [r0, r1), and into the halo rows above (r0 = 0) and below
// (r1 = h). Disjoint from the interior a kernel writes, so the task that computes the rows fills their halo.
void fill_halo_rows(const k8::ActivationView& v, int r0, int r1) {
  if (v.halo == 0) return;
  const uint8_t zp = uint8_t(v.zero_point);
  const size_t full_row = size_t(v.w + 2 * v.halo) * size_t(v.pixel_stride);
  const size_t side = size_t(v.halo) * size_t(v.pixel_stride);
  if (r0 == 0)
    for (int y = -v.halo; y < 0; ++y) std::memset(v.pixel(y, -v.halo), zp, full_row);
  if (r1 == v.h)
    for (int y = v.h; y < v.h + v.halo; ++y) std::memset(v.pixel(y, -v.halo), zp, full_row);
  for (int y = r0; y < r1; ++y) {
    std::memset(v.pixel(y, -v.halo), zp, side);
    std::memset(v.pixel(y, v.w), zp, side);
  }
}

// Whether every value of rows [r0, r1) of every plane is finite. Branch-free (an OR of "exponent all ones"),
// so the compiler vectorises it.
bool rows_finite(const float* data, int64_t plane, int planes, int64_t width, int r0, int r1) {
  uint32_t non_finite = 0;
  for (int c = 0; c < planes; ++c) {
    const float* p = data + c * plane + r0 * width;
    const int64_t n = int64_t(r1 - r0) * width;
    for (int64_t i = 0; i < n; ++i) {
      uint32_t bits;
      std::memcpy(&bits, p + i, 4);
      non_finite |= uint32_t((bits & 0x7f800000u) == 0x7f800000u);
    }
  }
  return non_finite == 0;
}

}  // namespace

void Int8Executor::fill_border(int tensor) {
  const k8::ActivationView& v = views_[size_t(tensor)];
  if (needs_full_fill(v)) {
    const int64_t rows = v.h + 2 * v.halo;
    std::memset(v.pixel(-v.halo, -v.halo), uint8_t(v.zero_point), size_t(rows * v.row_stride));
    return;
  }
  fill_halo_rows(v, 0, v.h);
}

void Int8Executor::parallel_rows(int rows, const Step& step, NetworkOutputs* out) {
  const int threads = options_.threads;
  const int tasks = threads == 1 ? 1 : std::min(rows, threads * 4);
  k8::FloatPlanes planes;
  if (out) {
    Tensor* maps[4] = {&out->pos, &out->cos, &out->sin, &out->width};
    for (int o = 0; o < step.g.out_c && o < 4; ++o) planes.planes[o] = maps[o]->ptr();
    planes.row_stride = step.g.out_w;
  }
  const k8::ActivationView& in = views_[size_t(step.in)];
  const k8::ActivationView* out_view = step.heads ? nullptr : &views_[size_t(step.out)];
  // Filled before the layer when the interior needs it too, else by each task beside its rows.
  const bool halo_in_tasks = out_view && !needs_full_fill(*out_view);
  if (out_view && !halo_in_tasks) fill_border(step.out);
  uint8_t* scratch_base = scratch_->data;
  const size_t per_thread = scratch_per_thread_;
  auto body = [&](int task, int worker) {
    const int r0 = int(int64_t(rows) * task / tasks), r1 = int(int64_t(rows) * (task + 1) / tasks);
    void* scratch = scratch_base + per_thread * size_t(worker);
    if (step.heads) {
      step.heads(step.g, step.packed, in, planes, r0, r1, scratch);
      return;
    }
    step.run(step.g, step.packed, in, step.stage, *out_view, r0, r1, scratch);
    if (halo_in_tasks) fill_halo_rows(*out_view, r0, r1);
  };
  pool_->parallel_for(tasks, body);
}

void Int8Executor::run(const Tensor& input, NetworkOutputs& out) {
  // Shape checks without building strings unless something is wrong (no allocation per frame).
  const size_t rank = input.shape.size();
  const bool batched = rank == 4 && input.shape[0] == 1;
  if (!(rank == 3 || batched))
    throw Error("int8 network input: shape " + shape_to_string(input.shape) + " is not [n, H, W]");
  const int64_t n = input.shape[rank - 3], h = input.shape[rank - 2], w = input.shape[rank - 1];
  if (n != model_.arch.input_channels)
    throw Error("int8 network input: " + std::to_string(n) + " channels, the model takes " +
                std::to_string(model_.arch.input_channels));
  if (h < 8 || w < 8 || h % 4 || w % 4 || h > 4096 || w > 4096)
    throw Error("int8 network input: size " + std::to_string(h) + "x" + std::to_string(w) +
                " (must be multiples of 4, 8..4096)");
  if (input.data.size() != size_t(n * h * w)) throw Error("int8 network input: data size does not match shape");
  if (h != planned_h_ || w != planned_w_) plan(int(h), int(w));  // re-plan only when the size changes

  // Input → uint8, each task checking its rows first (a NaN or infinity is refused, never quantized).
  fill_border(0);
  {
    const k8::ActivationView& v = views_[0];
    const float* src = input.ptr();
    const float* inv = input_inv_scale_.data();
    const int threads = options_.threads;
    const int tasks = threads == 1 ? 1 : std::min(v.h, threads * 4);
    const k8::QuantizeInputFn quantize = kernels_.quantize_input;
    std::atomic<bool> finite{true};
    auto body = [&](int task, int) {
      const int r0 = int(int64_t(v.h) * task / tasks), r1 = int(int64_t(v.h) * (task + 1) / tasks);
      if (!rows_finite(src, int64_t(h) * w, int(n), w, r0, r1)) {
        finite.store(false, std::memory_order_relaxed);
        return;
      }
      quantize(src, inv, v, r0, r1);
    };
    pool_->parallel_for(tasks, body);
    if (!finite.load(std::memory_order_relaxed)) throw Error("int8 network input: contains NaN or infinity");
  }

  Tensor* maps[4] = {&out.pos, &out.cos, &out.sin, &out.width};
  for (Tensor* m : maps)
    if (!sized_map(*m, int(h), int(w))) *m = Tensor({h, w});
  for (const Step& s : steps_) {
    parallel_rows(s.rows, s, s.kind == QLayerKind::heads ? &out : nullptr);
  }
}

std::vector<uint8_t> Int8Executor::activation_bytes(const std::string& tensor) const {
  for (size_t t = 0; t < tensor_names_.size(); ++t) {
    if (tensor_names_[t] != tensor) continue;
    const k8::ActivationView& v = views_[t];
    std::vector<uint8_t> bytes;
    bytes.reserve(size_t(v.h) * v.w * v.pixel_stride);
    for (int y = 0; y < v.h; ++y)
      bytes.insert(bytes.end(), v.pixel(y, 0), v.pixel(y, 0) + size_t(v.w) * v.pixel_stride);
    return bytes;
  }
  throw Error("int8 executor: no tensor '" + tensor + "'");
}

Tensor Int8Executor::activation(const std::string& tensor) const {
  for (size_t t = 0; t < tensor_names_.size(); ++t) {
    if (tensor_names_[t] != tensor) continue;
    const k8::ActivationView& v = views_[t];
    Tensor out({v.c, v.h, v.w});
    for (int c = 0; c < v.c; ++c) {
      const double scale = model_.tensors.at(tensor).scale[size_t(c)];
      for (int y = 0; y < v.h; ++y)
        for (int x = 0; x < v.w; ++x)
          out.data[(size_t(c) * v.h + y) * v.w + x] = float(scale * (int(v.pixel(y, x)[c]) - v.zero_point));
    }
    return out;
  }
  throw Error("int8 executor: no tensor '" + tensor + "'");
}

}  // namespace grconv::quant
