// The per-frame path of the edge node (preprocess → network → decode → deproject → encode the DDS sample)
// allocates nothing once warm. The network here is a stand-in that writes fixed maps, so the count covers
// exactly the edge node's own code and the pipeline stages it calls (the executors have their own tests).
#include <gtest/gtest.h>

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
        const float d1 = float((r - 60) * (r - 60) + (c - 70) * (c - 70)), d2 = float((r - 150) * (r - 150) + (c - 160) * (c - 160));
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

TEST(PipelineAllocations, NoneOnceWarm) {
  FixedMapsNetwork network;
  edge::PipelineOptions options;
  options.decode.max_grasps = 5;
  edge::GraspPipeline pipeline(network, options);
  camera::Frame frame;
  make_scene(3, frame.image.rgb, frame.image.depth);
  frame.image.depth.setTo(0.7f, frame.image.depth == 0);  // no holes: inpainting (OpenCV's own buffers) stays out
  frame.intrinsics.width = 640;
  frame.intrinsics.height = 480;
  frame.intrinsics.fx = frame.intrinsics.fy = 525;
  frame.intrinsics.cx = 319.5;
  frame.intrinsics.cy = 239.5;
  frame.crop = centre_crop(480, 640);
  frame.name = "scene3";

  msg::GraspArray out;
  using T = msg::Traits<msg::GraspArray>;
  T::Scratch scratch;
  T::CType c{};
  for (int warm = 0; warm < 2; ++warm) {
    pipeline.run(frame, out);
    T::encode(out, c, scratch);
  }
  ASSERT_EQ(out.grasps.size(), 2u);

  const long before = allocation_count();
  for (int i = 0; i < 10; ++i) {
    frame.sequence = uint64_t(i);
    pipeline.run(frame, out);
    T::encode(out, c, scratch);
  }
  EXPECT_EQ(allocation_count() - before, 0) << "allocations in 10 warm frames";
  EXPECT_EQ(out.grasps.size(), 2u);
}

}  // namespace
}  // namespace grconv::testing
