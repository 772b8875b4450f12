#pragma once
// Navier-Stokes inpainting of a float image (fast marching from the hole's edge inwards, each new pixel the
// weighted mean of its known neighbours), bit for bit what cv::inpaint(src, mask, dst, radius, INPAINT_NS)
// gives for CV_32FC1, but with its memory planned once: the distance map, the flags and the narrow-band queue
// are sized for an image size on first use and reused, so that a warm call allocates nothing.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace grconv {

class DepthInpainter {
 public:
  DepthInpainter() = default;
  // Reserves the work memory for rows×cols images (optional: the first call of a new size does it too).
  void reserve(int rows, int cols);

  // src: CV_32FC1, mask: CV_8UC1 of the same size (non-zero = to be filled), radius as cv::inpaint's
  // (rounded, clamped to 1..100). dst is created CV_32FC1 (reused when it already has that size and type);
  // it may not share memory with src or mask. Throws grconv::Error on a type or size mismatch.
  void inpaint(const cv::Mat& src, const cv::Mat& mask, cv::Mat& dst, double radius = 1.0);

 private:
  // One narrow-band entry: its arrival time, then insertion order, decides when it leaves the queue.
  struct BandEntry {
    float t;
    uint32_t order;
    int32_t index;  // into the extended (rows + 2)×(cols + 2) grid
  };
  void push(float t, int32_t index);
  int32_t pop();

  int rows_ = 0, cols_ = 0;
  std::vector<uint8_t> flags_;   // extended grid: 2 = still unknown, otherwise known
  std::vector<float> times_;     // extended grid: arrival time of the front
  std::vector<BandEntry> heap_;  // binary min-heap, capacity = extended grid size
  size_t heap_size_ = 0;
  uint32_t next_order_ = 0;
};

}  // namespace grconv
