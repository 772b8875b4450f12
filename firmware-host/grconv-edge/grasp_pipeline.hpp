#pragma once
// One camera frame → one GraspArray: preprocess (crop, inpaint, normalise) → network → decode (blur, peaks,
// rectangles) → deproject each grasp with the frame's depth and intrinsics. Buffers live in the pipeline and
// are reused frame after frame.
#include <string>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "drivers/dds/messages.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/preprocess/preprocess.hpp"
#include "model/runtime/network.hpp"

namespace grconv::edge {

struct PipelineOptions {
  DecodeOptions decode;  // max_grasps: how many grasps per frame
  DepthNormalisation depth_normalisation = DepthNormalisation::training;
  bool inpaint = true;
  int input_size = 224;  // the network's input (the crop is resized to it)
  int depth_radius = 2;  // grasp depth: median of the valid pixels within this many px of the centre
  std::string camera_id = "camera";
  std::string frame_id = "camera_color_optical_frame";
};

// The depth under (u, v): median of the finite, positive pixels in the (2r+1)² window around the nearest
// pixel; NaN when there is none. `scratch` is reused.
float depth_at(const cv::Mat& depth, double u, double v, int radius, std::vector<float>& scratch);

// Fills g.x, y, z, width_m, depth_valid from g.u, v, angle, width_px: the centre deprojected at its depth,
// the opening as the distance between the two finger positions deprojected at that same depth.
void deproject_grasp(const calib::CameraIntrinsics& k, const cv::Mat& depth, int radius, msg::Grasp& g,
                     std::vector<float>& scratch);

// A frame preprocessed ahead of the network (throughput mode): the frame itself (its depth serves
// deprojection, its stamps the latencies) and the network input.
struct PreparedFrame {
  camera::Frame frame;
  Tensor input;
  int64_t preprocess_start_ns = 0, preprocess_end_ns = 0;
};

class GraspPipeline {
 public:
  GraspPipeline(Network& network, const PipelineOptions& options);

  // Fills `out` for the frame: header (stamp = capture time), frame number, ROI, grasps best first in full-image
  // pixels, and the preprocess / network / decode / deproject latencies (queue and total are the caller's).
  // Throws grconv::Error when the frame does not suit the model (e.g. no depth for an RGB-D model).
  void run(const camera::Frame& frame, msg::GraspArray& out);

  // Throughput mode splits run() over two threads: prepare() preprocesses on the calling thread alone (the
  // network's threads are busy with the previous frame) and finish() runs the network, decode and
  // deprojection. Each is for one thread at a time; the two may run at once. The latencies are as run()'s;
  // total_ms also holds the wait between the two.
  void prepare(PreparedFrame& prepared);
  void finish(const PreparedFrame& prepared, msg::GraspArray& out);

  const std::vector<Grasp>& crop_grasps() const { return grasps_; }  // last frame's, in network-input pixels
  InputMode input_mode() const { return preprocessor_.options().mode; }
  const PipelineOptions& options() const { return options_; }

 private:
  void check_frame(const camera::Frame& frame) const;
  void infer(const camera::Frame& frame, const Tensor& input, int64_t preprocess_start_ns, int64_t preprocess_end_ns,
             msg::GraspArray& out);

  Network& network_;
  PipelineOptions options_;
  Preprocessor preprocessor_;
  GraspDecoder decoder_;
  Tensor input_;
  NetworkOutputs outputs_;
  std::vector<Grasp> grasps_;
  std::vector<float> depth_scratch_;
};

}  // namespace grconv::edge
