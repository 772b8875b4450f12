#pragma once
#include <cstdint>

namespace grconv {

// How large a tensor read from a file may be: no more than a supported GR-ConvNet3 can need, so that a hostile
// size is refused before anything is allocated or inflated. The largest tensors are
//   * a residual block's weight, 4C x 4C x 3 x 3 = 144 C^2 elements (conv3/conv4: 4C x 2C x 4 x 4 = 128 C^2),
//     150,994,944 at the largest channel size C = 1024 (validate_architecture);
//   * a camera frame, at most 8192 x 8192 pixels (validate_scene_camera) x 4 channels = 2^28 elements (network
//     inputs and head outputs, at most 4 x 4096 x 4096, are smaller).
// The bound is twice the larger of the two; in bytes it is that at the widest element (8 bytes): 4 GiB.
inline constexpr int64_t kMaxChannelSize = 1024;
inline constexpr int64_t kMaxCameraSide = 8192;
inline constexpr int64_t kLargestTensorElements = 144 * kMaxChannelSize * kMaxChannelSize >
                                                          4 * kMaxCameraSide* kMaxCameraSide
                                                      ? 144 * kMaxChannelSize* kMaxChannelSize
                                                      : 4 * kMaxCameraSide* kMaxCameraSide;
inline constexpr int64_t kMaxTensorElements = 2 * kLargestTensorElements;
inline constexpr uint64_t kMaxTensorBytes = uint64_t(kMaxTensorElements) * 8;
static_assert(kMaxTensorElements == int64_t(1) << 29);

}  // namespace grconv
