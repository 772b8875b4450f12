#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce the reference's rounding: no fused multiply-add
#endif

#include "model/runtime/preprocess/reference_ops.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "model/base/error.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"

namespace grconv {

float numpy_pairwise_sum_f32(const float* a, size_t n) {
  if (n < 8) {
    float res = 0.0f;
    for (size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    float r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    float res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return numpy_pairwise_sum_f32(a, n2) + numpy_pairwise_sum_f32(a + n2, n - n2);
}

float numpy_mean_f32(const cv::Mat& img, bool contiguous) {
  if (img.depth() != CV_32F) throw Error("numpy_mean_f32: float32 image expected");
  const size_t row_len = size_t(img.cols) * size_t(img.channels());
  const size_t n = row_len * size_t(img.rows);
  if (n == 0) throw Error("numpy_mean_f32: empty image");
  float sum = 0.0f;
  if (contiguous && img.isContinuous()) {
    // numpy's reduction hands its inner loop at most one buffer (8192 elements) at a time.
    constexpr size_t kNumpyBufferSize = 8192;
    const float* p = img.ptr<float>(0);
    for (size_t i = 0; i < n; i += kNumpyBufferSize)
      sum += numpy_pairwise_sum_f32(p + i, std::min(kNumpyBufferSize, n - i));
  } else {
    for (int y = 0; y < img.rows; ++y) sum += numpy_pairwise_sum_f32(img.ptr<float>(y), row_len);
  }
  return float(double(sum) / double(n));
}

void inpaint_depth_into(const cv::Mat& depth, cv::Mat& out, cv::Mat& padded, cv::Mat& mask, cv::Mat& result,
                        DepthInpainter& inpainter) {
  if (depth.type() != CV_32FC1 || depth.empty()) throw Error("inpaint_depth: CV_32FC1 depth expected");
  cv::copyMakeBorder(depth, padded, 1, 1, 1, 1, cv::BORDER_REFLECT_101);
  mask.create(padded.size(), CV_8UC1);
  // Branch-free (3× faster than the branching loop): max |d| as the maximum of the sign-cleared bit patterns,
  // which order non-negative floats (NaN is 0 by then) exactly as the floats do.
  uint32_t max_abs_bits = 0;
  uint8_t any_missing = 0;
  for (int y = 0; y < padded.rows; ++y) {
    float* p = padded.ptr<float>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < padded.cols; ++x) {
      const float v = std::isfinite(p[x]) ? p[x] : 0.0f;  // NaN and ±Inf (REP 117) count as missing, like 0
      p[x] = v;
      const uint8_t missing = v == 0.0f ? 1 : 0;
      m[x] = missing;
      any_missing |= missing;
      uint32_t bits;
      std::memcpy(&bits, &v, 4);
      bits &= 0x7fffffffu;
      max_abs_bits = std::max(max_abs_bits, bits);
    }
  }
  float scale;
  std::memcpy(&scale, &max_abs_bits, 4);
  if (!any_missing) {
    depth.copyTo(out);
    return;
  }
  if (!(scale > 0.0f) || !std::isfinite(scale))
    throw Error("inpaint_depth: the depth image has no valid pixel to inpaint from");
  for (int y = 0; y < padded.rows; ++y) {
    float* p = padded.ptr<float>(y);
    for (int x = 0; x < padded.cols; ++x) p[x] = p[x] / scale;
  }
  inpainter.inpaint(padded, mask, result, 1.0);  // the same bits as cv::inpaint(…, 1.0, INPAINT_NS)
  out.create(depth.size(), CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* r = result.ptr<float>(y + 1) + 1;
    float* o = out.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) o[x] = r[x] * scale;
  }
}

int mirror_index(int i, int n) {
  if (n <= 1) return 0;
  const int period = 2 * n - 2;
  if (i < 0) i = -i;
  i %= period;
  if (i >= n) i = period - i;
  return i;
}

namespace {

// scipy map_coordinate for mode 'mirror'.
double map_mirror(double in, int64_t len) {
  if (in < 0) {
    if (len <= 1) return 0;
    const int64_t sz2 = 2 * len - 2;
    in = double(sz2 * int64_t(-in / double(sz2))) + in;
    in = in <= double(1 - len) ? in + double(sz2) : -in;
  } else if (in > double(len - 1)) {
    if (len <= 1) return 0;
    const int64_t sz2 = 2 * len - 2;
    in -= double(sz2 * int64_t(in / double(sz2)));
    if (in >= double(len)) in = double(sz2) - in;
  }
  return in;
}

// scipy.ndimage.gaussian_filter1d along one spatial axis of an interleaved [h, w, ch] buffer, mode 'mirror'.
// T = storage type (float for float32 images, double for float64): each output accumulates in double.
template <typename T>
void gaussian_axis_mirror(const T* in, T* out, int h, int w, int ch, int axis, const std::vector<double>& kernel,
                          std::vector<double>& line) {
  const int r = int(kernel.size() / 2);
  const double* wk = kernel.data() + r;
  const int row_len = w * ch;
  if (axis == 0) {
    line.resize(size_t(row_len));
    for (int y = 0; y < h; ++y) {
      const T* c = in + size_t(y) * size_t(row_len);
      for (int i = 0; i < row_len; ++i) line[size_t(i)] = double(c[i]) * wk[0];
      for (int k = r; k >= 1; --k) {
        const T* up = in + size_t(mirror_index(y - k, h)) * size_t(row_len);
        const T* dn = in + size_t(mirror_index(y + k, h)) * size_t(row_len);
        const double wv = wk[k];
        for (int i = 0; i < row_len; ++i) line[size_t(i)] += (double(up[i]) + double(dn[i])) * wv;
      }
      T* o = out + size_t(y) * size_t(row_len);
      for (int i = 0; i < row_len; ++i) o[i] = T(line[size_t(i)]);
    }
    return;
  }
  // axis 1: for each row and channel, a mirrored padded line.
  line.resize(size_t(w + 2 * r) + size_t(w));
  double* padded = line.data();
  double* acc = line.data() + w + 2 * r;
  for (int y = 0; y < h; ++y) {
    const T* src = in + size_t(y) * size_t(row_len);
    T* o = out + size_t(y) * size_t(row_len);
    for (int c = 0; c < ch; ++c) {
      for (int i = -r; i < w + r; ++i) padded[i + r] = double(src[size_t(mirror_index(i, w)) * size_t(ch) + size_t(c)]);
      const double* p = padded + r;
      for (int x = 0; x < w; ++x) acc[x] = p[x] * wk[0];
      for (int k = r; k >= 1; --k) {
        const double wv = wk[k];
        for (int x = 0; x < w; ++x) acc[x] += (p[x - k] + p[x + k]) * wv;
      }
      for (int x = 0; x < w; ++x) o[size_t(x) * size_t(ch) + size_t(c)] = T(acc[x]);
    }
  }
}

struct AxisSample {
  int i0, i1;
  double w0, w1;
};

// scipy zoom_shift coordinates (grid_mode) and order-1 spline weights for one axis.
void zoom_axis(int in_len, int out_len, std::vector<AxisSample>& samples) {
  samples.resize(size_t(out_len));
  const double zoom = double(in_len) / double(out_len);
  for (int k = 0; k < out_len; ++k) {
    double cc = double(k);
    cc += 0.5;
    cc *= zoom;
    cc -= 0.5;
    cc = map_mirror(cc, in_len);
    const double fl = std::floor(cc);
    const int start = int(fl);
    const double x = cc - fl;
    AxisSample s;
    s.w0 = 1.0 - x;
    s.w1 = 1.0 - s.w0;
    s.i0 = mirror_index(start, in_len);
    s.i1 = mirror_index(start + 1, in_len);
    samples[size_t(k)] = s;
  }
}

// Anti-alias blur (in place in `buf`, `tmp` same size), then bilinear sampling into `result` (double, clipped to
// [vmin, vmax] after rounding to T as zoom's output would be).
template <typename T>
void resize_impl(std::vector<T>& buf, std::vector<T>& tmp, int h, int w, int ch, int oh, int ow, double vmin,
                 double vmax, std::vector<double>& line, std::vector<double>& result) {
  if (oh < h || ow < w) {
    const double sig_r = std::max(0.0, (double(h) / double(oh) - 1) / 2);
    const double sig_c = std::max(0.0, (double(w) / double(ow) - 1) / 2);
    tmp.resize(buf.size());
    if (sig_r > 1e-15) {
      gaussian_axis_mirror(buf.data(), tmp.data(), h, w, ch, 0, gaussian_kernel(sig_r), line);
      buf.swap(tmp);
    }
    if (sig_c > 1e-15) {
      gaussian_axis_mirror(buf.data(), tmp.data(), h, w, ch, 1, gaussian_kernel(sig_c), line);
      buf.swap(tmp);
    }
  }
  std::vector<AxisSample> rows, cols;
  zoom_axis(h, oh, rows);
  zoom_axis(w, ow, cols);
  result.resize(size_t(oh) * size_t(ow) * size_t(ch));
  const T* src = buf.data();
  for (int y = 0; y < oh; ++y) {
    const AxisSample& ry = rows[size_t(y)];
    const T* r0 = src + size_t(ry.i0) * size_t(w) * size_t(ch);
    const T* r1 = src + size_t(ry.i1) * size_t(w) * size_t(ch);
    for (int x = 0; x < ow; ++x) {
      const AxisSample& cx = cols[size_t(x)];
      for (int c = 0; c < ch; ++c) {
        const size_t o0 = size_t(cx.i0) * size_t(ch) + size_t(c), o1 = size_t(cx.i1) * size_t(ch) + size_t(c);
        // zoom_shift: t = Σ over the 2×2 footprint (row-major) of value·w_row·w_col, accumulated from 0.
        double t = 0.0;
        t += double(r0[o0]) * ry.w0 * cx.w0;
        t += double(r0[o1]) * ry.w0 * cx.w1;
        t += double(r1[o0]) * ry.w1 * cx.w0;
        t += double(r1[o1]) * ry.w1 * cx.w1;
        t = double(T(t));  // zoom's output has the filtered image's dtype
        result[(size_t(y) * size_t(ow) + size_t(x)) * size_t(ch) + size_t(c)] = std::clamp(t, vmin, vmax);
      }
    }
  }
}

}  // namespace

void reference_resize_into(const cv::Mat& in, int out_h, int out_w, cv::Mat& out, ResizeScratch& s) {
  if (in.empty() || out_h < 1 || out_w < 1) throw Error("reference_resize: empty image or size");
  const int h = in.rows, w = in.cols;
  if (in.type() == CV_32FC1) {
    s.f_src.resize(size_t(h) * size_t(w));
    float vmin = std::numeric_limits<float>::infinity(), vmax = -vmin;
    for (int y = 0; y < h; ++y) {
      const float* r = in.ptr<float>(y);
      std::copy(r, r + w, s.f_src.data() + size_t(y) * size_t(w));
      for (int x = 0; x < w; ++x) vmin = std::min(vmin, r[x]), vmax = std::max(vmax, r[x]);
    }
    resize_impl<float>(s.f_src, s.f_tmp, h, w, 1, out_h, out_w, vmin, vmax, s.line, s.result);
    out.create(out_h, out_w, CV_32FC1);
    for (int y = 0; y < out_h; ++y) {
      float* o = out.ptr<float>(y);
      for (int x = 0; x < out_w; ++x) o[x] = float(s.result[size_t(y) * size_t(out_w) + size_t(x)]);
    }
    return;
  }
  if (in.type() == CV_8UC3) {
    s.d_src.resize(size_t(h) * size_t(w) * 3);
    double vmin = 255, vmax = 0;
    for (int y = 0; y < h; ++y) {
      const uint8_t* r = in.ptr<uint8_t>(y);
      double* d = s.d_src.data() + size_t(y) * size_t(3 * w);
      for (int i = 0; i < 3 * w; ++i) {
        d[i] = double(r[i]);
        vmin = std::min(vmin, d[i]), vmax = std::max(vmax, d[i]);
      }
    }
    resize_impl<double>(s.d_src, s.d_tmp, h, w, 3, out_h, out_w, vmin, vmax, s.line, s.result);
    out.create(out_h, out_w, CV_8UC3);
    for (int y = 0; y < out_h; ++y) {
      uint8_t* o = out.ptr<uint8_t>(y);
      for (int i = 0; i < 3 * out_w; ++i) o[i] = uint8_t(s.result[size_t(y) * size_t(3 * out_w) + size_t(i)]);
    }
    return;
  }
  throw Error("reference_resize: CV_32FC1 or CV_8UC3 expected");
}

}  // namespace grconv
