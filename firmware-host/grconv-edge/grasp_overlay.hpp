#pragma once
// The overlay image a user looks at (rqt_image_view, RViz's Image display): the camera frame, or only the
// region the network saw, with that region outlined, the top-N grasp rectangles coloured by quality (red 0 →
// green 1), the best one thicker with its centre crossed, and the frame's capture-to-publish latency in the top
// left corner. Rendering reuses the output buffer: once the first frame of a size is drawn it allocates nothing.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "drivers/dds/messages.hpp"

namespace grconv::edge {

struct OverlayOptions {
  bool roi_only = false;  // the network's window instead of the whole frame
  int max_grasps = 5;     // rectangles drawn, best first
};

using Rgb = std::array<uint8_t, 3>;

// The colour of a grasp of this quality (clamped to [0, 1]); the markers use the same ramp.
Rgb quality_colour(float quality);
inline constexpr Rgb kRoiColour{255, 255, 255};
inline constexpr Rgb kBestCentreColour{255, 255, 255};
inline constexpr int kBestThickness = 3;  // px; the other rectangles are 1 px wide

struct OverlayImage {
  uint32_t width = 0, height = 0;
  int32_t origin_x = 0, origin_y = 0;  // frame pixel of the overlay's (0, 0) (the ROI corner with roi_only)
  std::vector<uint8_t> rgb;            // width * height * 3, rows top to bottom
};

// Draws `grasps` over `frame_rgb` (CV_8UC3, R G B) into `out`. Grasps are in frame pixels (GraspArray's u, v,
// width_px, jaw_px, angle); the rectangles are the decoder's own corners (grasp_corners).
void render_overlay(const cv::Mat& frame_rgb, const msg::GraspArray& grasps, const OverlayOptions& options,
                    OverlayImage& out);

}  // namespace grconv::edge
