// The reference's pre-processing reproduced in its arithmetic (float32 means by numpy's pairwise summation,
// scipy's filter accumulation order): no FMA contraction.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")
#endif

#include "model/runtime/preprocess/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "kernels/threading/thread_pool.hpp"
#include "model/base/error.hpp"

namespace grconv {

int input_channels(InputMode mode) {
  switch (mode) {
    case InputMode::depth: return 1;
    case InputMode::rgb: return 3;
    case InputMode::rgbd: return 4;
  }
  return 0;
}

InputMode input_mode_for_channels(int n) {
  if (n == 1) return InputMode::depth;
  if (n == 3) return InputMode::rgb;
  if (n == 4) return InputMode::rgbd;
  throw Error("a network with " + std::to_string(n) + " input channels (expected 1, 3 or 4)");
}

const char* to_string(InputMode mode) {
  switch (mode) {
    case InputMode::depth: return "depth";
    case InputMode::rgb: return "rgb";
    case InputMode::rgbd: return "rgbd";
  }
  return "?";
}

CropWindow centre_crop(int height, int width, int size) {
  if (size < 1 || height < size || width < size)
    throw Error("centre_crop: a " + std::to_string(size) + " px window does not fit a " + std::to_string(width) + "x" +
                std::to_string(height) + " frame");
  return {(height - size) / 2, (width - size) / 2, size};
}

CropWindow crop_around(int centre_row, int centre_col, int height, int width, int size) {
  if (size < 1 || height < size || width < size)
    throw Error("crop_around: a " + std::to_string(size) + " px window does not fit a " + std::to_string(width) + "x" +
                std::to_string(height) + " frame");
  // Python floor division for size // 2 (size > 0) equals C division.
  const int left = std::max(0, std::min(centre_col - size / 2, width - size));
  const int top = std::max(0, std::min(centre_row - size / 2, height - size));
  return {top, left, size};
}

CropWindow full_frame(int height, int width) {
  if (height != width || height < 1)
    throw Error("full_frame: the frame is " + std::to_string(width) + "x" + std::to_string(height) +
                ", a square image is needed for resizing");
  return {0, 0, height};
}

void inpaint_depth(const cv::Mat& depth, cv::Mat& out) {
  cv::Mat padded, mask, result;
  DepthInpainter inpainter;
  inpaint_depth_into(depth, out, padded, mask, result, inpainter);
}

Preprocessor::Preprocessor(PreprocessOptions options) : options_(options) {
  if (options_.output_size < 8 || options_.output_size > 4096)
    throw Error("Preprocessor: output size " + std::to_string(options_.output_size) + " out of range");
}

Shape Preprocessor::output_shape() const {
  return {input_channels(options_.mode), options_.output_size, options_.output_size};
}

namespace {

void check_crop(const cv::Mat& img, const CropWindow& crop, const char* what) {
  if (crop.size < 1 || crop.top < 0 || crop.left < 0 || crop.top + crop.size > img.rows ||
      crop.left + crop.size > img.cols)
    throw Error(std::string("preprocess: crop window (top ") + std::to_string(crop.top) + ", left " +
                std::to_string(crop.left) + ", size " + std::to_string(crop.size) + ") outside the " + what +
                " image of " + std::to_string(img.cols) + "x" + std::to_string(img.rows));
}

bool has_missing_depth(const cv::Mat& view) {
  for (int y = 0; y < view.rows; ++y) {
    const float* row = view.ptr<float>(y);
    for (int x = 0; x < view.cols; ++x)
      if (row[x] == 0.0f || !std::isfinite(row[x])) return true;  // NaN and REP 117's ±Inf are missing, as 0
  }
  return false;
}

}  // namespace

void Preprocessor::check_frame(const RgbdFrame& frame, const CropWindow& crop) const {
  if (options_.mode != InputMode::rgb) {
    if (frame.depth.empty()) throw Error("preprocess: the frame has no depth image");
    if (frame.depth.type() != CV_32FC1) throw Error("preprocess: depth must be CV_32FC1 (metres)");
    check_crop(frame.depth, crop, "depth");
  }
  if (options_.mode != InputMode::depth) {
    if (frame.rgb.empty()) throw Error("preprocess: the frame has no RGB image");
    if (frame.rgb.type() != CV_8UC3) throw Error("preprocess: RGB must be CV_8UC3");
    check_crop(frame.rgb, crop, "RGB");
  }
}

void Preprocessor::run(const RgbdFrame& frame, const CropWindow& crop, Tensor& network_input,
                       kernels::ThreadPool* pool) {
  check_frame(frame, crop);
  const int64_t n = input_channels(options_.mode), s = options_.output_size;
  const Shape& cur = network_input.shape;
  if (cur.size() != 3 || cur[0] != n || cur[1] != s || cur[2] != s || network_input.numel() != n * s * s)
    network_input = Tensor(output_shape());  // first frame only
  const size_t plane = size_t(options_.output_size) * size_t(options_.output_size);
  float* out = network_input.ptr();
  if (options_.mode == InputMode::rgbd && pool && pool->threads() >= 2) {
    // Depth (inpainting, the larger part) and colour on two threads. The pool's tasks must not throw: an
    // error (inpainting a crop with no valid depth) is carried out and rethrown here.
    std::exception_ptr errors[2];
    pool->parallel_for(2, [&](int task, int) {
      try {
        if (task == 0) depth_channel(frame.depth, crop, out);
        else rgb_channels(frame.rgb, crop, out + plane);
      } catch (...) {
        errors[task] = std::current_exception();
      }
    });
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
    return;
  }
  if (options_.mode != InputMode::rgb) {
    depth_channel(frame.depth, crop, out);
    out += plane;
  }
  if (options_.mode != InputMode::depth) rgb_channels(frame.rgb, crop, out);
}

void Preprocessor::depth_channel(const cv::Mat& depth, const CropWindow& crop, float* out) {
  const int s = options_.output_size;
  const cv::Mat view = depth(cv::Rect(crop.left, crop.top, crop.size, crop.size));
  // The image the mean is taken over, and whether numpy would see it as one contiguous block (a crop of whole
  // rows) or as rows of a strided view (a window inside a wider frame: each row summed pairwise in turn).
  cv::Mat source = view;
  bool contiguous = view.isContinuous();
  if (options_.inpaint && has_missing_depth(view)) {
    inpaint_depth_into(view, depth_crop_, inpaint_padded_, inpaint_mask_, inpaint_result_, inpainter_);
    source = depth_crop_;
    contiguous = true;
  }
  depth_work_.create(crop.size, crop.size, CV_32FC1);
  if (options_.depth_normalisation == DepthNormalisation::camera_quirk) {
    // Image.normalise on the depth: astype(float32)/255 (a contiguous copy), minus its mean.
    for (int y = 0; y < crop.size; ++y) {
      const float* src = source.ptr<float>(y);
      float* dst = depth_work_.ptr<float>(y);
      for (int x = 0; x < crop.size; ++x) dst[x] = src[x] / 255.0f;
    }
    const float mean = numpy_mean_f32(depth_work_, true);
    depth_work_ -= mean;  // float32 subtraction element-wise
  } else {
    // DepthImage.normalise: clip(d − mean(d), −1, 1), the mean over the (possibly strided) crop.
    const float mean = numpy_mean_f32(source, contiguous);
    for (int y = 0; y < crop.size; ++y) {
      const float* src = source.ptr<float>(y);
      float* dst = depth_work_.ptr<float>(y);
      for (int x = 0; x < crop.size; ++x) dst[x] = std::clamp(src[x] - mean, -1.0f, 1.0f);
    }
  }
  const cv::Mat* final_depth = &depth_work_;
  if (crop.size != s) {
    reference_resize_into(depth_work_, s, s, depth_resized_, depth_resize_);
    final_depth = &depth_resized_;
  }
  for (int y = 0; y < s; ++y) {
    const float* src = final_depth->ptr<float>(y);
    std::copy(src, src + s, out + size_t(y) * size_t(s));
  }
}

void Preprocessor::rgb_channels(const cv::Mat& rgb, const CropWindow& crop, float* out) {
  const int s = options_.output_size;
  cv::Mat view = rgb(cv::Rect(crop.left, crop.top, crop.size, crop.size));
  if (crop.size != s) {
    reference_resize_into(view, s, s, rgb_resized_, rgb_resize_);
    view = rgb_resized_;
  }
  // Image.normalise: astype(float32)/255 (contiguous H×W×3), minus one scalar mean; then HWC → CHW.
  rgb_work_.create(s, s, CV_32FC3);
  for (int y = 0; y < s; ++y) {
    const uint8_t* src = view.ptr<uint8_t>(y);
    float* dst = rgb_work_.ptr<float>(y);
    for (int i = 0; i < 3 * s; ++i) dst[i] = float(src[i]) / 255.0f;
  }
  const float mean = numpy_mean_f32(rgb_work_, true);
  const size_t plane = size_t(s) * size_t(s);
  for (int y = 0; y < s; ++y) {
    const float* src = rgb_work_.ptr<float>(y);
    for (int x = 0; x < s; ++x)
      for (int c = 0; c < 3; ++c) out[size_t(c) * plane + size_t(y) * size_t(s) + size_t(x)] = src[3 * x + c] - mean;
  }
}

void reference_resize(const cv::Mat& in, int out_h, int out_w, cv::Mat& out) {
  ResizeScratch scratch;
  reference_resize_into(in, out_h, out_w, out, scratch);
}

}  // namespace grconv
