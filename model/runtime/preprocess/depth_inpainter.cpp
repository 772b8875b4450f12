#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce OpenCV's rounding: no fused multiply-add
#elif defined(__clang__)
#pragma clang fp contract(off)
#endif

#include "model/runtime/preprocess/depth_inpainter.hpp"

#include <algorithm>
#include <cmath>

#include "model/base/error.hpp"

namespace grconv {

namespace {

constexpr uint8_t kKnown = 0;
constexpr uint8_t kBand = 1;
constexpr uint8_t kUnknown = 2;
constexpr float kFarAway = 1.0e6f;  // arrival time of pixels the front has not reached

// Arrival time at a pixel from two of its neighbours (first-order upwind, as OpenCV's fast marching): double
// arithmetic, rounded to float at the end.
float solve_eikonal(const uint8_t* flags, const float* times, int a, int b) {
  const double ta = times[a], tb = times[b];
  const double m = std::min(ta, tb);
  double sol;
  if (flags[a] != kUnknown) {
    if (flags[b] != kUnknown)
      sol = std::fabs(ta - tb) >= 1.0 ? 1 + m : (ta + tb + std::sqrt(2 - (ta - tb) * (ta - tb))) * 0.5;
    else sol = 1 + ta;
  } else if (flags[b] != kUnknown) {
    sol = 1 + tb;
  } else {
    sol = 1 + m;
  }
  return float(sol);
}

float min_of_4(float a, float b, float c, float d) {
  a = b < a ? b : a;
  c = d < c ? d : c;
  return c < a ? c : a;
}

bool before(float ta, uint32_t oa, float tb, uint32_t ob) { return ta < tb || (ta == tb && oa < ob); }

}  // namespace

void DepthInpainter::reserve(int rows, int cols) {
  if (rows == rows_ && cols == cols_) return;
  const size_t n = size_t(rows + 2) * size_t(cols + 2);
  flags_.assign(n, kKnown);
  times_.assign(n, kFarAway);
  heap_.resize(n);
  rows_ = rows;
  cols_ = cols;
}

void DepthInpainter::push(float t, int32_t index) {
  size_t hole = heap_size_++;
  const uint32_t order = next_order_++;
  while (hole > 0) {
    const size_t parent = (hole - 1) / 2;
    if (!before(t, order, heap_[parent].t, heap_[parent].order)) break;
    heap_[hole] = heap_[parent];
    hole = parent;
  }
  heap_[hole] = {t, order, index};
}

int32_t DepthInpainter::pop() {
  const int32_t top = heap_[0].index;
  const BandEntry last = heap_[--heap_size_];
  size_t hole = 0;
  for (;;) {
    size_t child = 2 * hole + 1;
    if (child >= heap_size_) break;
    if (child + 1 < heap_size_ &&
        before(heap_[child + 1].t, heap_[child + 1].order, heap_[child].t, heap_[child].order))
      ++child;
    if (!before(heap_[child].t, heap_[child].order, last.t, last.order)) break;
    heap_[hole] = heap_[child];
    hole = child;
  }
  if (heap_size_ > 0) heap_[hole] = last;
  return top;
}

void DepthInpainter::inpaint(const cv::Mat& src, const cv::Mat& mask, cv::Mat& dst, double radius) {
  if (src.type() != CV_32FC1 || src.empty()) throw Error("DepthInpainter: CV_32FC1 image expected");
  if (mask.type() != CV_8UC1 || mask.size() != src.size())
    throw Error("DepthInpainter: the mask must be CV_8UC1 of the image's size");
  if (dst.data != nullptr && (dst.data == src.data || dst.data == mask.data))
    throw Error("DepthInpainter: the output may not share memory with the input");
  const int range = std::min(std::max(cvRound(radius), 1), 100);
  const int rows = src.rows, cols = src.cols;
  const int erows = rows + 2, ecols = cols + 2;
  reserve(rows, cols);
  src.copyTo(dst);

  uint8_t* flags = flags_.data();
  float* times = times_.data();
  std::fill(flags_.begin(), flags_.end(), kKnown);
  std::fill(times_.begin(), times_.end(), kFarAway);
  for (int y = 0; y < rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    uint8_t* f = flags + size_t(y + 1) * size_t(ecols) + 1;
    for (int x = 0; x < cols; ++x)
      if (m[x] != 0) f[x] = kUnknown;
  }
  // The narrow band: known pixels off the grid's border next to a hole, entered in raster order at time 0.
  heap_size_ = 0;
  next_order_ = 0;
  for (int i = 1; i < erows - 1; ++i) {
    for (int j = 1; j < ecols - 1; ++j) {
      const int p = i * ecols + j;
      if (flags[p] != kKnown) continue;
      if (flags[p - ecols] == kUnknown || flags[p + ecols] == kUnknown || flags[p - 1] == kUnknown ||
          flags[p + 1] == kUnknown) {
        times[p] = 0.0f;
        push(0.0f, p);
      }
    }
  }

  // Output pixel (row, col) of the extended grid's interior.
  const auto out = [&dst](int row, int col) -> float& { return dst.ptr<float>(row)[col]; };
  const int range2 = range * range;
  while (heap_size_ > 0) {
    const int32_t popped = pop();
    flags[popped] = kKnown;
    const int ii = popped / ecols, jj = popped % ecols;
    for (int q = 0; q < 4; ++q) {
      const int i = q == 0 ? ii - 1 : q == 2 ? ii + 1 : ii;
      const int j = q == 1 ? jj - 1 : q == 3 ? jj + 1 : jj;
      // Only the border of the extended grid is off limits (it is never unknown anyway).
      if (i <= 0 || j <= 0 || i > erows - 1 || j > ecols - 1) continue;
      const int p = i * ecols + j;
      if (flags[p] != kUnknown) continue;
      const float dist = min_of_4(solve_eikonal(flags, times, p - ecols, p - 1),
                                  solve_eikonal(flags, times, p + ecols, p - 1),
                                  solve_eikonal(flags, times, p - ecols, p + 1),
                                  solve_eikonal(flags, times, p + ecols, p + 1));
      times[p] = dist;

      float weighted = 0.0f, weight_sum = 1.0e-20f;
      for (int k = i - range; k <= i + range; ++k) {
        // Row indices into the output, shifted inwards at the first and last interior rows.
        const int km = k - 1 + (k == 1), kp = k - 1 - (k == erows - 2);
        for (int l = j - range; l <= j + range; ++l) {
          const int lm = l - 1 + (l == 1), lp = l - 1 - (l == ecols - 2);
          if (!(k > 0 && l > 0 && k < erows - 1 && l < ecols - 1)) continue;
          const int n = k * ecols + l;
          if (flags[n] == kUnknown || (l - j) * (l - j) + (k - i) * (k - i) > range2) continue;
          const float ry = float(i - k), rx = float(j - l);
          const float r_len2 = rx * rx + ry * ry;
          const float dst_weight = 1 / (r_len2 * r_len2 + 1);

          float gx, gy;
          if (flags[n + ecols] != kUnknown) {
            if (flags[n - ecols] != kUnknown)
              gx = std::abs(out(kp + 1, lm) - out(kp, lm)) + std::abs(out(kp, lm) - out(km - 1, lm));
            else gx = std::abs(out(kp + 1, lm) - out(kp, lm)) * 2.0f;
          } else {
            gx = flags[n - ecols] != kUnknown ? std::abs(out(kp, lm) - out(km - 1, lm)) * 2.0f : 0.0f;
          }
          if (flags[n + 1] != kUnknown) {
            if (flags[n - 1] != kUnknown)
              gy = std::abs(out(km, lp + 1) - out(km, lm)) + std::abs(out(km, lm) - out(km, lm - 1));
            else gy = std::abs(out(km, lp + 1) - out(km, lm)) * 2.0f;
          } else {
            gy = flags[n - 1] != kUnknown ? std::abs(out(km, lm) - out(km, lm - 1)) * 2.0f : 0.0f;
          }
          gx = -gx;
          float dir = rx * gx + ry * gy;
          if (std::fabs(dir) <= 0.01) {
            dir = 0.000001f;
          } else {
            const float g_len2 = gx * gx + gy * gy;
            dir = std::fabs(dir / std::sqrt(r_len2 * g_len2));  // float square root, as OpenCV's
          }
          const float w = dst_weight * dir;
          weighted += w * out(km, lm);
          weight_sum += w;
        }
      }
      out(i - 1, j - 1) = float(double(weighted) / double(weight_sum));
      flags[p] = kBand;
      push(dist, p);
    }
  }
}

}  // namespace grconv
