// The per-frame path of the edge node (preprocess → network → decode → deproject → encode the DDS sample)
// allocates nothing once warm, counted through operator new and OpenCV's cv::fastMalloc, on frames with depth
// holes so that inpainting runs. The network here is a stand-in that writes fixed maps, so the count covers
// exactly the edge node's own code and the pipeline stages it calls (the executors have their own tests).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>

#include <cstdio>

#include "common/counting_new.hpp"
#include "drivers/dds/messages.hpp"
#include "grconv-edge/grasp_pipeline.hpp"
#include "edge_test_support.hpp"

namespace grconv::testing {
namespace {

// Fixed maps with a few clear peaks, written into the caller's tensors without reallocating them.
class FixedMapsNetwork final : public Network {
 public:
  FixedMapsNetwork() {
    arch_.channels = 2;
    arch_.input_channels = 4;
  }
  const Architecture& arch() const override { return arch_; }
  std::string description() const override { return "fixed maps"; }
  void run(const Tensor&, NetworkOutputs& out) override {
    for (Tensor* t : {&out.pos, &out.cos, &out.sin, &out.width})
      if (t->shape != shape_) *t = Tensor(shape_);
    for (int r = 0; r < 224; ++r)
      for (int c = 0; c < 224; ++c) {
        const float d1 = float((r - 60) * (r - 60) + (c - 70) * (c - 70)),
                    d2 = float((r - 150) * (r - 150) + (c - 160) * (c - 160));
        out.pos.data[size_t(r * 224 + c)] = 0.9f * std::exp(-d1 / 200.f) + 0.7f * std::exp(-d2 / 200.f);
        out.cos.data[size_t(r * 224 + c)] = 0.5f;
        out.sin.data[size_t(r * 224 + c)] = 0.5f;
        out.width.data[size_t(r * 224 + c)] = 0.3f;
      }
  }

 private:
  Architecture arch_;
  Shape shape_{224, 224};
};

// A 640×480 scene with holes inside the crop, as a depth sensor gives (zeros from make_scene, and NaN), so
// inpainting runs every frame.
camera::Frame scene_with_holes() {
  camera::Frame frame;
  make_scene(3, frame.image.rgb, frame.image.depth);
  for (int i = 0; i < 20; ++i) frame.image.depth.at<float>(150 + 7 * i, 230 + 9 * i) = std::nanf("");
  frame.intrinsics.width = 640;
  frame.intrinsics.height = 480;
  frame.intrinsics.fx = frame.intrinsics.fy = 525;
  frame.intrinsics.cx = 319.5;
  frame.intrinsics.cy = 239.5;
  frame.crop = centre_crop(480, 640);
  frame.name = "scene3";
  return frame;
}

TEST(PipelineAllocations, NoneOnceWarm) {
  FixedMapsNetwork network;
  edge::PipelineOptions options;
  options.decode.max_grasps = 5;
  edge::GraspPipeline pipeline(network, options);
  camera::Frame frame = scene_with_holes();
  ASSERT_GT(cv::countNonZero(frame.image.depth(cv::Rect(208, 128, 224, 224)) == 0), 0) << "zeros inside the crop";

  msg::GraspArray out;
  using T = msg::Traits<msg::GraspArray>;
  T::Scratch scratch;
  T::CType c{};
  for (int warm = 0; warm < 2; ++warm) {
    pipeline.run(frame, out);
    T::encode(out, c, scratch);
  }
  ASSERT_EQ(out.grasps.size(), 2u);

  const long before = allocation_count(), opencv_before = opencv_allocation_count();
  for (int i = 0; i < 10; ++i) {
    frame.sequence = uint64_t(i);
    pipeline.run(frame, out);
    T::encode(out, c, scratch);
  }
  const long allocated = allocation_count() - before, by_opencv = opencv_allocation_count() - opencv_before;
  std::printf("  10 warm frames: %ld allocations (%ld by OpenCV)\n", allocated, by_opencv);
  EXPECT_EQ(allocated, 0) << "allocations in 10 warm frames (operator new and cv::fastMalloc)";
  EXPECT_EQ(by_opencv, 0) << "cv::fastMalloc in 10 warm frames";
  EXPECT_EQ(out.grasps.size(), 2u);
}

// The counter sees OpenCV's own allocator too (cv::Mat data, the C API work images of cv::inpaint): without
// this the test above could pass while OpenCV allocated on every frame.
// Throughput mode: prepare() into two slots and finish() from them, the frames swapped in and out as the node's
// preprocess thread does with the mailbox.
TEST(PipelineAllocations, NoneOnceWarmInThroughputMode) {
  FixedMapsNetwork network;
  edge::PipelineOptions options;
  options.decode.max_grasps = 5;
  edge::GraspPipeline pipeline(network, options);
  const camera::Frame frame = scene_with_holes();
  edge::PreparedFrame slots[2];
  slots[0].frame = frame;
  slots[1].frame = frame;
  camera::Frame camera_side = frame;  // the mailbox's frame, swapped with a slot's every frame
  msg::GraspArray out;
  auto one_frame = [&](int i) {
    edge::PreparedFrame& slot = slots[i % 2];
    std::swap(slot.frame, camera_side);
    slot.frame.sequence = uint64_t(i);
    pipeline.prepare(slot);
    pipeline.finish(slot, out);
  };
  for (int warm = 0; warm < 4; ++warm) one_frame(warm);
  const long before = allocation_count(), opencv_before = opencv_allocation_count();
  for (int i = 0; i < 10; ++i) one_frame(i);
  EXPECT_EQ(allocation_count() - before, 0) << "allocations in 10 warm frames (operator new and cv::fastMalloc)";
  EXPECT_EQ(opencv_allocation_count() - opencv_before, 0);
  EXPECT_EQ(out.grasps.size(), 2u);
}

TEST(PipelineAllocations, CounterSeesOpenCvBuffers) {
  long before = opencv_allocation_count();
  { cv::Mat m(64, 64, CV_32FC1); }
  EXPECT_GE(opencv_allocation_count() - before, 1) << "cv::Mat data (cv::fastMalloc)";
  cv::Mat depth(32, 32, CV_32FC1, cv::Scalar(0.7)), mask = cv::Mat::zeros(32, 32, CV_8UC1), out;
  depth.at<float>(10, 10) = 0.f;
  mask.at<uint8_t>(10, 10) = 1;
  out.create(32, 32, CV_32FC1);
  before = opencv_allocation_count();
  cv::inpaint(depth, mask, out, 1, cv::INPAINT_NS);
  EXPECT_GE(opencv_allocation_count() - before, 1) << "cv::inpaint's work images (cvCreateMat)";
}

}  // namespace
}  // namespace grconv::testing
