#pragma once
// Camera frame → network input [n, S, S] (docs/contract.md, "Numeric contract", docs/pipeline.md):
//   depth: crop → inpaint missing (Navier-Stokes, only when the crop has holes) → normalise → resize to S;
//   rgb:   crop → resize to S (uint8, truncating as skimage's astype) → uint8/255 − one scalar mean.
// Channel order [depth, r, g, b] (rgbd), [depth] (depth), [r, g, b] (rgb).
// A crop window larger than S is resized the way the reference resizes Jacquard 1024 → 224 (skimage
// resize: Gaussian anti-alias pre-blur σ = (in/out − 1)/2, mirror border, then bilinear, pixel-centre grid).
#include <vector>

#include <opencv2/core.hpp>

#include "model/base/tensor.hpp"
#include "model/runtime/preprocess/reference_ops.hpp"
#include "model/runtime/preprocess/rgbd_frame.hpp"

namespace grconv::kernels {
class ThreadPool;
}

namespace grconv {

// A square window of the frame, in pixels of the frame. It must lie inside the frame.
struct CropWindow {
  int top = 0, left = 0, size = 224;
};

enum class InputMode { depth, rgb, rgbd };

int input_channels(InputMode mode);        // 1, 3, 4
InputMode input_mode_for_channels(int n);  // throws grconv::Error for anything but 1, 3, 4
const char* to_string(InputMode mode);

enum class DepthNormalisation {
  training,      // clip(d − mean(d), −1, 1): what the network was trained on (DepthImage.normalise). Default.
  camera_quirk,  // d/255 − mean(d/255): the reference's live-camera CameraData path, which feeds the network a
                 // depth channel 255× too small. Only for reproducing that path (camera_pipeline_case).
};

struct PreprocessOptions {
  InputMode mode = InputMode::rgbd;
  int output_size = 224;
  DepthNormalisation depth_normalisation = DepthNormalisation::training;
  bool inpaint = true;  // inpaint 0/NaN depth inside the crop (the reference camera path does not)
};

class Preprocessor {
 public:
  explicit Preprocessor(PreprocessOptions options = {});

  const PreprocessOptions& options() const { return options_; }
  Shape output_shape() const;  // [n, S, S]

  // Writes the network input into `network_input` (reshaped to output_shape() if it differs; a tensor of the
  // right shape is reused without allocating). The frame must hold the images the mode needs, the crop must lie
  // inside them. Scratch buffers are kept between frames: no allocation per frame after the first frame of a
  // given size, inpainting of missing depth included. Throws grconv::Error on a bad frame or window.
  // With a pool of ≥ 2 threads (the network's, between its runs) an RGB-D frame's depth and colour channels
  // are prepared side by side; the result is the same to the bit.
  void run(const RgbdFrame& frame, const CropWindow& crop, Tensor& network_input, kernels::ThreadPool* pool = nullptr);

 private:
  void check_frame(const RgbdFrame& frame, const CropWindow& crop) const;
  void depth_channel(const cv::Mat& depth, const CropWindow& crop, float* out);
  void rgb_channels(const cv::Mat& rgb, const CropWindow& crop, float* out);

  PreprocessOptions options_;
  cv::Mat depth_crop_, depth_work_, depth_resized_, rgb_work_, rgb_resized_;
  cv::Mat inpaint_padded_, inpaint_mask_, inpaint_result_;
  DepthInpainter inpainter_;
  ResizeScratch depth_resize_, rgb_resize_;  // one each: the two channels may run at once
};

// The reference CameraData crop: the size×size window in the middle of a height×width frame
// ((480−224)//2, (640−224)//2) = (128, 208) for 640×480.
CropWindow centre_crop(int height, int width, int size = 224);

// The Cornell dataset crop: a window centred on (centre_row, centre_col) (the mean GT corner), clamped into
// the frame: left = max(0, min(cc − size/2, width − size)), likewise top.
CropWindow crop_around(int centre_row, int centre_col, int height, int width, int size = 224);

// The Jacquard "crop": the whole (square) image, resized to the output size by the preprocessor.
CropWindow full_frame(int height, int width);  // throws grconv::Error when the frame is not square

// Depth inpainting exactly as the reference DepthImage.inpaint: reflect-101 1-px border, mask = (d == 0 or NaN),
// scale by max |d|, Navier-Stokes inpainting (radius 1) in float32 with the bits of cv::inpaint, unpad, scale back. An
// image without missing pixels is returned unchanged (copied); an image with only missing pixels throws grconv::Error.
void inpaint_depth(const cv::Mat& depth, cv::Mat& out);

// skimage.transform.resize(img, (size, size), order=1, mode='reflect', anti_aliasing=True-when-shrinking,
// preserve_range=True) for CV_32FC1 (result float32) and CV_8UC3 (computed in double, truncated to uint8).
void reference_resize(const cv::Mat& in, int out_h, int out_w, cv::Mat& out);

}  // namespace grconv
