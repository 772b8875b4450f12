// Bit-for-bit reproduction of the reference post-processing needs every a*b+c rounded twice: no FMA contraction.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")
#elif defined(__clang__)
#pragma clang fp contract(off)
#endif

#include "model/runtime/decode/grasp_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "kernels/threading/thread_pool.hpp"
#include "model/base/error.hpp"

namespace grconv {

DecodeMode parse_decode_mode(const std::string& text) {
  if (text == "parity") return DecodeMode::parity;
  if (text == "corrected") return DecodeMode::corrected;
  throw Error("decode mode '" + text + "': expected parity or corrected");
}

const char* to_string(DecodeMode mode) { return mode == DecodeMode::parity ? "parity" : "corrected"; }

namespace {

// numpy's pairwise summation for float64 (n ≤ 128 is all a Gaussian kernel needs; larger n recurses).
double numpy_pairwise_sum(const double* a, size_t n) {
  if (n < 8) {
    double res = 0.0;
    for (size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return numpy_pairwise_sum(a, n2) + numpy_pairwise_sum(a + n2, n - n2);
}

int kernel_radius(const std::vector<double>& kernel) { return int(kernel.size() / 2); }

// One symmetric correlate1d output as scipy computes it: x0·w0, then (x[−k] + x[k])·w[k] for k = r … 1.
// `kernel` holds the full taps; w[k] = kernel[r + k].

}  // namespace

std::vector<double> gaussian_kernel(double sigma, double truncate) {
  if (!(sigma > 0) || !(truncate > 0)) throw Error("gaussian_kernel: sigma and truncate must be positive");
  const int radius = int(truncate * sigma + 0.5);
  const double sigma2 = sigma * sigma;
  const double factor = -0.5 / sigma2;
  std::vector<double> phi(size_t(2 * radius + 1));
  for (int x = -radius; x <= radius; ++x) phi[size_t(x + radius)] = std::exp(factor * double(x * x));
  const double sum = numpy_pairwise_sum(phi.data(), phi.size());
  for (double& v : phi) v = v / sum;
  return phi;
}

void gaussian_blur_nearest(const float* in, float* out, int h, int w, const std::vector<double>& kernel, float* scratch,
                           double* line) {
  gaussian_blur_rows_pass(in, scratch, h, w, kernel, 0, h, line);
  gaussian_blur_columns_pass(scratch, out, w, kernel, 0, h, line);
}

void gaussian_blur_rows_pass(const float* in, float* scratch, int h, int w, const std::vector<double>& kernel, int y0,
                             int y1, double* line) {
  const int r = kernel_radius(kernel);
  const double* wk = kernel.data() + r;  // wk[k], k ∈ [−r, r]
  // Along axis 0 (down each column), vectorised across columns: line holds one output row in double.
  for (int y = y0; y < y1; ++y) {
    double* acc = line;
    const float* center = in + size_t(y) * size_t(w);
    for (int x = 0; x < w; ++x) acc[x] = double(center[x]) * wk[0];
    for (int k = r; k >= 1; --k) {
      const float* up = in + size_t(std::max(y - k, 0)) * size_t(w);
      const float* down = in + size_t(std::min(y + k, h - 1)) * size_t(w);
      const double wv = wk[k];
      for (int x = 0; x < w; ++x) acc[x] += (double(up[x]) + double(down[x])) * wv;
    }
    float* dst = scratch + size_t(y) * size_t(w);
    for (int x = 0; x < w; ++x) dst[x] = float(acc[x]);
  }
}

void gaussian_blur_columns_pass(const float* scratch, float* out, int w, const std::vector<double>& kernel, int y0,
                                int y1, double* line) {
  const int r = kernel_radius(kernel);
  const double* wk = kernel.data() + r;
  // Along axis 1: a replicated-border padded line in double, then the same symmetric sum.
  double* padded = line;           // w + 2r values
  double* acc = line + w + 2 * r;  // w values
  for (int y = y0; y < y1; ++y) {
    const float* src = scratch + size_t(y) * size_t(w);
    for (int i = 0; i < r; ++i) padded[i] = double(src[0]);
    for (int x = 0; x < w; ++x) padded[r + x] = double(src[x]);
    for (int i = 0; i < r; ++i) padded[r + w + i] = double(src[w - 1]);
    const double* c = padded + r;
    for (int x = 0; x < w; ++x) acc[x] = c[x] * wk[0];
    for (int k = r; k >= 1; --k) {
      const double wv = wk[k];
      for (int x = 0; x < w; ++x) acc[x] += (c[x - k] + c[x + k]) * wv;
    }
    float* dst = out + size_t(y) * size_t(w);
    for (int x = 0; x < w; ++x) dst[x] = float(acc[x]);
  }
}

size_t find_peaks_scratch_size(int h, int w, int min_distance) { return 2 * size_t(h + 2 * min_distance) * size_t(w); }

void find_peaks(const float* q, int h, int w, int min_distance, float threshold, int max_peaks, float* scratch,
                std::vector<int32_t>& candidates, std::vector<int32_t>& peaks_out) {
  peaks_out.clear();
  candidates.clear();
  const size_t n = size_t(h) * size_t(w);
  if (n == 0 || max_peaks <= 0) return;
  // peak_local_max: a constant image (every pixel equal to its window maximum) has no peaks.
  bool constant = true;
  for (size_t i = 1; i < n && constant; ++i) constant = q[i] == q[0];
  if (constant) return;
  const int d = min_distance;
  const int y0 = d, y1 = h - d, x0 = d, x1 = w - d;  // the excluded border
  if (y0 >= y1 || x0 >= x1) return;
  // 41×41 maximum filter with zero outside the image, separable. Columns first, by van Herk/Gil-Werman over the
  // zero-padded column (blocks of 2d+1 rows: prefix maxima G, suffix maxima H, window max = max(H[y], G[y+2d]),
  // three max operations per pixel, vectorised across the row); rows second, only at candidate pixels.
  const int k = 2 * d + 1, padded_h = h + 2 * d;
  float* g = scratch;                                  // [p, w] prefix maxima
  float* hm = scratch + size_t(padded_h) * size_t(w);  // [padded_h, w] suffix maxima
  auto padded_row = [&](int t) -> const float* {
    const int y = t - d;
    return (y >= 0 && y < h) ? q + size_t(y) * size_t(w) : nullptr;
  };
  for (int t = 0; t < padded_h; ++t) {
    const float* v = padded_row(t);
    float* gr = g + size_t(t) * size_t(w);
    if (t % k == 0) {
      for (int x = 0; x < w; ++x) gr[x] = v ? v[x] : 0.0f;
    } else {
      const float* prev = gr - w;
      for (int x = 0; x < w; ++x) gr[x] = std::max(prev[x], v ? v[x] : 0.0f);
    }
  }
  for (int t = padded_h - 1; t >= 0; --t) {
    const float* v = padded_row(t);
    float* hr = hm + size_t(t) * size_t(w);
    if (t % k == k - 1 || t == padded_h - 1) {
      for (int x = 0; x < w; ++x) hr[x] = v ? v[x] : 0.0f;
    } else {
      const float* next = hr + w;
      for (int x = 0; x < w; ++x) hr[x] = std::max(next[x], v ? v[x] : 0.0f);
    }
  }
  // Column maxima of output row y: max(H[y], G[y + 2d]) (padded indices), stored over H's row y.
  for (int y = y0; y < y1; ++y) {
    float* hr = hm + size_t(y) * size_t(w);
    const float* gr = g + size_t(y + 2 * d) * size_t(w);
    for (int x = 0; x < w; ++x) hr[x] = std::max(hr[x], gr[x]);
  }
  for (int y = y0; y < y1; ++y) {
    const float* row = q + size_t(y) * size_t(w);
    const float* m = hm + size_t(y) * size_t(w);
    for (int x = x0; x < x1; ++x) {
      const float v = row[x];
      if (!(v > threshold)) continue;
      const int xa = x - d, xb = x + d;
      bool is_max = !((xa < 0 || xb >= w) && v < 0.0f);  // zero padding (never decides for v > threshold ≥ 0)
      for (int xx = std::max(xa, 0); is_max && xx <= std::min(xb, w - 1); ++xx) is_max = !(m[xx] > v);
      if (is_max) candidates.push_back(int32_t(size_t(y) * size_t(w) + size_t(x)));
    }
  }
  // Best first; equal values keep raster order (what a stable sort of −intensity gives), without stable_sort's
  // temporary buffer.
  std::sort(candidates.begin(), candidates.end(),
            [q](int32_t a, int32_t b) { return q[a] > q[b] || (q[a] == q[b] && a < b); });
  // Greedy spacing: a candidate closer than min_distance (Chebyshev) to an accepted peak is dropped.
  for (int32_t c : candidates) {
    const int cy = c / w, cx = c % w;
    bool keep = true;
    for (int32_t p : peaks_out) {
      const int py = p / w, px = p % w;
      if (std::max(std::abs(py - cy), std::abs(px - cx)) < min_distance) {
        keep = false;
        break;
      }
    }
    if (!keep) continue;
    peaks_out.push_back(c);
    if (int(peaks_out.size()) >= max_peaks) break;
  }
}

GraspDecoder::GraspDecoder(DecodeOptions options, int height, int width) : options_(options), h_(height), w_(width) {
  if (h_ < 1 || w_ < 1 || h_ > 8192 || w_ > 8192) throw Error("GraspDecoder: bad map size");
  if (options_.max_grasps < 1) throw Error("GraspDecoder: max_grasps must be at least 1");
  if (options_.min_distance < 1) throw Error("GraspDecoder: min_distance must be at least 1");
  width_scale_ = options_.width_scale > 0              ? options_.width_scale
                 : options_.mode == DecodeMode::parity ? 150.0f
                                                       : float(std::min(h_, w_) / 2);
  q_kernel_ = gaussian_kernel(options_.q_sigma);
  angle_kernel_ = gaussian_kernel(options_.angle_sigma);
  width_kernel_ = gaussian_kernel(options_.width_sigma);
  const size_t n = size_t(h_) * size_t(w_);
  q_ = Tensor({h_, w_});
  angle_ = Tensor({h_, w_});
  width_ = Tensor({h_, w_});
  aux_ = Tensor({h_, w_});
  scratch_.assign(std::max(n, find_peaks_scratch_size(h_, w_, options_.min_distance)), 0.0f);
  const size_t kmax = std::max({q_kernel_.size(), angle_kernel_.size(), width_kernel_.size()});
  line_size_ = size_t(2 * std::max(h_, w_)) + kmax;
  line_.assign(line_size_, 0.0);
  candidates_.reserve(n);
  peaks_.reserve(size_t(options_.max_grasps));
}

namespace {

// One output of the separable blur (rows pass, then columns) at (row, col), with a replicated border, computed
// exactly as gaussian_blur_nearest computes it; raw(y, x) gives the unblurred map.
template <typename Raw>
float blur_at(const Raw& raw, int h, int w, int row, int col, const std::vector<double>& kernel, double* line) {
  const int r = int(kernel.size() / 2);
  const double* wk = kernel.data() + r;
  for (int j = -r; j <= r; ++j) {
    const int x = std::clamp(col + j, 0, w - 1);
    double acc = double(raw(row, x)) * wk[0];
    for (int k = r; k >= 1; --k)
      acc += (double(raw(std::max(row - k, 0), x)) + double(raw(std::min(row + k, h - 1), x))) * wk[k];
    line[j + r] = double(float(acc));  // the row pass is stored as float32
  }
  const double* c = line + r;
  double acc = c[0] * wk[0];
  for (int k = r; k >= 1; --k) acc += (c[-k] + c[k]) * wk[k];
  return float(acc);
}

}  // namespace

float GraspDecoder::angle_at(const NetworkOutputs& o, int row, int col) const {
  const float* cosp = o.cos.ptr();
  const float* sinp = o.sin.ptr();
  const int w = w_;
  if (options_.mode == DecodeMode::parity) {
    auto raw = [&](int y, int x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      return std::atan2(sinp[i], cosp[i]) / 2.0f;
    };
    return blur_at(raw, h_, w_, row, col, angle_kernel_, line_.data());
  }
  auto rc = [&](int y, int x) { return cosp[size_t(y) * size_t(w) + size_t(x)]; };
  auto rs = [&](int y, int x) { return sinp[size_t(y) * size_t(w) + size_t(x)]; };
  const float bc = blur_at(rc, h_, w_, row, col, angle_kernel_, line_.data());
  const float bs = blur_at(rs, h_, w_, row, col, angle_kernel_, line_.data());
  return std::atan2(bs, bc) / 2.0f;
}

float GraspDecoder::width_at(const NetworkOutputs& o, int row, int col) const {
  const float* wp = o.width.ptr();
  const int w = w_;
  const float scale = width_scale_;
  auto raw = [&](int y, int x) { return wp[size_t(y) * size_t(w) + size_t(x)] * scale; };
  return blur_at(raw, h_, w_, row, col, width_kernel_, line_.data());
}

void GraspDecoder::compute_full_maps() const {
  if (full_maps_valid_ || !last_) return;
  const NetworkOutputs& outputs = *last_;
  const size_t n = size_t(h_) * size_t(w_);
  const float* cosp = outputs.cos.ptr();
  const float* sinp = outputs.sin.ptr();
  float* ang = angle_.ptr();
  if (options_.mode == DecodeMode::parity) {
    // angle = atan2(sin, cos)/2 in float32, blurred as a plain scalar map (across the ±π/2 wrap, as upstream).
    float* raw = aux_.ptr();
    for (size_t i = 0; i < n; ++i) raw[i] = std::atan2(sinp[i], cosp[i]) / 2.0f;
    gaussian_blur_nearest(raw, ang, h_, w_, angle_kernel_, scratch_.data(), line_.data());
  } else {
    // The doubled-angle vector (cos 2θ, sin 2θ) is what the network predicts: smooth its components, then halve
    // the angle, so neighbouring −89° and +89° average to ±90° instead of 0°.
    gaussian_blur_nearest(cosp, aux_.ptr(), h_, w_, angle_kernel_, scratch_.data(), line_.data());
    gaussian_blur_nearest(sinp, ang, h_, w_, angle_kernel_, scratch_.data(), line_.data());
    const float* bc = aux_.ptr();
    for (size_t i = 0; i < n; ++i) ang[i] = std::atan2(ang[i], bc[i]) / 2.0f;
  }
  float* raw = aux_.ptr();
  const float* wp = outputs.width.ptr();
  for (size_t i = 0; i < n; ++i) raw[i] = wp[i] * width_scale_;
  gaussian_blur_nearest(raw, width_.ptr(), h_, w_, width_kernel_, scratch_.data(), line_.data());
  full_maps_valid_ = true;
}

const Tensor& GraspDecoder::angle_map() const {
  compute_full_maps();
  return angle_;
}

const Tensor& GraspDecoder::width_map() const {
  compute_full_maps();
  return width_;
}

void GraspDecoder::blur_quality(const float* pos, kernels::ThreadPool* pool) {
  const int threads = pool ? pool->threads() : 1;
  if (threads < 2) {
    gaussian_blur_nearest(pos, q_.ptr(), h_, w_, q_kernel_, scratch_.data(), line_.data());
    return;
  }
  // Bands of rows per pass; the row pass must finish everywhere before the column pass reads it.
  if (line_.size() < line_size_ * size_t(threads)) line_.resize(line_size_ * size_t(threads));  // first frame only
  const int tasks = std::min(h_, 4 * threads);  // small bands: a worker that wakes late still takes its share
  float* scratch = scratch_.data();
  float* q = q_.ptr();
  auto band = [&](int task, int& y0, int& y1) {
    y0 = int(int64_t(h_) * task / tasks);
    y1 = int(int64_t(h_) * (task + 1) / tasks);
  };
  pool->parallel_for(tasks, [&](int task, int worker) {
    int y0, y1;
    band(task, y0, y1);
    gaussian_blur_rows_pass(pos, scratch, h_, w_, q_kernel_, y0, y1, line_.data() + line_size_ * size_t(worker));
  });
  pool->parallel_for(tasks, [&](int task, int worker) {
    int y0, y1;
    band(task, y0, y1);
    gaussian_blur_columns_pass(scratch, q, w_, q_kernel_, y0, y1, line_.data() + line_size_ * size_t(worker));
  });
}

void GraspDecoder::decode(const NetworkOutputs& outputs, std::vector<Grasp>& out, kernels::ThreadPool* pool) {
  const size_t n = size_t(h_) * size_t(w_);
  const Tensor* maps[4] = {&outputs.pos, &outputs.cos, &outputs.sin, &outputs.width};
  for (const Tensor* m : maps) {
    if (size_t(m->numel()) != n || m->shape.size() < 2 || m->shape[m->shape.size() - 2] != h_ || m->shape.back() != w_)
      throw Error("GraspDecoder: network map of shape " + shape_to_string(m->shape) + ", expected [" +
                  std::to_string(h_) + ", " + std::to_string(w_) + "]");
  }
  last_ = &outputs;
  full_maps_valid_ = false;
  blur_quality(outputs.pos.ptr(), pool);
  find_peaks(q_.ptr(), h_, w_, options_.min_distance, options_.quality_threshold, options_.max_grasps, scratch_.data(),
             candidates_, peaks_);
  out.clear();
  if (out.capacity() < size_t(options_.max_grasps)) out.reserve(size_t(options_.max_grasps));
  for (int32_t p : peaks_) {
    Grasp g;
    g.row = p / w_;
    g.col = p % w_;
    g.angle = angle_at(outputs, g.row, g.col);
    g.length = width_at(outputs, g.row, g.col);
    g.width = g.length / 2.0f;
    g.quality = q_.ptr()[p];
    out.push_back(g);
  }
}

}  // namespace grconv
