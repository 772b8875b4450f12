#pragma once
// Numeric building blocks of the reference pre-processing, each reproducing one numpy/scipy/skimage/OpenCV call
// in its arithmetic (docs/pipeline.md). Internal to the preprocessing, exposed for tests.
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "model/runtime/preprocess/depth_inpainter.hpp"

namespace grconv {

// numpy's float32 pairwise summation (np.add.reduce over one contiguous inner loop of n values).
float numpy_pairwise_sum_f32(const float* a, size_t n);

// ndarray.mean() of a float32 image (any channel count) as numpy computes it: a running float32 sum of pairwise
// sums over 8192-element chunks (numpy's buffer size) when `contiguous`, else of each row (a strided crop view,
// whose inner loop is one row); then float32(sum / n). Checked against preproc_case / golden_0 bit for bit.
float numpy_mean_f32(const cv::Mat& img, bool contiguous);

// DepthImage.inpaint with caller-owned scratch (see inpaint_depth in preprocess.hpp): nothing is allocated once
// the buffers and the inpainter have seen an image of this size.
void inpaint_depth_into(const cv::Mat& depth, cv::Mat& out, cv::Mat& padded, cv::Mat& mask, cv::Mat& result,
                        DepthInpainter& inpainter);

// Scratch for reference_resize_into, reused between calls (no allocation once sized).
struct ResizeScratch {
  std::vector<float> f_src, f_tmp;
  std::vector<double> d_src, d_tmp, line, result;
};

// skimage.transform.resize (order 1, mode 'reflect', anti-aliased when shrinking, preserve_range, clip) for
// CV_32FC1 → CV_32FC1 (float32 storage between passes, as skimage keeps float32) and CV_8UC3 → CV_8UC3 (float64
// inside, truncated as astype(uint8)).
void reference_resize_into(const cv::Mat& in, int out_h, int out_w, cv::Mat& out, ResizeScratch& scratch);

// scipy.ndimage mirror-mode index (d c b | a b c d | c b a) for an integer position.
int mirror_index(int i, int n);

}  // namespace grconv
