#pragma once
// Network maps → grasps (docs/pipeline.md): angle = ½·atan2(sin, cos), width × 150, Gaussian blur (σ 2 on Q and
// angle, σ 1 on width; truncate 4σ, replicated border, rows then columns, double accumulation stored float32),
// peaks = 41×41 local maxima (zero outside), Q > 0.2 strictly, outside the 20-px border, best first, Chebyshev
// spacing ≥ 20 px. All buffers are sized at construction: decode() allocates nothing once the caller's output
// vector has capacity for max_grasps (it reserves that on first use).
#include <cstdint>
#include <string>
#include <vector>

#include "model/base/tensor.hpp"
#include "model/runtime/decode/grasp.hpp"
#include "model/runtime/graph/float_model.hpp"

namespace grconv::kernels {
class ThreadPool;
}

namespace grconv {

enum class DecodeMode {
  parity,     // exactly the reference post-processing (default)
  corrected,  // fixes the two upstream defects: width decoded × the training target's scale instead of × 150
              // (S/2 = 112 at 224 for the reference; a model file's own, trained_width_scale.hpp), and the angle
              // smoothed as a doubled-angle vector (blur cos 2θ and sin 2θ, then ½·atan2) so it is not averaged across
              // the ±π/2 wrap
};

DecodeMode parse_decode_mode(const std::string& text);  // "parity" | "corrected"; throws grconv::Error
const char* to_string(DecodeMode mode);

struct DecodeOptions {
  DecodeMode mode = DecodeMode::parity;
  int max_grasps = 1;              // N best peaks
  int min_distance = 20;           // px: peak window half-size, border exclusion and spacing
  float quality_threshold = 0.2f;  // strict >
  double q_sigma = 2.0, angle_sigma = 2.0, width_sigma = 1.0;
  float width_scale = 0;  // px per raw width unit; 0 = the mode's (parity 150, corrected min(H, W)/2): programs set
                          // the model's trained scale for corrected (decode_options_for_model)
};

class GraspDecoder {
 public:
  explicit GraspDecoder(DecodeOptions options = {}, int height = 224, int width = 224);

  const DecodeOptions& options() const { return options_; }
  int height() const { return h_; }
  int width() const { return w_; }

  // outputs: four [H, W] maps (a [1,1,H,W] shape is accepted). `out` is cleared and filled best first (at most
  // max_grasps). Throws grconv::Error on a size mismatch. No allocation once `out` has capacity max_grasps (and,
  // with a pool, after the first frame). A pool of ≥ 2 threads smooths Q in bands of rows: the same bits.
  void decode(const NetworkOutputs& outputs, std::vector<Grasp>& out, kernels::ThreadPool* pool = nullptr);

  // The smoothed maps of the last decode ([H, W]): Q, angle (rad), width (px). decode() smooths only Q over
  // the whole image and evaluates angle and width at the peaks (bit-identical to the full maps); the full angle
  // and width maps are computed on first access after a decode (no allocation either), from the outputs passed
  // to that decode: they must still be alive and unchanged then.
  const Tensor& quality_map() const { return q_; }
  const Tensor& angle_map() const;
  const Tensor& width_map() const;

 private:
  DecodeOptions options_;
  int h_, w_;
  float width_scale_;
  float angle_at(const NetworkOutputs& o, int row, int col) const;
  float width_at(const NetworkOutputs& o, int row, int col) const;
  void compute_full_maps() const;
  void blur_quality(const float* pos, kernels::ThreadPool* pool);

  std::vector<double> q_kernel_, angle_kernel_, width_kernel_;
  Tensor q_;
  mutable Tensor angle_, width_, aux_;  // full maps, filled lazily; aux_: raw map / second angle component
  mutable std::vector<float> scratch_;  // blur row-pass intermediate / max-filter buffers
  mutable std::vector<double> line_;    // padded lines in double: line_size_ per thread
  size_t line_size_ = 0;
  mutable const NetworkOutputs* last_ = nullptr;  // outputs of the last decode (for the lazy full maps)
  mutable bool full_maps_valid_ = false;
  std::vector<int32_t> candidates_;  // flat indices of peak candidates
  std::vector<int32_t> peaks_;       // accepted peaks, best first
};

// --- The building blocks, exposed for tests and benchmarks ---

// scipy.ndimage._gaussian_kernel1d(sigma, 0, int(truncate*sigma + 0.5)) in float64, bit for bit.
std::vector<double> gaussian_kernel(double sigma, double truncate = 4.0);

// scipy.ndimage.gaussian_filter(img, sigma, mode='nearest', truncate=4) for a float32 [H, W] image: rows pass
// (axis 0) then columns (axis 1), each output accumulated in double as scipy's correlate1d does and stored float32.
// `scratch` (H*W floats) and `line` (max(H, W) + kernel size doubles) are caller-provided.
void gaussian_blur_nearest(const float* in, float* out, int h, int w, const std::vector<double>& kernel, float* scratch,
                           double* line);
// Its two passes over output rows [y0, y1): rows (in → scratch; reads every row of `in`) and columns
// (scratch → out; reads only rows [y0, y1) of scratch). Bands of rows are independent within a pass.
void gaussian_blur_rows_pass(const float* in, float* scratch, int h, int w, const std::vector<double>& kernel, int y0,
                             int y1, double* line);
void gaussian_blur_columns_pass(const float* scratch, float* out, int w, const std::vector<double>& kernel, int y0,
                                int y1, double* line);

// skimage.feature.peak_local_max(q, min_distance, threshold_abs, num_peaks, exclude_border=True) as flat
// indices row*W+col, best first. `scratch` holds find_peaks_scratch_size(h, w, min_distance) floats; `candidates`
// is reused (reserve H*W to avoid allocating).
size_t find_peaks_scratch_size(int h, int w, int min_distance);
void find_peaks(const float* q, int h, int w, int min_distance, float threshold, int max_peaks, float* scratch,
                std::vector<int32_t>& candidates, std::vector<int32_t>& peaks_out);

}  // namespace grconv
