#include "grconv-edge/grasp_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "drivers/camera/views/image_views.hpp"
#include "drivers/dds/dds.hpp"
#include "model/base/error.hpp"

namespace grconv::edge {
// The camera sources refuse longer frame ids (camera::frame_id_problem), so the GraspArray writer never does.
static_assert(camera::kMaxFrameIdBytes <= msg::kMaxFrameId);

namespace {

PreprocessOptions preprocess_options(const Network& network, const PipelineOptions& options) {
  PreprocessOptions p;
  p.mode = input_mode_for_channels(network.arch().input_channels);
  p.output_size = options.input_size;
  p.depth_normalisation = options.depth_normalisation;
  p.inpaint = options.inpaint;
  return p;
}

float ms_between(int64_t t0, int64_t t1) { return float(double(t1 - t0) * 1e-6); }

}  // namespace

float depth_at(const cv::Mat& depth, double u, double v, int radius, std::vector<float>& scratch) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  if (depth.empty()) return kNaN;
  const int cu = int(std::lround(u)), cv_ = int(std::lround(v));
  scratch.clear();
  for (int r = std::max(0, cv_ - radius); r <= std::min(depth.rows - 1, cv_ + radius); ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = std::max(0, cu - radius); c <= std::min(depth.cols - 1, cu + radius); ++c)
      if (std::isfinite(row[c]) && row[c] > 0) scratch.push_back(row[c]);
  }
  if (scratch.empty()) return kNaN;
  const auto mid = scratch.begin() + std::ptrdiff_t(scratch.size() / 2);
  std::nth_element(scratch.begin(), mid, scratch.end());
  return *mid;
}

void deproject_grasp(const calib::CameraIntrinsics& k, const cv::Mat& depth, int radius, msg::Grasp& g,
                     std::vector<float>& scratch) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const float z = depth_at(depth, g.u, g.v, radius, scratch);
  g.depth_valid = std::isfinite(z);
  if (!g.depth_valid) {
    g.x = g.y = g.z = g.width_m = kNaN;
    return;
  }
  const Eigen::Vector3d p = calib::deproject(k, g.u, g.v, z);
  // The closing axis on screen runs along (cos θ, −sin θ) in (u, v): v points down.
  const double half = 0.5 * g.width_px, du = half * std::cos(g.angle), dv = -half * std::sin(g.angle);
  const Eigen::Vector3d a = calib::deproject(k, g.u - du, g.v - dv, z);
  const Eigen::Vector3d b = calib::deproject(k, g.u + du, g.v + dv, z);
  g.x = float(p.x());
  g.y = float(p.y());
  g.z = float(p.z());
  g.width_m = float((b - a).norm());
}

GraspPipeline::GraspPipeline(Network& network, const PipelineOptions& options)
    : network_(network),
      options_(options),
      preprocessor_(preprocess_options(network, options)),
      decoder_(options.decode, options.input_size, options.input_size) {
  if (options_.decode.max_grasps < 1) throw Error("max grasps must be at least 1");
  grasps_.reserve(size_t(options_.decode.max_grasps));
  depth_scratch_.reserve(size_t((2 * options_.depth_radius + 1) * (2 * options_.depth_radius + 1)));
}

void GraspPipeline::check_frame(const camera::Frame& frame) const {
  const InputMode mode = preprocessor_.options().mode;
  if (mode != InputMode::rgb && frame.image.depth.empty())
    throw Error("the model needs depth (" + std::string(to_string(mode)) + ") but the frame has none");
}

void GraspPipeline::run(const camera::Frame& frame, msg::GraspArray& out) {
  check_frame(frame);
  const int64_t t0 = dds::monotonic_ns();
  // The stages around the network share its threads (idle while they run).
  preprocessor_.run(frame.image, frame.crop, input_, network_.thread_pool());
  infer(frame, input_, t0, dds::monotonic_ns(), out);
}

void GraspPipeline::prepare(PreparedFrame& prepared) {
  check_frame(prepared.frame);
  prepared.preprocess_start_ns = dds::monotonic_ns();
  preprocessor_.run(prepared.frame.image, prepared.frame.crop, prepared.input, nullptr);
  prepared.preprocess_end_ns = dds::monotonic_ns();
}

void GraspPipeline::finish(const PreparedFrame& prepared, msg::GraspArray& out) {
  infer(prepared.frame, prepared.input, prepared.preprocess_start_ns, prepared.preprocess_end_ns, out);
}

void GraspPipeline::infer(const camera::Frame& frame, const Tensor& input, int64_t t0, int64_t t1,
                          msg::GraspArray& out) {
  kernels::ThreadPool* pool = network_.thread_pool();
  const int64_t network_start = dds::monotonic_ns();
  network_.run(input, outputs_);
  const int64_t t2 = dds::monotonic_ns();
  decoder_.decode(outputs_, grasps_, pool);
  const int64_t t3 = dds::monotonic_ns();

  out.header.stamp = msg::Time::from_ns(frame.capture_wall_ns);
  out.header.frame_id = frame.frame_id.empty() ? options_.frame_id : frame.frame_id;
  out.frame_number = frame.sequence;
  out.camera_id = options_.camera_id;
  out.source_frame = frame.name;
  out.image_width = uint32_t(frame.image.rgb.cols);
  out.image_height = uint32_t(frame.image.rgb.rows);
  out.roi_x = frame.crop.left;
  out.roi_y = frame.crop.top;
  out.roi_width = out.roi_height = frame.crop.size;
  // Network-input pixel c sits at (c + 0.5)·s − 0.5 in the frame (pixel-centre grid of the resize).
  const double scale = double(frame.crop.size) / double(options_.input_size);
  out.grasps.resize(grasps_.size());
  for (size_t i = 0; i < grasps_.size(); ++i) {
    const Grasp& g = grasps_[i];
    msg::Grasp& m = out.grasps[i];
    m.u = float(frame.crop.left + (g.col + 0.5) * scale - 0.5);
    m.v = float(frame.crop.top + (g.row + 0.5) * scale - 0.5);
    m.angle = g.angle;
    m.width_px = float(g.length * scale);
    m.jaw_px = float(g.width * scale);
    m.quality = g.quality;
    deproject_grasp(frame.intrinsics, frame.image.depth, options_.depth_radius, m, depth_scratch_);
  }
  const int64_t t4 = dds::monotonic_ns();
  out.latency.preprocess_ms = ms_between(t0, t1);
  out.latency.network_ms = ms_between(network_start, t2);
  out.latency.decode_ms = ms_between(t2, t3);
  out.latency.deproject_ms = ms_between(t3, t4);
  out.latency.queue_ms = ms_between(frame.capture_mono_ns, t0);
  out.latency.total_ms = ms_between(frame.capture_mono_ns, t4);
}

}  // namespace grconv::edge
